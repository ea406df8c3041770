"""Transcribe a :class:`~drake_energy.problems.Problem` with Drake and solve it.

The transcribed plant is :class:`ScaledFlight`, a LeafSystem on the same
:mod:`~drake_energy.dynamics` functions with scaled coordinates:

* rotor speeds relative to the reference speed ``w_ref`` (hover), inputs ``a / w_ref`` [1/s];
* the motors' electrical energy as an extra last state (x17 of morbidi2016) in kJ, so the
  collocation constraints integrate it (a knot-summed running cost lets rotor-speed spikes
  hide between knots).

The same code transcribes the 3D quadrotor (16 + 1 states) and the planar one of morbidi2021
(8 + 1 states); :class:`~drake_energy.dynamics.Model` says where the rotors are.

Solved by default with IPOPT and an exact Hessian (:mod:`~drake_energy.solvers`, the program
translated to CasADi); Drake's own IpoptSolver (limited-memory Hessian) and SNOPT are options.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.planning import DirectCollocation, DirectTranscription
from pydrake.solvers import ExpressionCost, QuadraticConstraint
from pydrake.symbolic import Expression, MakeVectorContinuousVariable, Variable
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.systems.scalar_conversion import TemplateSystem
from pydrake.trajectories import PiecewisePolynomial

from . import dynamics as dyn
from .errors import InputError
from .models import Model, model_of
from .params import Vehicle
from .problems import FixedTime, FreeTime, MinimumTime, Problem
from .results import Result
from .solvers import SOLVER_NAMES, SOLVERS, Dynamics, SolverSettings, Template, solve_program

E_REF = 1000.0  # energy scale [J]: the energy state is in kJ

# The inner Bernstein control points of w on the two halves of an interval, as
# g = w_k + h (p0 a_k + p1 a_k+1): see Transcription._bound_rotor_speed_between_knots.
INNER_CONTROL_POINTS = ((1 / 4, 0.0), (3 / 8, 1 / 8), (1 / 2, 1 / 4))


@TemplateSystem.define("ScaledFlight_")
def ScaledFlight_(T):
    class Impl(LeafSystem_[T]):
        """Quadrotor (3D or planar) + motor energy in scaled units, for transcription.

        State z = [rigid body (SI), w / w_ref, E / E_REF]; input v = a / w_ref [1/s].
        """

        def _construct(self, vehicle: Vehicle, w_ref: float, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.vehicle = vehicle
            self.w_ref = float(w_ref)
            model = model_of(vehicle)
            self.DeclareVectorInputPort("scaled_rotor_accel", model.n_u)
            self.DeclareContinuousState(model.n_x + 1)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.vehicle, other.w_ref, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            z = context.get_continuous_state_vector().CopyToVector()
            v = self.get_input_port(0).Eval(context)
            derivatives.get_mutable_vector().SetFromVector(
                scaled_rhs(z, v, self.vehicle, self.w_ref))

    return Impl


ScaledFlight = ScaledFlight_[None]


def scaled_rhs(z, v, vehicle: Vehicle, w_ref: float):
    """d/dt of the scaled state (n_x + 1) for scaled input (n_u); see :class:`ScaledFlight`."""
    model = model_of(vehicle)
    r0, nb = model.rotors.start, model.n_x - model.n_u
    # Element-wise products: numpy's ufuncs warn on object arrays of Expressions.
    w = [z[r0 + j] * w_ref for j in range(model.n_u)]
    a = [v[j] * w_ref for j in range(model.n_u)]
    f = model.rhs(list(z[:nb]) + w, a, vehicle)
    p = dyn.total_power(w, a, vehicle.energy)
    return np.array(list(f[:nb]) + list(v) + [p / E_REF])


def symbolic_plant(vehicle: Vehicle, w_ref: float):
    """:func:`scaled_rhs` traced once into a C++ ``SymbolicVectorSystem`` (same equations,
    evaluated in C++ by the transcription)."""
    model = model_of(vehicle)
    z = MakeVectorContinuousVariable(model.n_x + 1, "z")
    v = MakeVectorContinuousVariable(model.n_u, "v")
    f = scaled_rhs(np.array([Expression(s) for s in z]), np.array([Expression(s) for s in v]),
                   vehicle, w_ref)
    return SymbolicVectorSystem(state=z, input=v, dynamics=f)


def scale_state(x, w_ref, model: Model):
    """SI state (..., n_x) -> scaled rigid-body + rotor part (..., n_x)."""
    z = np.array(x, dtype=float, copy=True)
    z[..., model.rotors] /= w_ref
    return z


@dataclass(frozen=True)
class SolveOptions:
    """How to transcribe and solve.

    ``solver``: "ipopt" (exact Hessian, CasADi), "drake-ipopt" (Drake's IpoptSolver,
    limited-memory Hessian) or "snopt".  ``tol`` is IPOPT's tolerance on the scaled problem;
    the verification, not the tolerance, decides ``success``.  ``coarse_knots``: solve first
    on this many knots and start from that solution (0: off; measured, it no longer helps
    with the exact Hessian).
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
    time_limit_s: float | None = None  # wall time per solve [s]
    solver_options: tuple = ()  # extra (name, value) pairs passed to the solver
    progress: object = field(default=None, compare=False)  # progress(stats) every iteration
    drawn_eps: float | None = None  # smoothing of max(0, e*i) without regeneration [W]
    # (None: dynamics.DRAWN_POWER_EPS_W; pipeline.solve lowers it in steps when needed)
    mesh: tuple | None = None  # interval lengths as fractions of tf (knots - 1); None: even
    junctions: tuple = ()  # knot indices of the waypoints (with ``mesh``; see waypoint_mesh)
    max_knots: int = 401  # mesh refinement to the verification's accuracy stops here

    def __post_init__(self):
        if not isinstance(self.knots, int) or self.knots < 2:
            raise InputError(f"--knots must be an integer >= 2, got {self.knots}")
        if self.method not in ("collocation", "transcription"):
            raise InputError(f"--method must be 'collocation' or 'transcription', got "
                             f"'{self.method}'")
        if self.solver not in SOLVERS:
            raise InputError(f"--solver must be one of {', '.join(SOLVERS)}, got "
                             f"'{self.solver}'")
        if self.mesh is not None:
            m = np.asarray(self.mesh, float)
            if len(m) != self.knots - 1 or not np.all(m > 0) or abs(m.sum() - 1) > 1e-9:
                raise InputError(f"the mesh must be {self.knots - 1} positive fractions of tf "
                                 "summing to 1")
        if not isinstance(self.max_knots, int) or self.max_knots < 2:
            raise InputError(f"--max-knots must be an integer >= 2, got {self.max_knots}")

    def fractions(self) -> np.ndarray:
        """Each interval's length as a fraction of the flight time."""
        if self.mesh is None:
            return np.full(self.knots - 1, 1.0 / (self.knots - 1))
        return np.asarray(self.mesh, float)

    def settings(self) -> SolverSettings:
        """What :func:`~drake_energy.solvers.solve_program` needs of these options."""
        return SolverSettings(solver=self.solver, tol=self.tol,
                              constr_viol_tol=self.constr_viol_tol,
                              max_iterations=self.max_iterations, mu_init=self.mu_init,
                              time_limit_s=self.time_limit_s, print_level=self.print_level,
                              options=tuple(self.solver_options), callback=self.progress)


class Transcription:
    """A Drake trajectory program for one problem; ``prog`` is its MathematicalProgram.

    The scaled plant carries the vehicle model's states plus the energy (kJ) as its last
    state.  A formulation with other states or inputs (OCP-II in :mod:`thrust_torque`)
    overrides the hooks: ``state_names`` / ``input_names``, ``_make_plant``, ``_scale`` /
    ``_unscale`` (SI <-> scaled), ``_constrain_inputs`` and ``_guess_power``.
    """

    def __init__(self, problem: Problem, options: SolveOptions, *, between_knots=None):
        """``between_knots``: (interval, rotor) pairs whose rotor-speed bounds must hold inside
        the interval, not only at its knots, or "all" (None: at the knots only)."""
        self.problem = problem
        self.between_knots = between_knots
        self.options = options
        self.drawn_eps = (dyn.DRAWN_POWER_EPS_W if options.drawn_eps is None
                          else float(options.drawn_eps))
        self.model = problem.model
        self.w_ref = problem.vehicle.hover_speed
        self.plant = self._make_plant()
        self.context = context = self.plant.CreateDefaultContext()
        N = options.knots
        t = problem.time
        self.fractions = fr = options.fractions()
        if problem.via and len(options.junctions) != len(problem.via):
            raise InputError("a flight with waypoints needs their knots: use "
                             "waypoint_mesh(problem, knots) (drake_energy.solve does)")
        self.fixed_steps = t.tf * fr if isinstance(t, FixedTime) and not problem.via else None
        if options.method == "collocation" and problem.via:
            self.mt = self._waypoint_collocation(N, fr)
            self.interpolation = "first_order_hold"
        elif options.method == "collocation":
            if isinstance(t, FixedTime):
                h = t.tf * fr
                self.mt = DirectCollocation(self.plant, context, N, h.min(), h.max())
                if options.mesh is not None:  # each interval its own length
                    for k in range(N - 1):
                        self.mt.prog().AddBoundingBoxConstraint(h[k], h[k],
                                                                self.mt.time_step(k)[0])
            else:
                self.mt = DirectCollocation(self.plant, context, N, t.tf_min * fr.min(),
                                            t.tf_max * fr.max())
                if options.mesh is None:
                    self.mt.AddEqualTimeIntervalsConstraints()
                else:  # the intervals keep the mesh's proportions: h_k f_0 = h_0 f_k
                    h0 = self.mt.time_step(0)[0]
                    for k in range(1, N - 1):
                        self.mt.prog().AddLinearEqualityConstraint(
                            np.array([[fr[0], -fr[k]]]), [0.0],
                            np.array([self.mt.time_step(k)[0], h0]))
            self.interpolation = "first_order_hold"
        else:
            if not isinstance(t, FixedTime) or options.mesh is not None or problem.via:
                raise InputError("--method transcription supports a fixed end time (--tf) "
                                 "and an even mesh only; use --method collocation for free "
                                 "time, a budget, waypoints or a refined mesh")
            step = DirectTranscription.TimeStep(t.tf / (N - 1))
            self.mt = DirectTranscription(self.plant, context, N, step)
            self.interpolation = "zero_order_hold"
        self.prog = self.mt.prog()
        self._add_constraints_and_cost()

    # -- the formulation (hooks) ------------------------------------------------------
    @property
    def state_names(self) -> list:
        """SI state names, without the energy."""
        return list(self.model.state_names)

    @property
    def input_names(self) -> list:
        return list(self.model.input_names)

    def _make_plant(self):
        v = self.problem.vehicle
        return (symbolic_plant(v, self.w_ref) if self.options.plant == "symbolic"
                else ScaledFlight(v, self.w_ref))

    def _scale(self, x, u=None):
        """SI states (..., n) [and inputs] -> scaled ones (rotor speeds / w_ref)."""
        z = scale_state(x, self.w_ref, self.model)
        return z if u is None else (z, np.asarray(u, float) / self.w_ref)

    def _unscale(self, z, v):
        """Scaled knot states (N, n) and inputs (N, m) -> SI."""
        x = np.array(z, float)
        x[:, self.model.rotors] *= self.w_ref
        return x, np.asarray(v, float) * self.w_ref

    def _state_scale(self) -> np.ndarray:
        """d(scaled state) / d(SI state), energy excluded (n)."""
        scale = np.ones(len(self.state_names))
        scale[self.model.rotors] = 1.0 / self.w_ref
        return scale

    def _constrain_inputs(self, k: int):
        """The input constraints at knot k: |a| <= the rotor-acceleration bound."""
        amax = self.problem.accel_bound
        if amax is not None:
            self.prog.AddBoundingBoxConstraint(-amax / self.w_ref, amax / self.w_ref,
                                               self.mt.input(k))

    def _guess_power(self, x, u) -> np.ndarray:
        """Electrical power [W] of SI guess samples (M, n), (M, m)."""
        return dyn.total_power(x[:, self.model.rotors].T, u.T, self.problem.vehicle.energy)

    # -- building ---------------------------------------------------------------------
    def _add_constraints_and_cost(self):
        p, mt, prog, m = self.problem, self.mt, self.prog, self.model
        N, n = self.options.knots, len(self.state_names)
        z0 = np.append(self._scale(p.x_start[:n]), 0.0)
        zf = self._scale(p.x_goal[:n])
        prog.AddBoundingBoxConstraint(z0, z0, mt.initial_state())
        fixed = [i for i in p.terminal_indices if i < n]
        final = mt.final_state()
        if p.terminal_weight is None:
            prog.AddBoundingBoxConstraint(zf[fixed], zf[fixed], final[fixed])
        else:
            # morbidi2021 eq. (3): h = alpha ||x(T) - x_T||^2 [J], here in kJ like the energy.
            prog.AddQuadraticErrorCost(np.eye(len(fixed)) * p.terminal_weight / E_REF,
                                       zf[fixed], final[fixed])
        lo, hi = p.state_lower_upper()
        lo, hi = self._scale(lo[:n]), self._scale(hi[:n])
        for k in range(N):
            prog.AddBoundingBoxConstraint(lo, hi, mt.state(k)[:n])
            self._constrain_inputs(k)
        pairs = self.between_knots
        if pairs == "all":
            pairs = [(k, j) for k in range(N - 1) for j in range(m.n_u)]
        if isinstance(mt, DirectCollocation) and pairs:
            self._bound_rotor_speed_between_knots(lo[m.rotors], hi[m.rotors], pairs)
        energy_final = mt.final_state()[n]
        self.drawn, self.templates = None, []
        if not p.regeneration:
            # The battery gives what the drives draw: the energy of each interval counted
            # per motor where positive, by its own quadrature (below); the cost and the
            # budget are on that, the net energy state stays as what regeneration would net.
            energy_final = self._add_drawn_energy()
        t = p.time
        if isinstance(t, (FixedTime, FreeTime)):
            prog.AddLinearCost(energy_final)
        elif isinstance(t, MinimumTime):
            steps = np.array([mt.time_step(k)[0] for k in range(N - 1)])
            prog.AddLinearCost(np.ones(N - 1), 0.0, steps)
        else:
            e_tot = t.energy_J / E_REF
            prog.AddBoundingBoxConstraint(e_tot, e_tot, energy_final)
            self._add_running_cost(lambda v: t.eta + t.effort_weight * self.w_ref**2
                                   * sum(v[j] * v[j] for j in range(m.n_u)))

    def _add_drawn_energy(self):
        """Per-interval drawn energy D_k [kJ] = int sum_j max(0, e_j i_j) dt, one variable per
        interval: the rotor speed is exactly quadratic and the acceleration linear inside an
        interval (first-order hold), so each motor's power is a known polynomial there,
        integrated by 8-point Gauss-Legendre of its smoothed positive part
        (``dynamics.drawn_power``).  Evaluating max(0, p) only at the collocation points
        (knots and midpoints) was exploited: bang-bang accelerations between knots hid
        20-40 % of the drawn energy (morbidi2021 Case 1: 468 J against 612 J replayed).
        Returns the expression of the total (kJ)."""
        mt, prog, m = self.mt, self.prog, self.model
        N, energy = self.options.knots, self.problem.vehicle.energy
        nodes, weights = np.polynomial.legendre.leggauss(8)
        nodes, weights = 0.5 * (nodes + 1.0), 0.5 * weights  # on [0, 1]
        fixed = self.fixed_steps is not None
        # One template, D - h sum_q weight_q drawn(w(c_q), a(c_q)) [J], in scaled variables
        # (D [kJ], w0 / w_ref, a0 / w_ref, a1 / w_ref; h a variable or, fixed, a parameter).
        D, h = Variable("D"), Variable("h")
        w0 = [Variable(f"w{j}") for j in range(m.n_u)]
        a0 = [Variable(f"a{j}") for j in range(m.n_u)]
        a1 = a0 if self.interpolation == "zero_order_hold" else [
            Variable(f"b{j}") for j in range(m.n_u)]  # (ZOH: the input holds a_k)
        total = 0.0
        for c, weight in zip(nodes, weights):
            a = [(a0[j] + (a1[j] - a0[j]) * c) * self.w_ref for j in range(m.n_u)]
            w = [(w0[j] + h * (a0[j] * c + (a1[j] - a0[j]) * c * c / 2)) * self.w_ref
                 for j in range(m.n_u)]
            total = total + weight * dyn.drawn_power(w, a, energy, self.drawn_eps)
        slots = [D] + ([] if fixed else [h]) + w0 + a0 + (
            [] if a1 is a0 else a1)
        self.templates = [Template(tuple(slots), (h,) if fixed else (),
                                   (D * E_REF - h * total,))]
        self.drawn = prog.NewContinuousVariables(N - 1, "drawn_kJ")
        prog.AddBoundingBoxConstraint(0.0, np.inf, self.drawn)
        h_fixed = self.fixed_steps
        for k in range(N - 1):
            inputs = list(mt.input(k)) + ([] if a1 is a0 else list(mt.input(k + 1)))
            variables = ([self.drawn[k]] + ([] if fixed else [mt.time_step(k)[0]])
                         + list(mt.state(k)[m.rotors]) + inputs)
            self.templates[0].add(prog, variables, [h_fixed[k]] if fixed else [], 0.0, 0.0)
        return sum(self.drawn[k] for k in range(N - 1))

    def _waypoint_collocation(self, N: int, fr: np.ndarray):
        """DirectCollocation for a flight through waypoints: one phase per segment, each
        with its own time step (the intervals of a segment keep the mesh's proportions and
        share its free duration), the full state continuous at the junction knots (they are
        knots), the waypoint's position imposed there (and zero velocity with ``stop``);
        the total time fixed or within bounds, a waypoint's passing time where given."""
        p, t = self.problem, self.problem.time
        lo = getattr(t, "tf_min", getattr(t, "tf", 0.0))
        hi = getattr(t, "tf_max", getattr(t, "tf", 0.0))
        mt = DirectCollocation(self.plant, self.context, N, 1e-3 * lo * fr.min(), hi)
        prog = mt.prog()
        h = [mt.time_step(k)[0] for k in range(N - 1)]
        bounds = [0, *self.options.junctions, N - 1]
        for s in range(len(bounds) - 1):  # within a segment: h_k f_first = h_first f_k
            first = bounds[s]
            for k in range(first + 1, bounds[s + 1]):
                prog.AddLinearEqualityConstraint(np.array([[fr[first], -fr[k]]]), [0.0],
                                                 np.array([h[k], h[first]]))
        if isinstance(t, FixedTime):
            prog.AddLinearEqualityConstraint(np.ones((1, N - 1)), [t.tf], np.array(h))
        else:
            prog.AddLinearConstraint(np.ones((1, N - 1)), [t.tf_min], [t.tf_max], np.array(h))
        m = self.model
        for w, j in zip(p.via, self.options.junctions):
            x = mt.state(j)
            position = np.array([x[i] for i in m.position])
            prog.AddBoundingBoxConstraint(np.array(w.position, float),
                                          np.array(w.position, float), position)
            if w.stop:
                prog.AddBoundingBoxConstraint(0.0, 0.0, np.array([x[i] for i in m.velocity]))
            if w.time is not None:
                prog.AddLinearEqualityConstraint(np.ones((1, j)), [w.time], np.array(h[:j]))
        return mt

    def _add_running_cost(self, g):
        """int g(v) dt as Drake's AddRunningCost writes it (trapezoid over the knots for
        collocation, g h per step for Euler), but as ExpressionCosts: Drake would parse a
        polynomial of degree > 2 into a PolynomialCost, which has no symbolic form for the
        exact-Hessian backend."""
        mt, prog, N = self.mt, self.prog, self.options.knots
        gk = [g(mt.input(k)) for k in range(N)]
        for i in range(N - 1):
            if isinstance(mt, DirectCollocation):
                term = mt.time_step(i)[0] / 2 * (gk[i] + gk[i + 1])
            else:
                term = gk[i] * mt.fixed_time_step()
            cost = ExpressionCost(term if isinstance(term, Expression) else Expression(term))
            prog.AddCost(cost, cost.vars())

    def _bound_rotor_speed_between_knots(self, lo, hi, pairs):
        """Rotor speed bounds that hold everywhere inside the intervals ``pairs`` (interval,
        rotor), not only at their knots.

        With a first-order-hold input the rotor speed is exactly quadratic in an interval,
        w(c h) = w_k + h (a_k c + (a_k+1 - a_k) c^2 / 2), c in [0, 1].  Bounding only the
        knots let the optimizer overshoot w_max between them (seen: +28 rad/s at 31 knots on
        a free-time Phantom 2 flight).  Split at c = 1/2, each half is a quadratic whose
        Bernstein control points are w_k, w_k + h a_k / 4, w(1/2) = w_k + h (3 a_k + a_k+1)
        / 8 and w_k + h (2 a_k + a_k+1) / 4, w_k+1; a quadratic lies in the convex hull of
        its control points, so bounding the three inner ones (the knots already are) bounds
        the whole interval rigorously.  It is exact where the interval is straight or peaks
        at c = 1/2 and conservative by at most h |a_k+1 - a_k| / 32.  (Sampling five points
        with a margin h |a_k+1 - a_k| / 128 took ten rows, 40-47 IPOPT iterations on Q1's
        missions and ended 0.01-0.4 J higher; these three rows take 25-30.)
        """
        mt, prog = self.mt, self.prog
        fixed_h = self.fixed_steps
        rotors = self.model.rotors
        coef = INNER_CONTROL_POINTS
        for k, j in pairs:
            w0, a0, a1 = mt.state(k)[rotors][j], mt.input(k)[j], mt.input(k + 1)[j]
            if fixed_h is not None:  # h is a constant: linear constraints
                A = np.zeros((len(coef), 3))
                A[:, 0] = 1.0
                A[:, 1] = [fixed_h[k] * p0 for p0, _ in coef]
                A[:, 2] = [fixed_h[k] * p1 for _, p1 in coef]
                prog.AddLinearConstraint(A, np.full(len(coef), lo[j]),
                                         np.full(len(coef), hi[j]), np.array([w0, a0, a1]))
                continue
            # Free time: g is quadratic in (h, w0, a0, a1); QuadraticConstraint runs in C++
            # (an expression constraint made the solve three times slower per iteration).
            h = mt.time_step(k)[0]
            b = np.array([0.0, 1.0, 0.0, 0.0])
            for p0, p1 in coef:
                Q = np.zeros((4, 4))
                Q[0, 2] = Q[2, 0] = p0
                Q[0, 3] = Q[3, 0] = p1
                prog.AddConstraint(QuadraticConstraint(Q, b, lo[j], hi[j]),
                                   np.array([h, w0, a0, a1]))

    def set_initial_guess(self, t, x, u):
        """Initial guess from SI samples ``t`` (M), states ``x`` (M, n), inputs ``u`` (M, m)."""
        z, v = self._scale(x, u)
        energy = dyn.cumulative_trapezoid(self._guess_power(x, u), t)
        Z = np.column_stack([z, energy / E_REF]).T
        V = np.asarray(v, float).T
        x_traj = PiecewisePolynomial.FirstOrderHold(t, Z)
        u_traj = PiecewisePolynomial.FirstOrderHold(t, V)
        self.mt.SetInitialTrajectory(u_traj, x_traj)
        N = self.options.knots
        h = (t[-1] - t[0]) * self.fractions
        if self.drawn is not None:  # the guess's drawn energy per interval [kJ]
            drawn = dyn.cumulative_trapezoid(dyn.drawn_power(
                x[:, self.model.rotors].T, np.asarray(u, float).T,
                self.problem.vehicle.energy), t)
            knots = t[0] + np.concatenate([[0.0], np.cumsum(h)])
            self.prog.SetInitialGuess(self.drawn, np.diff(np.interp(knots, t, drawn)) / E_REF)
        if isinstance(self.mt, DirectTranscription):
            return
        for k in range(N - 1):
            self.prog.SetInitialGuess(self.mt.time_step(k)[0], h[k])

    # -- solving ----------------------------------------------------------------------
    def solve(self):
        """Run the solver; a :class:`~drake_energy.solvers.ProgramResult`."""
        return solve_program(self.prog, self.options.settings(),
                             dynamics=Dynamics.of(self.mt, self.plant, self.context),
                             templates=self.templates)

    def extract(self, result) -> Result:
        """Knot values in SI units as a (not yet verified) :class:`Result`."""
        mt = self.mt
        N = self.options.knots
        if isinstance(mt, DirectCollocation):
            t = mt.GetSampleTimes(result.drake)
        else:
            t = np.linspace(0.0, self.problem.time.tf, N)
        Z = np.column_stack([result.GetSolution(mt.state(k)) for k in range(N)]).T
        V = np.column_stack([result.GetSolution(mt.input(k)) for k in range(N)]).T
        n = len(self.state_names)
        x, u = self._unscale(Z[:, :n], V)
        energy = Z[:, n] * E_REF
        net = {}
        if self.drawn is not None:  # the energy the battery gives: drawn, per interval
            net = dict(energy_net_J=float(energy[-1]), drawn_power_eps_W=self.drawn_eps)
            drawn = np.asarray(result.GetSolution(self.drawn), float)
            energy = np.concatenate([[0.0], np.cumsum(drawn)]) * E_REF
        xdot = (self._knot_rates(Z, V, x, u) if isinstance(mt, DirectCollocation)
                and np.all(np.isfinite(Z)) else None)
        cost = float(result.get_optimal_cost())
        # energy (+ penalty) [J]; a time objective (budget, minimum time) is in seconds
        energy_objective = isinstance(self.problem.time, (FixedTime, FreeTime))
        objective = cost * E_REF if energy_objective else None
        costate = self.collocation_costate(result, np.diff(t)) if result.is_success() else None
        return Result(
            t=np.asarray(t, float), state_names=self.state_names + ["energy_J"],
            x=np.column_stack([x, energy]), input_names=self.input_names, u=u,
            input_interpolation=self.interpolation, energy_J=float(energy[-1]),
            tf_s=float(t[-1]), success=bool(result.is_success()), solver=result.solver,
            solver_status=result.status, iterations=result.iterations,
            solve_time_s=result.seconds, vehicle=self.problem.vehicle.name, knots=N,
            method=self.options.method, solver_name=SOLVER_NAMES[result.solver],
            solver_converged=bool(result.is_success()), objective_J=objective,
            problem=self.problem.describe(), xdot=xdot,
            extra=dict(build_time_s=result.build_seconds, solver_cached=result.cached,
                       **self._waypoint_report(t),
                       collocation_costate=costate, **net,
                       **({} if energy_objective else dict(objective_s=cost))))

    def _knot_rates(self, Z, V, x, u) -> np.ndarray:
        """d/dt of the SI knot states, energy last [W]: the plant's derivatives at each knot
        (the slopes of DirectCollocation's cubic Hermite), unscaled (the scaling is linear).
        Without regeneration the energy column is the drawn energy, its rate the drawn
        power."""
        ctx = self.plant.CreateDefaultContext()
        port = self.plant.get_input_port(0)
        rates = []
        for z, v in zip(Z, V):
            ctx.SetContinuousState(z)
            port.FixValue(ctx, v)
            rates.append(self.plant.EvalTimeDerivatives(ctx).CopyToVector())
        R = np.array(rates)
        n = len(self.state_names)
        xd, _ = self._unscale(R[:, :n], V)
        power = R[:, n] * E_REF
        if self.drawn is not None:
            r = self.model.rotors
            power = np.array(dyn.drawn_power(x[:, r].T, u.T, self.problem.vehicle.energy,
                                             self.drawn_eps), float)
        return np.column_stack([xd, power])

    def _waypoint_report(self, t) -> dict:
        if not self.problem.via:
            return {}
        return dict(waypoints=[dict(position=list(w.position), knot=int(j), time_s=float(t[j]),
                                    stop=w.stop)
                               for w, j in zip(self.problem.via, self.options.junctions)])

    def collocation_costate(self, result, h) -> list | None:
        """dJ/dx [J per SI unit] at each interval's midpoint from the collocation multipliers.

        Drake's constraint is c_k = 3/(2h) (z_k+1 - z_k) - (f_k + f_k+1)/4 - f(x_c, u_c) = 0
        and its dual nu_k = d(optimal cost)/d(bound of c_k).  Shifting the bound by b moves
        z_k+1 by 2h b / 3, so dJ/dz(t_mid) = 3 nu_k / (2 h); then undo the kJ cost and the
        rotor-speed scaling.  The last entry (energy) should be 1.
        """
        if not isinstance(self.mt, DirectCollocation):
            return None
        bindings = [b for b in self.prog.GetAllConstraints()
                    if type(b.evaluator()).__name__ == "DirectCollocationConstraint"]
        if len(bindings) != len(h):
            return None
        scale = np.append(self._state_scale(), 1.0 / E_REF)
        rows = [1.5 / hk * np.asarray(result.GetDualSolution(b)) * E_REF * scale
                for b, hk in zip(bindings, h)]
        return np.array(rows).tolist()


# -- initial guess ----------------------------------------------------------------------
def segment_durations(problem, tf: float) -> np.ndarray:
    """Guess durations [s] of the segments between start, waypoints and goal: the given
    passing times, the rest of ``tf`` shared by segment length."""
    points = np.array(problem.waypoint_positions, float)
    lengths = np.maximum(np.linalg.norm(np.diff(points, axis=0), axis=1), 1e-3)
    times = [0.0] + [w.time for w in problem.via] + [tf]
    out = np.zeros(len(lengths))
    s = 0
    while s < len(lengths):  # runs of segments between two known times
        e = s + 1
        while times[e] is None:
            e += 1
        span = times[e] - times[s]
        out[s:e] = span * lengths[s:e] / lengths[s:e].sum()
        s = e
    return out


def waypoint_mesh(problem, knots: int, tf: float | None = None) -> tuple:
    """(mesh, junctions) for a flight through waypoints: the intervals shared out by the
    segments' guess durations (at least two each), even within a segment."""
    d = segment_durations(problem, problem.tf_guess() if tf is None else tf)
    S = len(d)
    if knots - 1 < 2 * S:
        raise InputError(f"--knots {knots} is too few for {S} segments (at least "
                         f"{2 * S + 1})")
    n = np.maximum(2, np.round((knots - 1) * d / d.sum()).astype(int))
    while n.sum() != knots - 1:  # fix the rounding on the longest / shortest segment
        i = int(np.argmax(n)) if n.sum() > knots - 1 else int(np.argmin(n))
        n[i] += -1 if n.sum() > knots - 1 else 1
    mesh = np.concatenate([np.full(k, di / d.sum() / k) for k, di in zip(n, d)])
    return tuple(mesh), tuple(int(j) for j in np.cumsum(n)[:-1])


def waypoint_guess(problem, tf: float, samples: int = 401):
    """The flatness guess through the waypoints: rest to rest on each segment (a stop at
    every waypoint), the yaw shared out by length; durations by :func:`segment_durations`."""
    from dataclasses import replace
    points = problem.waypoint_positions
    d = segment_durations(problem, tf)
    yaw = {}
    if hasattr(problem, "goal_yaw"):
        frac = np.concatenate([[0.0], np.cumsum(d) / d.sum()])
        yaw = [problem.start_yaw + f * (problem.goal_yaw - problem.start_yaw) for f in frac]
    ts, xs, us, t0 = [], [], [], 0.0
    for s in range(len(d)):
        kw = dict(start_yaw=yaw[s], goal_yaw=yaw[s + 1]) if yaw else {}
        sub = replace(problem, start=points[s], goal=points[s + 1], via=(),
                      time=FixedTime(float(d[s])), **kw)
        m = max(20, int(samples * d[s] / d.sum()))
        t, x, u = problem.model.flat_guess(sub, float(d[s]), m)
        keep = slice(1, None) if s else slice(None)
        ts.append(t[keep] + t0)
        xs.append(x[keep])
        us.append(u[keep])
        t0 += d[s]
    return np.concatenate(ts), np.concatenate(xs), np.concatenate(us)


def interpolate_result(result: Result, samples: int = 401):
    """Resample a result on a uniform grid from its own interpolants (cubic Hermite states
    for collocation, the input's hold): ``t``, ``x`` (energy dropped), ``u``, SI."""
    t = np.linspace(result.t[0], result.t[-1], samples)
    x, u = result.sample(t)
    return t, x[:, :len(result.state_names) - 1], u
