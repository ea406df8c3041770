"""The Rehberg et al. 2023 benchmark's discrete problem as a Drake ``MathematicalProgram``:
``steps`` states, ``steps - 1`` actions held over a step, one classic RK4 step per action,
cost sum_k sum_i f_ki^2 (no dt), solved by the package's exact-Hessian IPOPT backend
through :func:`~drake_energy.solvers.solve_program` (method ``rk4`` of
:mod:`drake_energy.pipeline.methods`).

Drake's ``DirectTranscription`` integrates a continuous plant by explicit Euler only (its
``TimeStep`` option is the Euler step; pydrake has no RK4 transcription), so the program is
built here: the states and actions as decision variables, bounding boxes for the state box
(steps 0..steps-2, as the benchmark's), the start, goal and via states (equalities as
boxes), the rotor-force box, each sphere as a quadratic constraint ||p_k - c||^2 >=
(r + arm)^2 at steps 0..steps-2, and each step's RK4 defect as a constraint (a Python
function for Drake's own solvers; the exact-Hessian backend rebuilds it from the model's
symbolic right-hand side, ``Dynamics(..., rk4=True)``, one CasADi function mapped over the
steps).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import MathematicalProgram
from pydrake.symbolic import MakeVectorContinuousVariable

from ..models.quaternion import benchmark_rhs
from ..problems.benchmark import INPUT_NAMES, STATE_NAMES, BenchmarkProblem
from ..solvers import Dynamics, solve_program
from ..solvers import compiled as compiled_blocks
from .options import SolveOptions

NX, NU = len(STATE_NAMES), len(INPUT_NAMES)
# The stages as variables (RK4Program's ``lifted``): measured slower on the four problems
# (DESIGN.md, "The field's benchmark"), so not the default
LIFTED = False
# The step's value, Jacobian and Hessian blocks compiled to C once per machine
# (solvers.compiled; RK4Program's ``compiled``): each evaluation about a tenth of CasADi's
# virtual machine's (DESIGN.md, "The field's benchmark")
COMPILED = True


def rk4_stages(x, u, dt, vehicle) -> np.ndarray:
    """The increments k_i = dt K_i (4, 13) of one classic RK4 step of the benchmark's model
    from ``x``, the input ``u`` held (scalar-generic)."""
    x = np.asarray(x)

    def f(z):
        return dt * np.array(benchmark_rhs(z, u, vehicle))

    k1 = f(x)
    k2 = f(x + k1 / 2)
    k3 = f(x + k2 / 2)
    return np.array([k1, k2, k3, f(x + k3)])


def rk4_step(x, u, dt, vehicle):
    """One classic RK4 step of the benchmark's model, the input held (scalar-generic)."""
    k1, k2, k3, k4 = rk4_stages(x, u, dt, vehicle)
    return np.asarray(x) + (k1 + 2 * k2 + 2 * k3 + k4) / 6


@dataclass
class BenchmarkSolution:
    """A solve of a :class:`BenchmarkProblem`: ``x`` (steps, 13) at ``t``, ``u`` (steps-1,
    4) [N], the cost sum u^2 [N^2], IPOPT's status and iterations, the solve's and the
    build's wall times [s] (measured, reported, never compared in a test)."""

    problem: BenchmarkProblem
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    cost: float
    status: str
    converged: bool
    iterations: int
    solve_seconds: float
    build_seconds: float
    guess: str = "default"
    blocks: str = "compiled"  # how the steps' derivative blocks were evaluated: "compiled"
    # (solvers.compiled) or "virtual machine" (CasADi's; with the reason when compiling failed)
    checks: dict = field(default_factory=dict)
    starts: list = field(default_factory=list)  # each start's guess, cost, iterations,
    # success and wall time [s] when several were solved (pipeline.benchmark.solve_rk4)

    @property
    def wall_seconds(self) -> float:
        return self.solve_seconds + self.build_seconds

    def to_dict(self) -> dict:
        """As JSON data: states named x y z vx vy vz qw qx qy qz wx wy wz, inputs f1..f4 [N],
        ``t`` the states' times [s]."""
        return dict(problem=self.problem.describe(), state_names=list(STATE_NAMES),
                    input_names=list(INPUT_NAMES),
                    units=dict(t="s", x="m, m/s, -, rad/s (body)", u="N", cost="N^2"),
                    t=self.t.tolist(), x=self.x.tolist(), u=self.u.tolist(), cost=self.cost,
                    status=self.status, converged=self.converged,
                    iterations=self.iterations, solve_seconds=self.solve_seconds,
                    build_seconds=self.build_seconds, guess=self.guess, blocks=self.blocks,
                    checks=self.checks,
                    starts=self.starts)


class RK4Program:
    """The program of one benchmark problem (see the module docstring); ``lifted``: each
    step's four RK4 stages are decision variables (their increments k_i = dt K_i, K_i the
    stage derivatives) with their own rows, k_1 = dt f(x, u), k_2 = dt f(x + k_1 / 2, u),
    k_3 = dt f(x + k_2 / 2, u), k_4 = dt f(x + k_3, u), and the step x' = x + (k_1 + 2 k_2 +
    2 k_3 + k_4) / 6: the same discrete problem, each row's Hessian the model's alone."""

    def __init__(self, problem: BenchmarkProblem, lifted: bool | None = None,
                 compiled: bool | None = None):
        self.problem = p = problem
        self.lifted = LIFTED if lifted is None else bool(lifted)
        self.compiled = COMPILED if compiled is None else bool(compiled)
        v = p.vehicle
        N = p.steps
        self.prog = prog = MathematicalProgram()
        self.X = prog.NewContinuousVariables(N, NX, "x")
        self.U = prog.NewContinuousVariables(N - 1, NU, "f")
        self.K = prog.NewContinuousVariables(N - 1, 4 * NX, "k") if self.lifted else None
        lo, hi = v.state_box
        lo, hi = np.tile(lo, (N, 1)), np.tile(hi, (N, 1))
        lo[-1], hi[-1] = -np.inf, np.inf  # no box at the last step (the goal fixes it)
        for k, xk in ((0, p.x0), (N - 1, p.xf)):
            lo[k], hi[k] = xk, xk
        for via in p.vias:
            idx = via.indices(STATE_NAMES)
            lo[via.knot, idx] = hi[via.knot, idx] = via.values
        prog.AddBoundingBoxConstraint(lo.ravel(), hi.ravel(), self.X.ravel())
        prog.AddBoundingBoxConstraint(0.0, v.f_max, self.U.ravel())
        for cx, cy, cz, r in p.obstacles:
            c = np.array([cx, cy, cz])
            for k in range(N - 1):
                # ||p - c||^2 = p'p - 2 c'p + c'c >= (r + arm)^2
                prog.AddQuadraticConstraint(2 * np.eye(3), -2 * c,
                                            (r + v.arm)**2 - c @ c, np.inf, self.X[k, :3])
        dt = p.dt

        def defect(z):
            u, x0, x1 = z[:NU], z[NU:NU + NX], z[NU + NX:NU + 2 * NX]
            return x1 - rk4_step(x0, u, dt, v)

        def lifted_defect(z):
            u, x0, x1 = z[:NU], z[NU:NU + NX], z[NU + NX:NU + 2 * NX]
            k = np.reshape(z[NU + 2 * NX:], (4, NX))

            def f(y):
                return dt * np.array(benchmark_rhs(y, u, v))

            return np.concatenate([k[0] - f(x0), k[1] - f(x0 + k[0] / 2),
                                   k[2] - f(x0 + k[1] / 2), k[3] - f(x0 + k[2]),
                                   x1 - x0 - (k[0] + 2 * k[1] + 2 * k[2] + k[3]) / 6])

        rows = 5 * NX if self.lifted else NX
        for k in range(N - 1):
            z = [self.U[k], self.X[k], self.X[k + 1]] + ([self.K[k]] if self.lifted else [])
            prog.AddConstraint(lifted_defect if self.lifted else defect, np.zeros(rows),
                               np.zeros(rows), np.concatenate(z), description=f"rk4_{k}")
        prog.AddQuadraticCost(2 * np.eye(NU * (N - 1)), np.zeros(NU * (N - 1)),
                              self.U.ravel(), is_convex=True)
        system = _symbolic_system(v)
        self.dynamics = Dynamics(False, system, system.CreateDefaultContext(), dt, rk4=True,
                                 lifted=self.lifted, compiled=self.compiled)

    def initial_guess(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The decision variables from states ``x`` and actions ``u``; lifted, the stages
        those of each step from the guess's own state and action (its stage rows hold, its
        step rows carry the guess's mismatch)."""
        x, u = np.asarray(x, float), np.asarray(u, float)
        z = np.zeros(self.prog.num_vars())
        z[self.prog.FindDecisionVariableIndices(self.X.ravel())] = x.ravel()
        z[self.prog.FindDecisionVariableIndices(self.U.ravel())] = u.ravel()
        if self.lifted:
            p = self.problem
            k = np.array([rk4_stages(x[i], u[i], p.dt, p.vehicle).ravel()
                          for i in range(p.steps - 1)])
            z[self.prog.FindDecisionVariableIndices(self.K.ravel())] = k.ravel()
        return z


def _symbolic_system(vehicle):
    """The benchmark model's right-hand side as a Drake ``SymbolicVectorSystem`` (what
    ``Dynamics`` rebuilds the RK4 defect from: ``ToSymbolic()`` and a context)."""
    from pydrake.systems.primitives import SymbolicVectorSystem
    xv = MakeVectorContinuousVariable(NX, "x")
    uv = MakeVectorContinuousVariable(NU, "f")
    f = np.array(benchmark_rhs(list(xv), list(uv), vehicle))
    return SymbolicVectorSystem(state=xv, input=uv, dynamics=f)


SETTINGS = SolveOptions(mu_strategy="monotone")  # see DESIGN.md, "The field's benchmark"


def solve_benchmark(problem: BenchmarkProblem, guess=None, settings: SolveOptions | None
                    = None, guess_name: str | None = None, *, cancel=None,
                    lifted: bool | None = None,
                    compiled: bool | None = None) -> BenchmarkSolution:
    """Solve ``problem`` from ``guess`` ((x (steps, 13), u (steps-1, 4)); default
    :func:`drake_energy.transcription.rk4_guess.default_guess`); ``cancel``: a
    ``CancelToken`` that stops IPOPT after its iteration (the solution then says
    "interrupted" in its status and is not converged); ``lifted``: :class:`RK4Program`'s
    (default :data:`LIFTED`); ``compiled``: the steps' blocks as machine code (default
    :data:`COMPILED`; the solution's ``blocks`` says whether they were)."""
    from .rk4_guess import default_guess
    start = time.perf_counter()
    program = RK4Program(problem, lifted, compiled)
    dynamics = program.dynamics
    x, u = default_guess(problem) if guess is None else guess
    z0 = program.initial_guess(x, u)
    build = time.perf_counter() - start
    r = solve_program(program.prog, settings or SETTINGS, dynamics=dynamics, initial_guess=z0,
                      cancel=cancel)
    X = np.asarray(r.GetSolution(program.X), float)
    U = np.asarray(r.GetSolution(program.U), float)
    fallback = compiled_blocks.last_fallback()
    blocks = ("virtual machine" if not program.compiled else
              "compiled" if fallback is None else f"virtual machine: {fallback}")
    return BenchmarkSolution(problem, problem.times, X, U, float(np.sum(U**2)), r.status,
                             bool(r.is_success()), int(r.iterations or 0), r.seconds,
                             build + r.build_seconds,
                             guess_name or ("default" if guess is None else "given"),
                             blocks=blocks)
