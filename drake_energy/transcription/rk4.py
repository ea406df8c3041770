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
from .options import SolveOptions

NX, NU = len(STATE_NAMES), len(INPUT_NAMES)


def rk4_step(x, u, dt, vehicle):
    """One classic RK4 step of the benchmark's model, the input held (scalar-generic)."""
    x = np.asarray(x)

    def f(z):
        return np.array(benchmark_rhs(z, u, vehicle))

    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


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
                    build_seconds=self.build_seconds, guess=self.guess, checks=self.checks,
                    starts=self.starts)


class RK4Program:
    """The program of one benchmark problem (see the module docstring)."""

    def __init__(self, problem: BenchmarkProblem):
        self.problem = p = problem
        v = p.vehicle
        N = p.steps
        self.prog = prog = MathematicalProgram()
        self.X = prog.NewContinuousVariables(N, NX, "x")
        self.U = prog.NewContinuousVariables(N - 1, NU, "f")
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
            u, x0, x1 = z[:NU], z[NU:NU + NX], z[NU + NX:]
            return x1 - rk4_step(x0, u, dt, v)

        for k in range(N - 1):
            prog.AddConstraint(defect, np.zeros(NX), np.zeros(NX),
                               np.concatenate([self.U[k], self.X[k], self.X[k + 1]]),
                               description=f"rk4_{k}")
        prog.AddQuadraticCost(2 * np.eye(NU * (N - 1)), np.zeros(NU * (N - 1)),
                              self.U.ravel(), is_convex=True)
        self.dynamics = Dynamics(False, _symbolic_system(v), None, dt, rk4=True)

    def initial_guess(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        z = np.zeros(self.prog.num_vars())
        z[self.prog.FindDecisionVariableIndices(self.X.ravel())] = np.asarray(x).ravel()
        z[self.prog.FindDecisionVariableIndices(self.U.ravel())] = np.asarray(u).ravel()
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
                    = None, guess_name: str | None = None, *, cancel=None
                    ) -> BenchmarkSolution:
    """Solve ``problem`` from ``guess`` ((x (steps, 13), u (steps-1, 4)); default
    :func:`drake_energy.transcription.rk4_guess.default_guess`); ``cancel``: a
    ``CancelToken`` that stops IPOPT after its iteration (the solution then says
    "interrupted" in its status and is not converged)."""
    from .rk4_guess import default_guess
    start = time.perf_counter()
    program = RK4Program(problem)
    system = program.dynamics.system
    dynamics = Dynamics(False, system, system.CreateDefaultContext(), problem.dt, rk4=True)
    x, u = default_guess(problem) if guess is None else guess
    z0 = program.initial_guess(x, u)
    build = time.perf_counter() - start
    r = solve_program(program.prog, settings or SETTINGS, dynamics=dynamics, initial_guess=z0,
                      cancel=cancel)
    X = np.asarray(r.GetSolution(program.X), float)
    U = np.asarray(r.GetSolution(program.U), float)
    return BenchmarkSolution(problem, problem.times, X, U, float(np.sum(U**2)), r.status,
                             bool(r.is_success()), int(r.iterations or 0), r.seconds,
                             build + r.build_seconds,
                             guess_name or ("default" if guess is None else "given"))
