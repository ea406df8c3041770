"""The trajectory program of one problem: :class:`Transcription`.

Drake's ``DirectCollocation`` (Hermite-Simpson, first-order-hold input) or
``DirectTranscription`` (explicit Euler, zero-order hold) on the scaled plant
(:mod:`.plant`); the time mode shapes the time steps, and every term of the problem
(:mod:`drake_energy.problems.terms`) adds its own rows; then the time mode its objective.
Solved by default with IPOPT and an exact Hessian (:mod:`drake_energy.solvers`).
"""


from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..models import aero
from ..models import dynamics as dyn
from ..core.errors import InputError
from ..problems import Problem
from ..solvers import Dynamics, solve_program
from . import costs, placement, steps
from . import extract as _extract
from .extensions import extension_factory
from .guesses import junction_knots, set_guess, waypoint_mesh
from .options import SolveOptions
from .plant import plant_for, scale_state
from .restart import Restart
from .scaling import free_steps, scaling_for


class Transcription(placement.OlderVerbs, Restart):
    """A Drake trajectory program for one problem; ``prog`` is its MathematicalProgram.

    The scaled plant carries the vehicle model's states plus the energy as its last state;
    ``scaling`` (:class:`~.scaling.Scaling`, from the vehicle and the mission) holds the
    units.  A formulation with other states or inputs (OCP-II in :mod:`thrust_torque`)
    overrides the hooks: ``state_names`` / ``input_names``, ``_make_plant``, ``scale`` /
    ``unscale`` / ``state_scale`` (SI <-> scaled), ``add_input_bounds`` and ``_guess_power``.

    Terms and time modes place their rows in SI units (the transcription scales) with one
    verb, :meth:`subject_to` and its ``grid`` (the knots, the path, the start, the end, knot
    numbers, the interior points, the intervals), and their costs with ``add_running_cost``,
    ``add_final_cost``, ``add_time_cost`` and ``add_drawn_energy``.  A term that brings its
    own variables and rows (the battery) asks for them by name with :meth:`extension`
    (made once per program, guessed with the flight) and may name per-knot states it adds
    with :meth:`add_states` in ``subject_to``.  What terms may read: ``options``, ``model``,
    ``problem``, ``scaling``, ``w_ref``, ``fixed_steps`` (the time steps [s] when they are
    constants, else None), ``junctions`` (the waypoints' knots), ``between_knots``,
    ``interior_points``, ``world_margin``, ``interpolation`` and ``state_names``.  ``prog``
    and ``mt`` are the transcription's own (``tests/test_layers.py`` keeps ``problems/``
    off them).
    """

    def __init__(self, problem: Problem, options: SolveOptions, *, between_knots=None,
                 interior_points=(), world_margin: float = 0.0, scaling=None,
                 variable_steps: bool = False):
        """``between_knots``: (interval, rotor) pairs whose rotor-speed bounds must hold inside
        the interval, not only at its knots, or "all" (None: at the knots only).
        ``interior_points``: fractions of every interval (in (0, 1)) where the world's
        terms hold too (``grid="interior"``; a re-plan's coarse mesh).
        ``world_margin`` [m]: the world's terms keep this much more than the problem asks
        (a re-plan's room for the tracking; the verification measures the problem's).
        ``scaling``: the program's units (None: :func:`~.scaling.scaling_for` the problem);
        the re-plans of one flight hold one, so their plants and programs carry the same
        numbers and the solvers' walks of them are looked up, not redone.
        ``variable_steps``: a fixed end time's steps stay variables (pinned by bounds) in
        every row, ``fixed_steps`` None, so that :meth:`restart` may change the end time."""
        self.problem, self.options, self.between_knots = problem, options, between_knots
        self.interior_points = tuple(float(s) for s in interior_points)
        self.world_margin = float(world_margin)
        self.drawn_eps = (dyn.DRAWN_POWER_EPS_W if options.drawn_eps is None
                          else float(options.drawn_eps))
        self.model = problem.model
        self.scaling = scaling_for(problem, options.knots) if scaling is None else scaling
        self.w_ref = self.scaling.rotor_speed_rad_s
        # [J] per unit of the energy state and of the objective (equal where it is the state)
        self.energy_unit, self.objective_unit = self.scaling.energy_J, self.scaling.objective_unit_J
        self.plant = self._make_plant()
        self.context = self.plant.CreateDefaultContext()
        N, t = options.knots, problem.time
        if problem.via and options.mesh is None:
            options = self.options = replace(options, mesh=waypoint_mesh(problem, N)[0])
        self.fractions = fr = options.fractions()
        self.junctions = junction_knots(problem, fr) if problem.via else ()
        tf = t.fixed_tf
        # a fixed end time's steps [s], pinned by bounds (the rows': fixed_steps)
        self.pinned_steps = None if free_steps(tf, problem.via) else tf * fr
        self.interpolation = options.direct.interpolation
        self.mt = steps.program(self, N, fr)
        self.prog = self.mt.prog()
        self._restartable(variable_steps)  # fixed_steps (before any term's rows)
        self._knot_variables: dict = {}  # (kind, knot) -> its variables (knot_state)
        self.drawn, self.templates, self.extensions, self.extra_states = None, [], {}, {}
        self._interior = None  # the interior points' positions (placement)
        n = len(self.state_names)
        self.energy_final = self.mt.final_state()[n]
        for term in problem.terms:
            term.add_to(self)
        t.add_to(self)

    # -- the formulation (hooks) ------------------------------------------------------
    @property
    def state_names(self) -> list:
        """SI state names, without the energy."""
        return list(self.model.state_names)

    @property
    def input_names(self) -> list:
        return list(self.model.input_names)

    def _make_plant(self):
        return plant_for(self.problem.vehicle, self.scaling, self.options.plant == "symbolic")

    def scale(self, x, u=None):
        """SI states (..., n) [and inputs] -> scaled ones (rotor speeds / w_ref)."""
        z = scale_state(x, self.w_ref, self.model)
        return z if u is None else (z, np.asarray(u, float) / self.w_ref)

    def unscale(self, z, v):
        """Scaled knot states (N, n) and inputs (N, m) -> SI."""
        x = np.array(z, float)
        x[:, self.model.rotors] *= self.w_ref
        return x, np.asarray(v, float) * self.w_ref

    def state_scale(self) -> np.ndarray:
        """d(scaled state) / d(SI state), energy excluded (n)."""
        scale = np.ones(len(self.state_names))
        scale[self.model.rotors] = 1.0 / self.w_ref
        return scale

    def add_input_bounds(self, k: int):
        """The input constraints at knot k: |a| <= the rotor-acceleration bound."""
        amax = self.problem.accel_bound
        if amax is not None:
            self.prog.AddBoundingBoxConstraint(-amax / self.w_ref, amax / self.w_ref,
                                               self.knot_input(k))

    def knot_state(self, k: int) -> np.ndarray:
        """The (scaled) state variables at knot ``k``, ``mt.state(k)``, made once: pydrake
        builds a new array on every call, and a 31-knot re-plan asked ~530 times.
        Read-only (shared by every row that uses them)."""
        return self._knot(("x", k), self.mt.state)

    def knot_input(self, k: int) -> np.ndarray:
        """The (scaled) input variables at knot ``k``, ``mt.input(k)``, made once."""
        return self._knot(("u", k), self.mt.input)

    def _knot(self, key, make) -> np.ndarray:
        v = self._knot_variables.get(key)
        if v is None:
            v = self._knot_variables[key] = make(key[1])
            v.flags.writeable = False
        return v

    def _guess_power(self, x, u) -> np.ndarray:
        """Electrical power [W] of SI guess samples (M, n), (M, m): the vehicle's power
        model (``aero.samples_power``)."""
        return aero.samples_power(self.problem.vehicle, x, u)

    # -- the placement vocabulary: what terms and time modes build with ------------------
    def knots(self, where="all") -> list:
        """Knot indices: "all" (or "knots"), "initial", "final", "path" (every knot but the
        start, which is fixed, and an imposed end), a knot or an iterable of knots."""
        N = self.options.knots
        if isinstance(where, str):
            last = N - 1 if self.problem.terminal_weight is None else N
            spans = {"all": range(N), "knots": range(N), "initial": [0], "final": [N - 1],
                     "path": range(1, last)}
            return list(spans[where])
        return [int(where)] if np.ndim(where) == 0 else [int(k) for k in where]

    def scaled_values(self, indices, values) -> np.ndarray:
        """SI values of states ``indices`` (index n: the energy [J]) -> scaled ones."""
        n = len(self.state_names)
        idx = list(indices)
        values = np.broadcast_to(np.asarray(values, float), (len(idx),))
        full = np.zeros(n)
        rigid = [i for i in idx if i < n]
        full[rigid] = [v for i, v in zip(idx, values) if i < n]
        z = self.scale(full)
        return np.array([z[i] if i < n else v / self.energy_unit for i, v in zip(idx, values)])

    def subject_to(self, what, lb, ub=np.inf, *, grid="knots", states=None, key="g",
                   linear: bool = False, coefficients=None) -> None:
        """lb <= what <= ub on the ``grid``, in SI units:

        * knots: "knots" (all), "path" (all but the fixed start and an imposed end),
          "initial", "final", a knot number or knot numbers.  ``what`` is state indices
          (index n the energy [J]) or names of :meth:`add_states` (a bounding box; ``lb``,
          ``ub`` scalars or one per entry), a function ``g(x)`` of the SI states ``states``
          (default all) returning one expression per entry of ``lb`` (one template, which
          the exact-Hessian backend walks once), "time" (the time at the knot [s]) or, at
          "final", "energy" (the energy the objective sees [J]).
        * "interior": ``what(p)`` of the position at the interior points of every interval
          but the first, on the collocation's cubic (``linear``: ``what`` is linear in p).
        * "intervals": ``what`` rows (k, i, j) of a state i driven by input j in interval k,
          lb <= x_i(t_k) + h_k (p0 u_j(t_k) + p1 u_j(t_k+1)) <= ub for each (p0, p1) of
          ``coefficients`` (the first-order hold's rows; one bound per row).
        """
        where = grid if isinstance(grid, str) else None  # else knot numbers
        if where == "interior":
            placement.interior_constraint(self, what, lb, ub, key=key, linear=linear)
        elif where == "intervals":
            placement.interval_bound(self, what, coefficients, lb, ub)
        elif isinstance(what, str) and what == "time":
            for k in self.knots(grid):
                placement.time_constraint(self, k, lb, ub)
        elif isinstance(what, str) and what == "energy" and where == "final":
            self.prog.AddBoundingBoxConstraint(lb / self.energy_unit, ub / self.energy_unit,
                                               self.energy_final)
        else:
            placement.knot_constraint(self, what, lb, ub, knots=grid, states=states, key=key)

    def add_states(self, name: str, lb=-np.inf, ub=np.inf):
        """A state of a term's own at every knot (as Drake's sequential variables), called
        ``name`` in :meth:`subject_to` (unscaled: in the units its term chooses), within
        [lb, ub]; returns its N variables."""
        if name in self.extra_states:
            raise InputError(f"the program already has a state called {name!r}")
        z = self.extra_states[name] = self.prog.NewContinuousVariables(self.options.knots,
                                                                       name)
        if np.isfinite(lb) or np.isfinite(ub):
            self.prog.AddBoundingBoxConstraint(lb, ub, z)
        return z

    def extension(self, name: str, *args, factory=None):
        """The program's extension ``name`` (the variables and rows a term brings, e.g.
        "battery": :mod:`.battery`), made on first use by ``factory(tr, *args)`` (default:
        the one registered under ``name``, :mod:`.extensions`); one per program, whose
        ``guess(t, x, u)``, if it has one, follows the flight's guess."""
        if name not in self.extensions:
            make = factory if factory is not None else extension_factory(name)
            self.extensions[name] = make(self, *args)
        return self.extensions[name]

    # The verbs before subject_to (kept for the terms written against them).
    def add_final_cost(self, what="energy", target=None, weight=None, *, states=None) -> None:
        """"energy", a terminal penalty ``weight`` ||z(T) - z_T||^2 [J] on state indices
        ``what`` (scaled; ``target`` SI) or a function of the final SI states."""
        costs.final_cost(self, what, target, weight, states=states)

    def add_time_cost(self) -> None:
        """The end time [s] as the objective."""
        costs.time_cost(self)

    def add_running_cost(self, g):
        """int g(v) dt (trapezoid over the knots, or g h per Euler step)."""
        costs.running_cost(self, g)

    def add_drawn_energy(self):
        """The drawn energy per interval by Gauss-Legendre; sets and returns
        ``energy_final`` (:func:`.costs.drawn_energy`)."""
        return costs.drawn_energy(self)

    # -- solving ----------------------------------------------------------------------
    def set_initial_guess(self, t, x, u):
        """Initial guess from SI samples ``t`` (M), states ``x`` (M, n), inputs ``u`` (M, m)
        (:func:`.guesses.set_guess`)."""
        set_guess(self, t, x, u)

    def solve(self, *, cancel=None, progress=None, warm=None):
        """Run the solver; a :class:`~drake_energy.solvers.ProgramResult` (``cancel``,
        ``progress``, ``warm``: the session's, see :class:`~drake_energy.solvers.Backend`)."""
        return solve_program(self.prog, self.options, dynamics=self.dynamics(),
                             templates=self.templates, cancel=cancel, progress=progress,
                             warm=warm, kept=self._kept)

    def dynamics(self) -> Dynamics:
        """How the solver rebuilds the dynamic constraints: collocation defects (a rate,
        state units per second) times the mean interval ``scaling.interval_s``, so that
        each row is the state's mismatch over one interval, in the state's units, whatever
        the flight's time and the mesh (the Euler rows already are)."""
        n = self.context.num_continuous_states()
        return Dynamics.of(self.mt, self.plant, self.context,
                           row_scale=[self.scaling.interval_s] * n)

    def extract(self, result, costates: bool = True):
        """Knot values in SI units as a (not yet verified) :class:`~drake_energy.Result`
        (``costates``: with the collocation's costates, from the multipliers)."""
        return _extract.extract(self, result, costates)

