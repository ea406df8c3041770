"""OCP-II of ganchaudhuri: thrust and torques as inputs (12 states), the formulation the
paper argues against; rotor speeds are recovered afterwards with eq. (2).

Readings of the paper:
* its input bounds ``0 < tau_j < U_tau_j`` would forbid negative torques; the Theorem 1
  interval [L_tau, U_tau] is used;
* the cost (9) needs w_i = sqrt((Lambda V)_i), so the squared rotor speeds are kept >= 0
  at the knots (the cost is undefined otherwise); nothing bounds them above, which is the
  point of the comparison.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.planning import DirectCollocation
from pydrake.symbolic import Expression, MakeVectorContinuousVariable
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.trajectories import PiecewisePolynomial

from . import dynamics as dyn
from .errors import InputError
from .params import Vehicle, theorem1_bounds
from .problems import FreeTime, Problem
from .results import Result
from .solvers import SOLVER_NAMES, Dynamics, solve_program
from .transcription import E_REF, SolveOptions

INPUT_NAMES = ("T", "tau_phi", "tau_theta", "tau_psi")
_EPS = 100.0  # [rad^2/s^2]: w = sqrt(q + eps) keeps the cost smooth where a rotor stops (below)


def input_scales(vehicle: Vehicle) -> np.ndarray:
    """Scale of each input: the weight m g [N] and the Theorem 1 torque bounds [N m]."""
    b = theorem1_bounds(vehicle)
    return np.array([vehicle.m * vehicle.g, b.tau_phi[1], b.tau_theta[1], b.tau_psi[1]])


def scaled_rhs(z, v, vehicle: Vehicle, scales):
    """d/dt of (12 rigid-body states, E / E_REF) for scaled inputs v = V / scales."""
    V = [v[j] * scales[j] for j in range(4)]
    lam = dyn.allocation_inverse(vehicle)
    squares = [sum(lam[i, j] * V[j] for j in range(4)) for i in range(4)]
    w = [(q + _EPS) ** 0.5 for q in squares]
    body = dyn.rigid_body_rhs(z[:12], V[0], V[1], V[2], V[3], w[0] - w[1] + w[2] - w[3],
                              vehicle)
    power = dyn.total_power(w, [0.0] * 4, vehicle.energy)  # eq. (9): no acceleration term
    return np.array(body + [power / E_REF])


def _plant(vehicle: Vehicle, scales):
    z = MakeVectorContinuousVariable(13, "z")
    v = MakeVectorContinuousVariable(4, "v")
    f = scaled_rhs([Expression(s) for s in z], [Expression(s) for s in v], vehicle, scales)
    return SymbolicVectorSystem(state=z, input=v, dynamics=f)


def recover_rotors(t, V, vehicle: Vehicle, samples: int = 2001) -> dict:
    """Rotor speeds from eq. (2) and accelerations by differentiation, on a dense grid.

    The input is first-order hold between knots, as the collocation meant it.  Returns the
    grid, speeds, accelerations and the energy re-evaluated with the full model (the c7 a^2
    term included) [J].
    """
    ts = np.linspace(t[0], t[-1], samples)
    Vs = PiecewisePolynomial.FirstOrderHold(t, np.asarray(V).T).vector_values(ts)
    squares = dyn.allocation_inverse(vehicle) @ Vs
    w = np.sqrt(np.clip(squares, 0.0, None))
    a = np.gradient(w, ts, axis=1)
    power = dyn.total_power(w, a, vehicle.energy)
    energy = float(dyn.cumulative_trapezoid(power, ts)[-1])
    return dict(t=ts, w=w.T, a=a.T, energy_full_model_J=energy,
                min_square=float(squares.min()))


def solve_thrust_torque(problem: Problem, options: SolveOptions | None = None) -> Result:
    """Solve OCP-II (free end time, thrust/torque inputs) and report the recovered rotors."""
    options = options or SolveOptions(knots=61)
    if not isinstance(problem.time, FreeTime):
        raise InputError("--inputs thrust-torque solves the open-final-time problem; "
                         "use --free-time")
    if options.method != "collocation":
        raise InputError("--inputs thrust-torque uses --method collocation")
    v = problem.vehicle
    scales = input_scales(v)
    bounds = theorem1_bounds(v)
    plant = _plant(v, scales)
    N = options.knots
    t_mode = problem.time
    dc = DirectCollocation(plant, plant.CreateDefaultContext(), N, t_mode.tf_min / (N - 1),
                           t_mode.tf_max / (N - 1))
    dc.AddEqualTimeIntervalsConstraints()
    prog = dc.prog()
    x0, xf = problem.x_start[:12], problem.x_goal[:12]
    prog.AddBoundingBoxConstraint(np.append(x0, 0.0), np.append(x0, 0.0), dc.initial_state())
    prog.AddBoundingBoxConstraint(xf, xf, dc.final_state()[:12])
    lo, hi = problem.state_lower_upper()
    u_lo = np.array([bounds.T[0], bounds.tau_phi[0], bounds.tau_theta[0],
                     bounds.tau_psi[0]]) / scales
    u_hi = np.array([bounds.T[1], bounds.tau_phi[1], bounds.tau_theta[1],
                     bounds.tau_psi[1]]) / scales
    lam_scaled = dyn.allocation_inverse(v) * scales[None, :]
    for k in range(N):
        prog.AddBoundingBoxConstraint(lo[:12], hi[:12], dc.state(k)[:12])
        prog.AddBoundingBoxConstraint(u_lo, u_hi, dc.input(k))
        prog.AddLinearConstraint(lam_scaled, np.zeros(4), np.full(4, np.inf), dc.input(k))
    prog.AddLinearCost(dc.final_state()[12])
    # Initial guess: the flatness guess, mapped to thrust and torques.
    tg, xg, ag = problem.model.flat_guess(problem, problem.tf_guess())
    T, tp, tt, ts = dyn.thrust_torques((xg[:, 12:16] ** 2).T, v)
    Vg = np.vstack([T, tp, tt, ts]) / scales[:, None]
    power = dyn.total_power(xg[:, 12:16].T, np.zeros((4, len(tg))), v.energy)
    energy = dyn.cumulative_trapezoid(power, tg)
    dc.SetInitialTrajectory(PiecewisePolynomial.FirstOrderHold(tg, Vg),
                            PiecewisePolynomial.FirstOrderHold(
                                tg, np.vstack([xg[:, :12].T, energy / E_REF])))
    start = time.perf_counter()
    mp = solve_program(prog, options.settings(),
                       dynamics=Dynamics.of(dc, plant, plant.CreateDefaultContext()))
    t = dc.GetSampleTimes(mp.drake)
    Z = np.column_stack([mp.GetSolution(dc.state(k)) for k in range(N)]).T
    V = np.column_stack([mp.GetSolution(dc.input(k)) for k in range(N)]).T * scales
    rec = recover_rotors(t, V, v)
    accel_bound = problem.accel_bound
    w_knots = np.sqrt(np.clip(dyn.allocation_inverse(v) @ V.T, 0.0, None)).T
    converged = bool(mp.is_success())
    result = Result(
        t=np.asarray(t, float), state_names=list(problem.model.state_names[:12]) + ["energy_J"],
        x=np.column_stack([Z[:, :12], Z[:, 12] * E_REF]), input_names=list(INPUT_NAMES),
        u=V, input_interpolation="first_order_hold", energy_J=float(Z[-1, 12] * E_REF),
        tf_s=float(t[-1]), success=converged, solver=mp.solver,
        solver_status=mp.status, iterations=mp.iterations, solve_time_s=mp.seconds,
        vehicle=v.name, knots=N, method="collocation", solver_name=SOLVER_NAMES[mp.solver],
        solver_converged=converged, objective_J=float(Z[-1, 12] * E_REF),
        problem=dict(problem.describe(), inputs="thrust-torque"),
        extra=dict(
            inputs="thrust-torque",
            recovered_rotor_speed_max=float(rec["w"].max()),
            recovered_rotor_speed_max_at_knots=float(w_knots.max()),
            rotor_speed_limit=v.w_max,
            recovered_rotor_accel_max=float(np.abs(rec["a"]).max()),
            rotor_accel_limit=accel_bound,
            energy_full_model_J=rec["energy_full_model_J"],
            wall_time_s=time.perf_counter() - start))
    result.verification = dict(
        note="OCP-II has no rotor states; the recovered rotor speeds and accelerations are "
             "checked against the rotor limits instead of a re-simulation",
        rotor_speed_within_limit=bool(rec["w"].max() <= v.w_max + 1.0),
        rotor_accel_within_limit=(None if accel_bound is None
                                  else bool(np.abs(rec["a"]).max() <= accel_bound + 1.0)))
    return result
