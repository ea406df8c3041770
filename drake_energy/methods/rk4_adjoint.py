"""The RK4 machinery of morbidi2021's indirect method (:mod:`.indirect`): the planar model's
dynamics, power and rotor-bound penalty traced from :mod:`~drake_energy.models.dynamics` into
Drake symbolic expressions and walked into CasADi (never retyped); :class:`Compiled` builds
the RK4 forward pass and its discrete adjoint from them as CasADi maps, once per vehicle
and step count, and :class:`Indirect` is the cost and its exact gradients for one problem
(the state forward, the adjoint backward, both by RK4).
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.symbolic import Variable

from ..models import dynamics as dyn
from ..core.errors import InputError
from ..models import get_model, require
from ..problems import PlanarProblem


# -- symbolic model -> compiled CasADi functions -------------------------------------------
MODEL = get_model("planar")  # Algorithm 1 is morbidi2021's method for the planar model


class Compiled:
    """phi(x, u) = [f(x, u); F(x, u); P(x)] as a CasADi function, and the RK4 sweeps built
    from it.

    ``f`` is the planar dynamics (8), ``F`` the motors' power [W] (both traced from
    :mod:`dynamics` into Drake symbolic expressions, then walked into CasADi), ``P`` the
    exterior penalty ``bound_weight`` (relu(-w)^2 + relu(w - w_max)^2) [W] that keeps the
    rotor speeds in [0, w_max] (Algorithm 1 projects only the control; the paper chose T_min
    so that the rotor bounds held).  One instance per vehicle (:func:`compiled_for`).
    """

    def __init__(self, vehicle, bound_weight: float = 1e4):
        import casadi as ca
        from ..models.symbolic import numeric_dynamics
        self.bound_weight = float(bound_weight)
        self.w_max = float(vehicle.w_max)
        m = MODEL
        xs = [Variable(f"x{i}") for i in range(m.n_x)]
        us = [Variable(f"u{j}") for j in range(m.n_u)]
        x = np.array([1.0 * v for v in xs])  # Expressions
        u = np.array([1.0 * v for v in us])
        f = list(m.rhs(x, u, vehicle))
        F = dyn.total_power(x[m.rotors], u, vehicle.energy)
        self.phi_expr = np.array(f + [F])  # Drake symbolic, the reference for the tests
        self.variables = xs + us
        X, U, fF = numeric_dynamics(xs, us, self.phi_expr)
        w = X[m.rotors]
        P = self.bound_weight * (ca.sumsqr(ca.fmax(-w, 0)) + ca.sumsqr(ca.fmax(w - self.w_max, 0)))
        self.phi = ca.Function("phi", [X, U], [ca.vertcat(fF, P)], ["x", "u"], ["phi"])
        self._sweeps = {}

    def sweeps(self, steps: int, jit: bool = False):
        """``(forward, backward)`` CasADi maps over ``steps`` RK4 steps in tau (h = 1/steps),
        compiled to C if ``jit`` (worth its 0.5 s for an iterative solve, not for one pass).

        forward(y0 (10), U (2, 4 steps), T (1, steps)) -> y_1..y_N (10, steps), U holding
        each step's four stage inputs; backward(lambda_N, y (10, N) reversed, U reversed,
        T) -> (lambda_k (10, N), dJ/dU (2, 4 N), dJ/dT per step (1, N)), all in reversed
        step order: the transposed Jacobian-vector products of one RK4 step, i.e. the
        discrete adjoint."""
        if (steps, jit) not in self._sweeps:
            import casadi as ca
            h, phi = 1.0 / steps, self.phi
            y, U, T = ca.SX.sym("y", 10), ca.SX.sym("U", 2, 4), ca.SX.sym("T")
            k1 = T * phi(y[:8], U[:, 0])
            k2 = T * phi(y[:8] + 0.5 * h * k1[:8], U[:, 1])
            k3 = T * phi(y[:8] + 0.5 * h * k2[:8], U[:, 2])
            k4 = T * phi(y[:8] + h * k3[:8], U[:, 3])
            y_next = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            lam = ca.SX.sym("lam", 10)
            step = ca.Function("rk4", [y, U, T], [y_next])
            adjoint = ca.Function("rk4_adjoint", [lam, y, U, T], [
                ca.jtimes(y_next, y, lam, True),
                ca.reshape(ca.jtimes(y_next, ca.vec(U), lam, True), 2, 4),
                ca.jtimes(y_next, T, lam, True)])
            maps = step.mapaccum("forward", steps), adjoint.mapaccum("backward", steps)
            self._sweeps[steps, jit] = tuple(_jit(f) for f in maps) if jit else maps
        return self._sweeps[steps, jit]


def _jit(f):
    """``f`` compiled to C once per machine (:mod:`drake_energy.solvers.compiled`: a sweep
    then runs faster than in CasADi's virtual machine), or ``f`` itself where no C compiler
    works."""
    from ..solvers import compiled
    return compiled.load([f])[0]


@functools.lru_cache(maxsize=8)
def compiled_for(vehicle) -> Compiled:
    """The :class:`Compiled` functions of ``vehicle`` (a frozen, hashable dataclass)."""
    return Compiled(vehicle)


class Indirect:
    """Forward RK4, discrete adjoint, cost and gradients for one planar problem."""

    def __init__(self, problem: PlanarProblem, steps: int, compiled: Compiled | None = None,
                 hold: str = "zoh", jit: bool = False):
        _check_problem(problem)
        self.problem = problem
        self.N = steps
        self.hold = hold  # "zoh": u (N, 2) per step (Algorithm 1); "foh": u (N+1, 2) at nodes
        self.c = compiled or compiled_for(  # its penalty: the plan's w_max (headroom)
            problem.vehicle.with_limits(w_max=problem.w_max_plan))
        self.jit = jit  # compile the sweeps to C (for Algorithm 1's thousands of passes)
        self.alpha = problem.terminal_weight
        self.idx = np.array(problem.terminal_indices)
        self.x_T = problem.x_goal[self.idx]
        self.x0 = np.append(problem.x_start, [0.0, 0.0])  # with energy and bound penalty

    def stage_inputs(self, u) -> np.ndarray:
        """The input at the four RK4 stages of each step: (N, 4, 2)."""
        if self.hold == "zoh":
            return np.repeat(u[:, None, :], 4, axis=1)
        mid = 0.5 * (u[:-1] + u[1:])
        return np.stack([u[:-1], mid, mid, u[1:]], axis=1)

    def _stages(self, u) -> np.ndarray:
        """The stage inputs as CasADi's forward map takes them: (2, 4 N), step-major."""
        return self.stage_inputs(u).reshape(self.N * 4, 2).T

    def forward(self, u: np.ndarray, T: float):
        """RK4 over tau with input u; returns (J, y (N+1, 10)):
        y = [x (8), energy [J], rotor-bound penalty [J]]."""
        forward, _ = self.c.sweeps(self.N, self.jit)
        y = np.empty((self.N + 1, 10))
        y[0] = self.x0
        y[1:] = forward(self.x0, self._stages(u), np.full((1, self.N), T)).full().T
        return self.cost(y), y

    def cost(self, y) -> float:
        """J = alpha ||x(1) - x_T||^2 + E(1) (+ rotor-bound penalty) [J] (eqs. 3, 6)."""
        e = y[-1, self.idx] - self.x_T
        return float(self.alpha * e @ e + y[-1, 8] + y[-1, 9])

    def backward(self, u: np.ndarray, T: float, y):
        """Discrete adjoint: lambda_k = dJ/dy_k (N+1, 10), dJ/du (shape of u), dJ/dT."""
        N = self.N
        _, backward = self.c.sweeps(N, self.jit)
        lam = np.zeros((N + 1, 10))
        lam[N, self.idx] = 2.0 * self.alpha * (y[N, self.idx] - self.x_T)
        lam[N, 8:10] = 1.0
        reverse = self._stages(u).reshape(2, N, 4)[:, ::-1].reshape(2, 4 * N)
        L, G, GT = backward(lam[N], y[N - 1::-1].T, reverse, np.full((1, N), T))
        lam[N - 1::-1] = L.full().T
        gs = G.full().reshape(2, N, 4)[:, ::-1].transpose(1, 2, 0)  # (N, 4, 2)
        gT = float(np.sum(GT.full()))
        if self.hold == "zoh":
            gu = gs.sum(axis=1)
        else:  # stage inputs are u_k, (u_k + u_k+1)/2 twice, u_k+1
            gu = np.zeros((N + 1, 2))
            gu[:-1] += gs[:, 0] + 0.5 * (gs[:, 1] + gs[:, 2])
            gu[1:] += gs[:, 3] + 0.5 * (gs[:, 1] + gs[:, 2])
        return lam, gu, gT

    def gradient(self, u, T):
        """(J, delta J/delta u per unit tau (shape of u), dJ/dT, y, lambda)."""
        J, y = self.forward(u, T)
        lam, gu, gT = self.backward(u, T, y)
        return J, gu / self.weights()[:, None], gT, y, lam

    def weights(self) -> np.ndarray:
        """Quadrature weight in tau of each input sample (turns dJ/du_k into dJ/du(tau))."""
        h = 1.0 / self.N
        if self.hold == "zoh":
            return np.full(self.N, h)
        w = np.full(self.N + 1, h)
        w[[0, -1]] = h / 2
        return w


def _check_problem(problem):
    require(problem.vehicle, "indirect", "--method indirect")
    if problem.terminal_weight is None:
        raise InputError("the indirect method (--method indirect) needs the terminal penalty "
                         "(it has no equality constraints): give terminal_weight (drop "
                         "--hard-terminal)")
