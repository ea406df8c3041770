"""How to transcribe and solve: :class:`SolveOptions` and the direct transcriptions it
names (:class:`DirectMethod`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import InputError, InputTypeError
from ..core.interpolation import FIRST_ORDER_HOLD, ZERO_ORDER_HOLD, Interpolation
from ..solvers import SOLVERS


MAX_KNOTS = 2001  # the largest starting mesh (the refinement stops at --max-knots)


@dataclass(frozen=True)
class DirectMethod:
    """A direct transcription of the flight (``SolveOptions.method`` names it): ``collocation``
    is Hermite-Simpson collocation (Drake's ``DirectCollocation``: free or fixed time, any
    mesh, waypoints); else explicit Euler (``DirectTranscription``: a fixed end time on an
    even mesh only); ``interpolation`` is how its inputs are meant between knots."""

    name: str
    collocation: bool
    interpolation: Interpolation


DIRECT_METHODS = {m.name: m for m in (
    DirectMethod("collocation", collocation=True, interpolation=FIRST_ORDER_HOLD),
    DirectMethod("transcription", collocation=False, interpolation=ZERO_ORDER_HOLD),
)}


@dataclass(frozen=True)
class SolveOptions:
    """How to transcribe and solve: the one options object of ``solve()``, every method and
    every solver backend (each reads its solver fields: ``solvers.Backend``).  What changes
    from one solve of a session to the next (the warm start, the cancel token, progress)
    is the planner's (``drake_energy.Planner``), not the options'.

    ``solver``: "ipopt" (exact Hessian, CasADi), "drake-ipopt" (Drake's IpoptSolver,
    limited-memory Hessian) or "snopt".  ``tol`` is IPOPT's tolerance on the scaled problem;
    the verification, not the tolerance, decides ``success``.  ``coarse_knots``: solve first
    on this many knots and start from that solution (0: off; measured, it no longer helps
    with the exact Hessian).  ``method_options``: the options of a method that has its own
    (``IndirectOptions`` for ``solve(problem, method="indirect")``; None: its defaults).
    """

    knots: int = 101
    method: str = "collocation"  # or "transcription" (explicit Euler, fixed time only)
    solver: str = "ipopt"  # see SOLVERS
    max_iterations: int = 3000
    tol: float = 1e-8
    constr_viol_tol: float = 1e-8
    mu_init: float | None = None  # IPOPT's initial barrier parameter (None: its default)
    coarse_knots: int = 0
    plant: str = "symbolic"  # "symbolic": SymbolicVectorSystem of scaled_rhs; "leaf": ScaledFlight
    print_level: int = 0
    time_limit_s: float | None = None  # wall time of a session, all its solves [s]
    iteration_budget: int | None = None  # iterations over all a session's solves (None:
    # max_iterations per solve, no total); see core.session.Budget
    solver_options: tuple = ()  # extra (name, value) pairs passed to the solver
    drawn_eps: float | None = None  # smoothing of max(0, e*i) without regeneration [W]
    # (None: dynamics.DRAWN_POWER_EPS_W; pipeline.solve lowers it in steps when needed)
    mesh: tuple | None = None  # interval lengths as fractions of tf (knots - 1); None: even
    max_knots: int = 401  # mesh refinement to the verification's accuracy stops here
    mu_strategy: str = "adaptive"  # IPOPT's barrier update ("adaptive" or "monotone")
    acceptable: bool = False  # allow IPOPT's acceptable-point stop
    method_options: object = field(default=None, compare=False)  # see the docstring
    route: tuple | None = None  # corners [m] the starting guess flies through, round the
    # obstacles (None: problems.routing.route, the shortest; () the straight line)
    compiled: bool = False  # the exact-Hessian backend's block functions compiled to C,
    # once per machine (solvers.compiled): the same iterations, each cheaper; a new
    # structure compiles first (seconds; minutes for a forward-flight model)
    objective_scale: float = 1.0  # the solver weighs the objective this many times its
    # unit (IPOPT: obj_scaling_factor); pipeline.rotor_bounds sets it for flights that ride
    # the rotor limit (rotor_bounds.limit_objective_scale)

    def __post_init__(self):
        if not isinstance(self.knots, int) or isinstance(self.knots, bool):
            raise InputTypeError(f"knots (--knots) must be an integer, got {self.knots!r} "
                                 f"({type(self.knots).__name__})")
        if not 2 <= self.knots <= MAX_KNOTS:
            raise InputError(f"knots (--knots) must be an integer from 2 to {MAX_KNOTS}, got "
                             f"{self.knots!r} (accuracy comes from the defect tolerance, "
                             "--defect-tol: the mesh is refined where it needs to be)")
        if self.method not in DIRECT_METHODS:
            raise InputError(f"method (--method) must be "
                             f"{' or '.join(repr(m) for m in DIRECT_METHODS)}, got "
                             f"'{self.method}'")
        if self.solver not in SOLVERS:
            raise InputError(f"solver (--solver) must be one of {', '.join(SOLVERS)}, got "
                             f"'{self.solver}'")
        if self.mesh is not None:
            m = np.asarray(self.mesh, float)
            if len(m) != self.knots - 1 or not np.all(m > 0) or abs(m.sum() - 1) > 1e-9:
                raise InputError(f"the mesh must be {self.knots - 1} positive fractions of tf "
                                 "summing to 1")
        if not (np.isfinite(self.objective_scale) and self.objective_scale > 0):
            raise InputError(f"objective_scale must be a positive number, got "
                             f"{self.objective_scale!r}")
        if not isinstance(self.max_knots, int) or self.max_knots < 2:
            raise InputError(f"max_knots (--max-knots) must be an integer >= 2, got "
                             f"{self.max_knots!r}")

    @property
    def direct(self) -> DirectMethod:
        """The direct transcription ``method`` names (checked when the options are made)."""
        return DIRECT_METHODS[self.method]

    def fractions(self) -> np.ndarray:
        """Each interval's length as a fraction of the flight time."""
        if self.mesh is None:
            return np.full(self.knots - 1, 1.0 / (self.knots - 1))
        return np.asarray(self.mesh, float)
