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
from pydrake.symbolic import Expression, MakeVectorContinuousVariable
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.trajectories import PiecewisePolynomial

from ..models import aero
from ..models import dynamics as dyn
from ..core.errors import InputError
from ..models import require
from ..models.quadrotor3d import MODEL, THRUST_TORQUE_INPUT_NAMES, THRUST_TORQUE_INPUT_UNITS
from ..vehicles.params import Vehicle, theorem1_bounds
from ..problems import FreeTime, Problem
from ..outputs.results import Result
from ..transcription import RhsSystem, SolveOptions, Transcription

INPUT_NAMES, INPUT_UNITS = THRUST_TORQUE_INPUT_NAMES, THRUST_TORQUE_INPUT_UNITS
_EPS = 100.0  # [rad^2/s^2]: w = sqrt(q + eps) keeps the cost smooth where a rotor stops (below)


def input_scales(vehicle: Vehicle) -> np.ndarray:
    """Scale of each input: the weight m g [N] and the Theorem 1 torque bounds [N m]."""
    b = theorem1_bounds(vehicle)
    return np.array([vehicle.m * vehicle.g, b.tau_phi[1], b.tau_theta[1], b.tau_psi[1]])


def scaled_rhs(z, v, vehicle: Vehicle, scales, energy_J: float):
    """d/dt of (12 rigid-body states, E / energy_J) for scaled inputs v = V / scales
    (``energy_J``: the transcription's energy unit, ``Scaling.energy_J``)."""
    V = [v[j] * scales[j] for j in range(4)]
    lam = dyn.allocation_inverse(vehicle)
    squares = [sum(lam[i, j] * V[j] for j in range(4)) for i in range(4)]
    w = [(q + _EPS) ** 0.5 for q in squares]
    body = dyn.rigid_body_rhs(z[:12], V[0], V[1], V[2], V[3], w[0] - w[1] + w[2] - w[3],
                              vehicle)
    if aero.flies_forward(vehicle) and vehicle.forward_flight.CdA > 0:
        # the quadratic drag the forward-flight power prices, as quadrotor3d.rhs adds it
        ax, ay, az = aero.drag_acceleration(z, vehicle)
        body[1], body[3], body[5] = body[1] + ax, body[3] + ay, body[5] + az
    # eq. (9): no acceleration term; the vehicle's power model at the body and the rotors
    power = aero.vehicle_power(list(z[:12]) + w, [0.0] * 4, vehicle, MODEL)
    return np.array(body + [power / energy_J])


class ThrustTorqueTranscription(Transcription):
    """The transcription of OCP-II: the 12 rigid-body states (+ energy) of eq. (4), inputs
    thrust and torques scaled by :func:`input_scales`, bounded by Theorem 1, and the squared
    rotor speeds Lambda V kept >= 0 at the knots (the cost needs their square roots)."""

    @property
    def state_names(self) -> list:
        return list(self.model.state_names[:12])

    @property
    def input_names(self) -> list:
        return list(INPUT_NAMES)

    def _make_plant(self):
        self.scales = input_scales(self.problem.vehicle)
        vehicle, energy_J = self.problem.vehicle, self.scaling.energy_J
        if aero.flies_forward(vehicle):  # its inflow: opaque in Drake (aero.inflow_node)
            scales = self.scales
            return RhsSystem(lambda z, v: scaled_rhs(z, v, vehicle, scales, energy_J), 13, 4)
        z = MakeVectorContinuousVariable(13, "z")
        v = MakeVectorContinuousVariable(4, "v")
        f = scaled_rhs([Expression(s) for s in z], [Expression(s) for s in v],
                       self.problem.vehicle, self.scales, self.scaling.energy_J)
        return SymbolicVectorSystem(state=z, input=v, dynamics=f)

    def scale(self, x, u=None):
        x = np.asarray(x, float)
        return x.copy() if u is None else (x.copy(), np.asarray(u, float) / self.scales)

    def unscale(self, z, v):
        return np.asarray(z, float), np.asarray(v, float) * self.scales

    def state_scale(self) -> np.ndarray:
        return np.ones(12)

    def add_input_bounds(self, k: int):
        b, v = theorem1_bounds(self.problem.vehicle), self.knot_input(k)
        lo = np.array([b.T[0], b.tau_phi[0], b.tau_theta[0], b.tau_psi[0]]) / self.scales
        hi = np.array([b.T[1], b.tau_phi[1], b.tau_theta[1], b.tau_psi[1]]) / self.scales
        self.prog.AddBoundingBoxConstraint(lo, hi, v)
        lam = dyn.allocation_inverse(self.problem.vehicle) * self.scales[None, :]
        self.prog.AddLinearConstraint(lam, np.zeros(4), np.full(4, np.inf), v)

    def _guess_power(self, x, u) -> np.ndarray:
        squares = dyn.allocation_inverse(self.problem.vehicle) @ np.asarray(u, float).T
        w = np.sqrt(np.clip(squares, 0.0, None))
        return aero.samples_power(self.problem.vehicle, np.column_stack(
            [np.asarray(x, float)[:, :12], w.T]), np.zeros_like(w.T))

    def set_initial_guess_from_flatness(self):
        """The flatness guess of the 16-state model, mapped to thrust and torques."""
        p = self.problem
        t, x, _ = p.model.flat_guess(p, p.tf_guess())
        V = np.vstack(dyn.thrust_torques((x[:, 12:16] ** 2).T, p.vehicle)).T
        self.set_initial_guess(t, x[:, :12], V)


def recover_rotors(t, V, vehicle: Vehicle, samples: int = 2001, x=None) -> dict:
    """Rotor speeds from eq. (2) and accelerations by differentiation, on a dense grid.

    The input is first-order hold between knots, as the collocation meant it.  Returns the
    grid, speeds, accelerations and the energy re-evaluated with the full model (the c7 a^2
    term included) [J]: the vehicle's power model (``aero.samples_power``), at the 12
    rigid-body states ``x`` (knots, linear in between; needed by the forward-flight model,
    which reads the airspeed and attitude).
    """
    ts = np.linspace(t[0], t[-1], samples)
    Vs = PiecewisePolynomial.FirstOrderHold(t, np.asarray(V).T).vector_values(ts)
    squares = dyn.allocation_inverse(vehicle) @ Vs
    w = np.sqrt(np.clip(squares, 0.0, None))
    a = np.gradient(w, ts, axis=1)
    if x is None:
        if aero.flies_forward(vehicle):
            raise InputError("the forward-flight power reads the airspeed and attitude: "
                             "recover_rotors needs the states x")
        body = np.zeros((len(ts), 12))
    else:
        body = np.column_stack([np.interp(ts, t, c) for c in np.asarray(x, float)[:, :12].T])
    power = aero.samples_power(vehicle, np.column_stack([body, w.T]), a.T)
    energy = float(dyn.cumulative_trapezoid(power, ts)[-1])
    return dict(t=ts, w=w.T, a=a.T, energy_full_model_J=energy,
                min_square=float(squares.min()))


def solve_thrust_torque(problem: Problem, options: SolveOptions | None = None, *,
                        cancel=None, progress=None) -> Result:
    """Solve OCP-II (free end time, thrust/torque inputs) and report the recovered rotors
    (``cancel``, ``progress``: a session's, as ``Transcription.solve`` takes them)."""
    require(problem.vehicle, "thrust-torque", "--inputs thrust-torque")
    options = options or SolveOptions(knots=61)
    if not isinstance(problem.time, FreeTime):
        raise InputError("the thrust-torque formulation (--inputs thrust-torque) solves the "
                         "open-final-time "
                         "problem: give a FreeTime (--free-time)")
    if problem.headroom:  # its thrusts are bounded by Theorem 1, not by the rotor limits
        raise InputError("a headroom (--headroom) keeps rotor states below their limits; the "
                         "thrust-torque formulation (--inputs thrust-torque) has none")
    if not options.direct.collocation:
        raise InputError("the thrust-torque formulation (--inputs thrust-torque) uses "
                         "collocation (--method "
                         "collocation)")
    start = time.perf_counter()
    tr = ThrustTorqueTranscription(problem, options)
    tr.set_initial_guess_from_flatness()
    result = tr.extract(tr.solve(cancel=cancel, progress=progress))
    v, accel_bound = problem.vehicle, problem.accel_bound
    rec = recover_rotors(result.t, result.u, v, x=result.x)
    w_knots = np.sqrt(np.clip(dyn.allocation_inverse(v) @ result.u.T, 0.0, None)).T
    result.problem = dict(result.problem, inputs="thrust-torque")
    result.extra.update(
        inputs="thrust-torque", recovered_rotor_speed_max=float(rec["w"].max()),
        recovered_rotor_speed_max_at_knots=float(w_knots.max()), rotor_speed_limit=v.w_max,
        recovered_rotor_accel_max=float(np.abs(rec["a"]).max()), rotor_accel_limit=accel_bound,
        energy_full_model_J=rec["energy_full_model_J"],
        wall_time_s=time.perf_counter() - start)
    checks = dict(rotor_speed=bool(rec["w"].max() <= v.w_max + 1.0))
    if accel_bound is not None:
        checks["rotor_accel"] = bool(np.abs(rec["a"]).max() <= accel_bound + 1.0)
    result.verification = dict(
        note="OCP-II has no rotor states; the recovered rotor speeds and accelerations are "
             "checked against the rotor limits instead of a re-simulation",
        rotor_speed_within_limit=checks["rotor_speed"],
        rotor_accel_within_limit=checks.get("rotor_accel"), checks=checks,
        passed=all(checks.values()))
    # An optimum whose rotors leave their limits cannot be flown: no success (the paper's
    # point against this formulation).
    result.success = bool(result.solver_converged and all(checks.values()))
    return result
