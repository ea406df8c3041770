"""Transcribe a :class:`~drake_energy.problems.Problem` with Drake and solve it.

The transcribed plant is :class:`ScaledFlight`, a LeafSystem on the same
:mod:`~drake_energy.dynamics` functions with scaled coordinates:

* rotor speeds relative to the reference speed ``w_ref`` (hover), inputs ``a / w_ref`` [1/s];
* the motors' electrical energy as an extra last state (x17 of morbidi2016) in kJ, so the
  collocation constraints integrate it (a knot-summed running cost lets rotor-speed spikes
  hide between knots).

The same code transcribes the 3D quadrotor (16 + 1 states) and the planar one of morbidi2021
(8 + 1 states); :class:`~drake_energy.dynamics.Model` says where the rotors are.

Solved with IPOPT by default (Drake's build: limited-memory Hessian, SPRAL); SNOPT optional.
"""

from __future__ import annotations

import os
import re
import tempfile
import time
from dataclasses import dataclass, replace

import numpy as np
from pydrake.planning import DirectCollocation, DirectTranscription
from pydrake.solvers import IpoptSolver, QuadraticConstraint, SnoptSolver, SolverOptions
from pydrake.symbolic import Expression, MakeVectorContinuousVariable
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.systems.scalar_conversion import TemplateSystem
from pydrake.trajectories import PiecewisePolynomial

from . import dynamics as dyn
from .errors import InputError
from .params import Vehicle
from .problems import FixedEnergy, FixedTime, FreeTime, Problem
from .results import Result

E_REF = 1000.0  # energy scale [J]: the energy state is in kJ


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
            model = dyn.model_of(vehicle)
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
    model = dyn.model_of(vehicle)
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
    model = dyn.model_of(vehicle)
    z = MakeVectorContinuousVariable(model.n_x + 1, "z")
    v = MakeVectorContinuousVariable(model.n_u, "v")
    f = scaled_rhs(np.array([Expression(s) for s in z]), np.array([Expression(s) for s in v]),
                   vehicle, w_ref)
    return SymbolicVectorSystem(state=z, input=v, dynamics=f)


def scale_state(x, w_ref, model: dyn.Model = dyn.MODEL_3D):
    """SI state (..., n_x) -> scaled rigid-body + rotor part (..., n_x)."""
    z = np.array(x, dtype=float, copy=True)
    z[..., model.rotors] /= w_ref
    return z


@dataclass(frozen=True)
class SolveOptions:
    """How to transcribe and solve.

    ``coarse_knots``: solve first on this many knots and start the fine solve from that
    solution (0: off; None: 31 knots when ``knots`` > 45).  IPOPT tolerances act on the scaled problem; the verification, not
    the tolerance, decides ``success``.
    """

    knots: int = 101
    method: str = "collocation"  # or "transcription" (explicit Euler, fixed time only)
    solver: str = "ipopt"  # or "snopt"
    max_iterations: int = 3000
    tol: float = 1e-6
    acceptable_tol: float = 1e-2
    acceptable_obj_change_tol: float = 1e-7
    constr_viol_tol: float = 1e-8
    mu_init: float = 1e-8  # monotone barrier from a small mu: the guess is near feasible
    memory: int = 50  # IPOPT limited_memory_max_history
    coarse_knots: int | None = None
    plant: str = "symbolic"  # "symbolic": SymbolicVectorSystem of scaled_rhs; "leaf": ScaledFlight
    print_level: int = 0
    log_file: str = ""  # keep the IPOPT iteration log here
    solver_options: tuple = ()  # extra (name, value) pairs passed to the solver
    bound_between_knots: bool = False  # set by solve() when the knots-only solve overshoots

    def __post_init__(self):
        if not isinstance(self.knots, int) or self.knots < 2:
            raise InputError(f"--knots must be an integer >= 2, got {self.knots}")
        if self.method not in ("collocation", "transcription"):
            raise InputError(f"--method must be 'collocation' or 'transcription', got "
                             f"'{self.method}'")
        if self.solver not in SOLVERS:
            raise InputError(f"--solver must be one of {', '.join(SOLVERS)}, got "
                             f"'{self.solver}'")


SOLVERS = ("ipopt", "snopt")


class Transcription:
    """A Drake trajectory program for one problem; ``prog`` is its MathematicalProgram."""

    def __init__(self, problem: Problem, options: SolveOptions):
        self.problem = problem
        self.options = options
        v = problem.vehicle
        self.model = problem.model
        self.w_ref = v.hover_speed
        self.plant = (symbolic_plant(v, self.w_ref) if options.plant == "symbolic"
                      else ScaledFlight(v, self.w_ref))
        context = self.plant.CreateDefaultContext()
        N = options.knots
        t = problem.time
        if options.method == "collocation":
            if isinstance(t, FixedTime):
                h = t.tf / (N - 1)
                self.mt = DirectCollocation(self.plant, context, N, h, h)
            else:
                self.mt = DirectCollocation(self.plant, context, N, t.tf_min / (N - 1),
                                            t.tf_max / (N - 1))
                self.mt.AddEqualTimeIntervalsConstraints()
            self.interpolation = "first_order_hold"
        else:
            if not isinstance(t, FixedTime):
                raise InputError("--method transcription supports a fixed end time (--tf) "
                                 "only; use --method collocation for free time or a budget")
            step = DirectTranscription.TimeStep(t.tf / (N - 1))
            self.mt = DirectTranscription(self.plant, context, N, step)
            self.interpolation = "zero_order_hold"
        self.prog = self.mt.prog()
        self._add_constraints_and_cost()

    # -- building ---------------------------------------------------------------------
    def _add_constraints_and_cost(self):
        p, mt, prog, m = self.problem, self.mt, self.prog, self.model
        N, n = self.options.knots, self.model.n_x
        z0 = np.append(scale_state(p.x_start, self.w_ref, m), 0.0)
        zf = scale_state(p.x_goal, self.w_ref, m)
        prog.AddBoundingBoxConstraint(z0, z0, mt.initial_state())
        fixed = list(p.terminal_indices)
        final = mt.final_state()
        if p.terminal_weight is None:
            prog.AddBoundingBoxConstraint(zf[fixed], zf[fixed], final[fixed])
        else:
            # morbidi2021 eq. (3): h = alpha ||x(T) - x_T||^2 [J], here in kJ like the energy.
            prog.AddQuadraticErrorCost(np.eye(len(fixed)) * p.terminal_weight / E_REF,
                                       zf[fixed], final[fixed])
        lo, hi = p.state_lower_upper()
        lo, hi = scale_state(lo, self.w_ref, m), scale_state(hi, self.w_ref, m)
        amax = p.accel_bound
        for k in range(N):
            prog.AddBoundingBoxConstraint(lo, hi, mt.state(k)[:n])
            if amax is not None:
                bound = amax / self.w_ref
                prog.AddBoundingBoxConstraint(-bound, bound, mt.input(k))
        if isinstance(mt, DirectCollocation) and self.options.bound_between_knots:
            self._bound_rotor_speed_between_knots(lo[m.rotors], hi[m.rotors])
        energy_final = mt.final_state()[n]
        t = p.time
        if isinstance(t, (FixedTime, FreeTime)):
            prog.AddLinearCost(energy_final)
        else:
            e_tot = t.energy_J / E_REF
            prog.AddBoundingBoxConstraint(e_tot, e_tot, energy_final)
            vv = mt.input()
            effort = sum(vv[j] * vv[j] for j in range(m.n_u))  # element-wise: no numpy warning
            mt.AddRunningCost(t.eta + t.effort_weight * self.w_ref**2 * effort)

    def _bound_rotor_speed_between_knots(self, lo, hi):
        """Rotor speed bounds that hold everywhere inside each interval, not only at knots.

        With a first-order-hold input the rotor speed is exactly quadratic in an interval,
        w(c h) = w_k + h (a_k c + (a_k+1 - a_k) c^2 / 2), with curvature (a_k+1 - a_k) / h.
        Bounding only the knots let the optimizer overshoot w_max between them (seen:
        +28 rad/s at 31 knots on a free-time Phantom 2 flight).  Any point of the interval
        lies within h/8 of one of c = 0, 1/4, 1/2, 3/4, 1, where the quadratic differs from
        its extremum by at most |a_k+1 - a_k| h / 128; requiring
        lo <= w(c h) +- (a_k+1 - a_k) h / 128 <= hi at those five points bounds the whole
        interval (conservative by at most that margin).
        """
        mt, prog = self.mt, self.prog
        t = self.problem.time
        fixed_h = t.tf / (self.options.knots - 1) if isinstance(t, FixedTime) else None
        terms = [(c, sigma) for c in (0.0, 0.25, 0.5, 0.75, 1.0) for sigma in (1.0, -1.0)]
        rotors, n_u = self.model.rotors, self.model.n_u
        for k in range(self.options.knots - 1):
            w0, a0, a1 = mt.state(k)[rotors], mt.input(k), mt.input(k + 1)
            # g = w0 + h a0 (c - c^2/2 - sigma/128) + h a1 (c^2/2 + sigma/128)
            coef = [(c - c * c / 2 - sigma / 128, c * c / 2 + sigma / 128)
                    for c, sigma in terms]
            if fixed_h is not None:  # h is a constant: linear constraints
                A = np.zeros((len(coef), 3))
                A[:, 0] = 1.0
                A[:, 1] = [fixed_h * p0 for p0, _ in coef]
                A[:, 2] = [fixed_h * p1 for _, p1 in coef]
                for j in range(n_u):
                    prog.AddLinearConstraint(A, np.full(len(coef), lo[j]),
                                             np.full(len(coef), hi[j]),
                                             np.array([w0[j], a0[j], a1[j]]))
                continue
            # Free time: g is quadratic in (h, w0, a0, a1); QuadraticConstraint runs in C++
            # (an expression constraint made the solve three times slower per iteration).
            h = mt.time_step(k)[0]
            b = np.array([0.0, 1.0, 0.0, 0.0])
            for p0, p1 in coef:
                Q = np.zeros((4, 4))
                Q[0, 2] = Q[2, 0] = p0
                Q[0, 3] = Q[3, 0] = p1
                for j in range(n_u):
                    prog.AddConstraint(QuadraticConstraint(Q, b, lo[j], hi[j]),
                                       np.array([h, w0[j], a0[j], a1[j]]))

    def set_initial_guess(self, t, x, u):
        """Initial guess from SI knots ``t`` (M), states ``x`` (M, n_x), inputs ``u`` (M, n_u)."""
        z = scale_state(x, self.w_ref, self.model)
        power = dyn.total_power(x[:, self.model.rotors].T, u.T, self.problem.vehicle.energy)
        energy = dyn.cumulative_trapezoid(power, t)
        Z = np.column_stack([z, energy / E_REF]).T
        V = (u / self.w_ref).T
        x_traj = PiecewisePolynomial.FirstOrderHold(t, Z)
        u_traj = PiecewisePolynomial.FirstOrderHold(t, V)
        self.mt.SetInitialTrajectory(u_traj, x_traj)
        if isinstance(self.mt, DirectTranscription):
            return
        N = self.options.knots
        h = (t[-1] - t[0]) / (N - 1)
        for k in range(N - 1):
            self.prog.SetInitialGuess(self.mt.time_step(k)[0], h)

    # -- solving ----------------------------------------------------------------------
    def solve(self):
        """Run the solver; return ``(mathematical_program_result, iterations, seconds)``."""
        return run_solver(self.prog, self.options)

    def extract(self, result, iterations, seconds) -> Result:
        """Knot values in SI units as a (not yet verified) :class:`Result`."""
        mt = self.mt
        N = self.options.knots
        if isinstance(mt, DirectCollocation):
            t = mt.GetSampleTimes(result)
        else:
            t = np.linspace(0.0, self.problem.time.tf, N)
        Z = np.column_stack([result.GetSolution(mt.state(k)) for k in range(N)]).T
        V = np.column_stack([result.GetSolution(mt.input(k)) for k in range(N)]).T
        m = self.model
        x = Z[:, :m.n_x].copy()
        x[:, m.rotors] *= self.w_ref
        energy = Z[:, m.n_x] * E_REF
        u = V * self.w_ref
        status = _status_string(result)
        objective = float(result.get_optimal_cost()) * E_REF  # energy (+ penalty) [J]
        costate = self.collocation_costate(result, np.diff(t)) if result.is_success() else None
        return Result(
            t=np.asarray(t, float), state_names=list(m.state_names) + ["energy_J"],
            x=np.column_stack([x, energy]), input_names=list(m.input_names), u=u,
            input_interpolation=self.interpolation, energy_J=float(energy[-1]),
            tf_s=float(t[-1]), success=bool(result.is_success()), solver=self.options.solver,
            solver_status=status, iterations=iterations, solve_time_s=seconds,
            vehicle=self.problem.vehicle.name, problem=describe(self.problem),
            extra=dict(knots=N, method=self.options.method, objective_J=objective,
                       solver_converged=bool(result.is_success()),
                       collocation_costate=costate))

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
        m = self.model
        scale = np.ones(m.n_x + 1)
        scale[m.rotors] = 1.0 / self.w_ref
        scale[m.n_x] = 1.0 / E_REF
        rows = [1.5 / hk * np.asarray(result.GetDualSolution(b)) * E_REF * scale
                for b, hk in zip(bindings, h)]
        return np.array(rows).tolist()


def run_solver(prog, o: "SolveOptions"):
    """Solve ``prog`` as ``o`` says; return ``(mathematical_program_result, iterations, s)``."""
    opts = SolverOptions()
    log = None
    if o.solver == "ipopt":
        solver = IpoptSolver()
        sid = solver.solver_id()
        for k, val in (("limited_memory_max_history", o.memory), ("tol", o.tol),
                       ("acceptable_tol", o.acceptable_tol), ("acceptable_iter", 5),
                       ("acceptable_constr_viol_tol", o.constr_viol_tol * 100),
                       ("acceptable_obj_change_tol", o.acceptable_obj_change_tol),
                       ("constr_viol_tol", o.constr_viol_tol),
                       ("max_iter", o.max_iterations), ("print_level", o.print_level),
                       ("mu_strategy", "monotone"), ("mu_init", o.mu_init)):
            opts.SetOption(sid, k, val)
        if o.log_file:
            log = o.log_file
        else:
            fd, log = tempfile.mkstemp(suffix=".ipopt.txt")
            os.close(fd)
        opts.SetOption(sid, "output_file", log)
        opts.SetOption(sid, "file_print_level", 5 if o.log_file else 3)
    else:
        solver = SnoptSolver()
        sid = solver.solver_id()
        if not solver.available() or not solver.enabled():
            raise InputError("SNOPT is not available in this Drake build; use --solver ipopt")
        opts.SetOption(sid, "Major iterations limit", o.max_iterations)
    for k, val in o.solver_options:
        opts.SetOption(sid, k, val)
    start = time.perf_counter()
    result = solver.Solve(prog, None, opts)
    seconds = time.perf_counter() - start
    iterations = None
    if log is not None:
        text = open(log).read()
        if not o.log_file:
            os.unlink(log)
        found = re.findall(r"Number of Iterations\.+:\s*(\d+)", text)
        iterations = int(found[-1]) if found else None
    return result, iterations, seconds


def _status_string(result) -> str:
    name = result.get_solution_result().name
    try:
        details = result.get_solver_details()
        if hasattr(details, "ConvertStatusToString"):
            return f"{name} ({details.ConvertStatusToString()})"
        if hasattr(details, "info"):
            return f"{name} (SNOPT info {details.info})"
    except Exception:  # noqa: BLE001 - details are informative only
        pass
    return name


def describe(problem: Problem) -> dict:
    """A JSON-friendly description of a problem."""
    t = problem.time
    d = dict(kind=problem.kind, model=problem.model.name, vehicle=problem.vehicle.name,
             mass_kg=problem.vehicle.m, start=list(problem.start), goal=list(problem.goal),
             hover_speed_rad_s=problem.vehicle.hover_speed,
             w_max_rad_s=problem.vehicle.w_max, max_rotor_accel=problem.accel_bound)
    if problem.model.name == "planar":
        d["terminal_weight"] = problem.terminal_weight
        d["terminal_hover"] = problem.terminal_hover
    else:
        d.update(start_yaw=problem.start_yaw, goal_yaw=problem.goal_yaw)
    d.update({k: getattr(t, k) for k in t.__dataclass_fields__})
    if problem.state_bounds:
        d["state_bounds"] = {k: list(v) for k, v in problem.state_bounds.items()}
    return d


# -- initial guess ----------------------------------------------------------------------
def _smoothstep7(s):
    """Septic rest-to-rest profile with zero velocity, acceleration and jerk at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**4 * (35 - 84 * s + 70 * s**2 - 20 * s**3)


def flat_guess(problem: Problem, tf: float, samples: int = 401):
    """A dynamically consistent guess from differential flatness (position and yaw).

    Position and yaw follow a septic rest-to-rest profile; thrust, attitude, torques and
    rotor speeds follow from eq. (4) (gyroscopic rotor terms neglected), rotor
    accelerations by differentiation.  Returns ``t`` (M), ``x`` (M, 16), ``u`` (M, 4), SI.
    The planar model has its own: :func:`flat_guess_planar`.
    """
    if problem.model.name == "planar":
        return flat_guess_planar(problem, tf, samples)
    v = problem.vehicle
    af = v.airframe
    t = np.linspace(0.0, tf, samples)
    s = _smoothstep7(t / tf)
    p0, pf = np.array(problem.start), np.array(problem.goal)
    pos = p0[None, :] + np.outer(s, pf - p0)
    yaw = problem.start_yaw + s * (problem.goal_yaw - problem.start_yaw)

    def d(f, n=1):
        for _ in range(n):
            f = np.gradient(f, t, axis=0, edge_order=2)
        return f

    vel, acc = d(pos), d(pos, 2)
    force = af.m * (acc + np.array([0.0, 0.0, v.g]))
    thrust = np.linalg.norm(force, axis=1)
    b3 = force / thrust[:, None]
    c, sn = np.cos(yaw), np.sin(yaw)
    bx = c * b3[:, 0] + sn * b3[:, 1]
    by = -sn * b3[:, 0] + c * b3[:, 1]
    phi = np.arcsin(np.clip(-by, -1, 1))
    theta = np.arctan2(bx, b3[:, 2])
    dphi, dth, dpsi = d(phi), d(theta), d(yaw)
    ddphi, ddth, ddpsi = d(dphi), d(dth), d(dpsi)
    u2 = (af.I_x * ddphi - (af.I_y - af.I_z) * dth * dpsi) / af.ell
    u3 = (af.I_y * ddth - (af.I_z - af.I_x) * dphi * dpsi) / af.ell
    u4 = af.I_z * ddpsi - (af.I_x - af.I_y) * dphi * dth
    torques = np.vstack([thrust, af.ell * u2, af.ell * u3, u4])
    squares = (dyn.allocation_inverse(v) @ torques).T
    w = np.sqrt(np.clip(squares, 0.0, v.w_max**2))
    a = d(w)
    x = np.column_stack([pos[:, 0], vel[:, 0], pos[:, 1], vel[:, 1], pos[:, 2], vel[:, 2],
                         phi, dphi, theta, dth, yaw, dpsi, w])
    return t, x, a


def flat_guess_planar(problem, tf: float, samples: int = 401):
    """The planar analogue of :func:`flat_guess`: septic (x, z) profile, pitch from the thrust
    direction of eq. (22), moment I theta'' split on the two rotors by eq. (21)."""
    v = problem.vehicle
    t = np.linspace(0.0, tf, samples)
    s = _smoothstep7(t / tf)
    p0, pf = np.array(problem.start), np.array(problem.goal)
    pos = p0[None, :] + np.outer(s, pf - p0)

    def d(f):
        return np.gradient(f, t, axis=0, edge_order=2)

    vel, acc = d(pos), d(d(pos))
    theta = np.zeros(samples)
    for _ in range(3):  # B(theta) depends on theta when beta_x != beta_z
        c, sn = np.cos(theta), np.sin(theta)
        bxx = v.beta_x * c * c + v.beta_z * sn * sn
        bzz = v.beta_z * c * c + v.beta_x * sn * sn
        bxz = (v.beta_x - v.beta_z) * c * sn
        fx = v.m * (acc[:, 0] + bxx * vel[:, 0] + bxz * vel[:, 1])
        fz = v.m * (acc[:, 1] + v.g + bxz * vel[:, 0] + bzz * vel[:, 1])
        theta = np.arctan2(-fx, fz)
    thrust = np.hypot(fx, fz)
    dth = d(theta)
    tau = v.I * d(dth)
    qr = (thrust + tau / v.d) / (2 * v.kappa_b)
    ql = (thrust - tau / v.d) / (2 * v.kappa_b)
    w = np.sqrt(np.clip(np.column_stack([qr, ql]), 0.0, v.w_max**2))
    x = np.column_stack([pos[:, 0], vel[:, 0], pos[:, 1], vel[:, 1], theta, dth, w])
    return t, x, d(w)


def interpolate_result(result: Result, samples: int = 401):
    """Resample a result's knots (states cubic-ish via FOH, inputs FOH) on a uniform grid."""
    t = np.linspace(result.t[0], result.t[-1], samples)
    n_x, n_u = len(result.state_names) - 1, len(result.input_names)
    x = np.column_stack([np.interp(t, result.t, result.x[:, i]) for i in range(n_x)])
    u = np.column_stack([np.interp(t, result.t, result.u[:, i]) for i in range(n_u)])
    return t, x, u


# -- the entry point ----------------------------------------------------------------------
def solve(problem: Problem, options: SolveOptions | None = None, *, guess: Result | None = None,
          verify: bool = True, refine_bounds: bool = True) -> Result:
    """Transcribe, solve and (by default) verify ``problem``; never raises on solver failure.

    ``result.success`` is true only if the solver converged and the verification agrees.
    """
    options = options or SolveOptions()
    total_start = time.perf_counter()
    coarse = None
    coarse_knots = options.coarse_knots
    if coarse_knots is None:
        coarse_knots = 31 if options.knots > 45 else 0
    if guess is None and 2 < coarse_knots < options.knots:
        coarse = solve(problem, replace(options, knots=coarse_knots, coarse_knots=0,
                                        log_file=""), verify=False, refine_bounds=False)
        if coarse.extra.get("solver_converged"):
            guess = coarse
            if coarse.extra["rotor_speed_overshoot_between_knots_rad_s"] > 0.1:
                # The coarse optimum rides a rotor-speed bound: bound the intervals at once.
                options = replace(options, bound_between_knots=True)
    tr = Transcription(problem, options)
    if guess is not None:
        tr.set_initial_guess(*interpolate_result(guess))
    else:
        tr.set_initial_guess(*flat_guess(problem, problem.tf_guess()))
    build_time = time.perf_counter() - total_start
    mp_result, iterations, seconds = tr.solve()
    result = tr.extract(mp_result, iterations, seconds)
    result.extra["build_and_guess_time_s"] = build_time
    if coarse is not None:
        result.extra["coarse"] = dict(knots=coarse.extra["knots"], iterations=coarse.iterations,
                                      solve_time_s=coarse.solve_time_s,
                                      energy_J=coarse.energy_J)
        result.solve_time_s += coarse.solve_time_s
    overshoot = rotor_speed_overshoot(result, problem)
    result.extra["rotor_speed_overshoot_between_knots_rad_s"] = overshoot
    if (refine_bounds and overshoot > 0.1 and not options.bound_between_knots
            and isinstance(tr.mt, DirectCollocation) and result.extra["solver_converged"]):
        # Re-solve from this solution with the rotor-speed bounds inside the intervals too.
        again = solve(problem, replace(options, bound_between_knots=True, coarse_knots=0),
                      guess=result, verify=False)
        again.solve_time_s += result.solve_time_s
        again.extra["first_pass"] = dict(iterations=result.iterations, energy_J=result.energy_J,
                                         overshoot_rad_s=overshoot)
        for key in ("coarse", "build_and_guess_time_s"):
            if key in result.extra:
                again.extra[key] = result.extra[key]
        result = again
    if verify:
        from .verify import verify_result
        verify_result(result, problem)
    return result


def rotor_speed_overshoot(result: Result, problem: Problem) -> float:
    """Largest excursion [rad/s] of the rotor speeds beyond [0, w_max] inside intervals.

    Exact for a first-order-hold input: in each interval w is a quadratic whose extremum is
    where the interpolated acceleration crosses zero.
    """
    if result.input_interpolation != "first_order_hold" or not np.all(np.isfinite(result.u)):
        return 0.0
    lo, hi = problem.state_lower_upper()
    r = problem.model.rotors
    w, a, h = result.x[:-1, r], result.u, np.diff(result.t)[:, None]
    a0, a1 = a[:-1], a[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.where(a0 * a1 < 0, a0 / (a0 - a1), 0.0)
    peak = w + h * (a0 * c + (a1 - a0) * c * c / 2)
    return float(max(np.max(peak - hi[r]), np.max(lo[r] - peak), 0.0))



