"""The equations shared by the models, written once and scalar-generic (float, AutoDiffXd,
symbolic Expression): the rigid body of eq. (4), the rotor allocation, the motors' power,
current and voltage, the KiBaM battery.  Each vehicle model's own state equation lives in its
module of :mod:`drake_energy.models`.

Every path (LeafSystems, transcription, verification) calls these functions, so an equation
changes in one place.  Arguments are sequences of one scalar type; results are numpy object
arrays (or floats).  Units: SI (m, s, rad, rad/s, rad/s^2, W, A, V).
"""

from __future__ import annotations

import numpy as np
from pydrake import math as drake_math

from ..vehicles.params import OCV_KNEE, Battery, EnergyCoefficients, MotorParams, Vehicle


def sin(v):
    """sin for float, AutoDiffXd and Expression alike (and numpy's float arrays)."""
    if isinstance(v, np.ndarray) and v.dtype != object:
        return np.sin(v)
    return drake_math.sin(v)


def cos(v):
    """cos for float, AutoDiffXd and Expression alike (and numpy's float arrays)."""
    if isinstance(v, np.ndarray) and v.dtype != object:
        return np.cos(v)
    return drake_math.cos(v)


def body_z_axis(phi, theta, psi):
    """The thrust direction R e3 in the world frame for roll, pitch, yaw [rad] (eq. 4)."""
    sphi, cphi = sin(phi), cos(phi)
    sth, cth = sin(theta), cos(theta)
    spsi, cpsi = sin(psi), cos(psi)
    return (sphi * spsi + cphi * cpsi * sth, cphi * sth * spsi - cpsi * sphi, cth * cphi)


def rigid_body_rhs(z, thrust, tau_phi, tau_theta, tau_psi, w5, vehicle: Vehicle):
    """Time derivative of the 12 rigid-body states, morbidi2016 eq. (4).

    z = [x vx y vy z vz phi phi_dot theta theta_dot psi psi_dot]; thrust [N], body torques
    [N m], w5 = w1 - w2 + w3 - w4 [rad/s] for the rotors' gyroscopic term.

    Reading of the paper: the theta_dot row of eq. (9) is printed with (I_z - I_y)/I_x; the
    rigid-body equation (4) it comes from gives (I_z - I_x)/I_y, which is used here (the two
    coincide for the Phantom 2, I_x = I_y).
    """
    af = vehicle.airframe
    J = vehicle.J
    (px, vx, py, vy, pz, vz, phi, dphi, th, dth, psi, dpsi) = z
    bx, by, bz = body_z_axis(phi, th, psi)
    m = af.m
    return [
        vx,
        bx * thrust / m,
        vy,
        by * thrust / m,
        vz,
        bz * thrust / m - vehicle.g,
        dphi,
        ((af.I_y - af.I_z) * dth * dpsi + tau_phi - J * dth * w5) / af.I_x,
        dth,
        ((af.I_z - af.I_x) * dphi * dpsi + tau_theta + J * dphi * w5) / af.I_y,
        dpsi,
        ((af.I_x - af.I_y) * dphi * dth + tau_psi) / af.I_z,
    ]


def body_axes(phi, theta, psi):
    """The body x, y, z axes in the world frame (the columns of R = Rz(psi) Ry(theta)
    Rx(phi), eq. 4's rotation)."""
    sphi, cphi = sin(phi), cos(phi)
    sth, cth = sin(theta), cos(theta)
    spsi, cpsi = sin(psi), cos(psi)
    return ((cth * cpsi, cth * spsi, -sth),
            (sphi * sth * cpsi - cphi * spsi, sphi * sth * spsi + cphi * cpsi, sphi * cth),
            body_z_axis(phi, theta, psi))


def body_drag(x, vehicle: Vehicle):
    """Acceleration [m/s^2] of linear body-frame drag, -R diag(drag) R' (v - wind): the 3D
    form of morbidi2021's B(theta) v (eq. 22), each body axis with its own coefficient
    [1/s], against the air moving at the vehicle's ``wind`` [m/s, world]."""
    vx, vy, vz = x[1] - vehicle.wind[0], x[3] - vehicle.wind[1], x[5] - vehicle.wind[2]
    out = [0.0, 0.0, 0.0]
    for d, (bx, by, bz) in zip(vehicle.drag, body_axes(x[6], x[8], x[10])):
        if d:
            along = d * (bx * vx + by * vy + bz * vz)
            out = [out[0] - along * bx, out[1] - along * by, out[2] - along * bz]
    return out


def thrust_torques(squares, vehicle: Vehicle):
    """(T, tau_phi, tau_theta, tau_psi) from squared rotor speeds [rad^2/s^2], eq. (4).

    T = kb sum q, tau_phi = l kb (q2 - q4), tau_theta = l kb (q3 - q1),
    tau_psi = kt (q1 - q2 + q3 - q4).  ganchaudhuri eq. (1) prints the yaw row with the
    thrust coefficient and the roll row with the opposite sign (another numbering of rotors
    2 and 4); the drag factor and morbidi2016's numbering are used throughout.
    """
    q1, q2, q3, q4 = squares
    kb, kt, ell = vehicle.kappa_b, vehicle.kappa_tau, vehicle.airframe.ell
    return (kb * (q1 + q2 + q3 + q4), ell * kb * (q2 - q4), ell * kb * (q3 - q1),
            kt * (q1 - q2 + q3 - q4))


def allocation_inverse(vehicle: Vehicle) -> np.ndarray:
    """The 4x4 matrix Lambda of ganchaudhuri eq. (2): squared rotor speeds = Lambda @ V."""
    kb, kt, ell = vehicle.kappa_b, vehicle.kappa_tau, vehicle.airframe.ell
    forward = np.array([[kb, kb, kb, kb], [0, ell * kb, 0, -ell * kb],
                        [-ell * kb, 0, ell * kb, 0], [kt, -kt, kt, -kt]])
    return np.linalg.inv(forward)


def rotor_allocation(arms, spins, vehicle) -> np.ndarray:
    """The 4 x n matrix from n squared rotor speeds [rad^2/s^2] to (T, tau_phi, tau_theta,
    tau_psi) [N, N m] of rotors at the ends of arms of length ``ell`` at body-frame angles
    ``arms`` [rad] turning ``spins`` (+1 counter-clockwise): T = kb sum q, tau_phi =
    l kb sum sin(arm) q, tau_theta = -l kb sum cos(arm) q, tau_psi = kt sum spin q.  For the
    quadrotor's arms (0, pi/2, pi, 3 pi/2) and spins (+1, -1, +1, -1) it is the matrix of
    :func:`thrust_torques` (the inverse of :func:`allocation_inverse`)."""
    kb, kt, ell = vehicle.kappa_b, vehicle.kappa_tau, vehicle.airframe.ell
    arms = np.asarray(arms, float)
    sin_, cos_ = np.sin(arms), np.cos(arms)
    sin_[np.abs(sin_) < 1e-12], cos_[np.abs(cos_) < 1e-12] = 0.0, 0.0  # exact zeros on axes
    return np.vstack([np.full(len(arms), kb), ell * kb * sin_, -ell * kb * cos_,
                      kt * np.asarray(spins, float)])


def wrench(squares, allocation: np.ndarray):
    """(T, tau_phi, tau_theta, tau_psi) = ``allocation`` @ squared rotor speeds, for any
    rotor count and scalar type (the zero entries of the matrix are skipped)."""
    return tuple(sum((c * q for c, q in zip(row, squares) if c != 0.0), 0.0)
                 for row in allocation)


def gyroscopic_speed(ws, spins):
    """Net rotor speed sum spin_j w_j [rad/s] of the rotors' gyroscopic term (w1 - w2 + w3 -
    w4 for the quadrotor)."""
    return sum((s * w for s, w in zip(spins, ws)), 0.0)


def rotor_power(w, a, c: EnergyCoefficients):
    """Electrical power of one motor [W], eq. (7): e*i expanded in w [rad/s], a [rad/s^2]."""
    return (c.c1 + w * (c.c2 + w * (c.c3 + w * (c.c4 + w * c.c5)))
            + a * (c.c6 + w * (c.c8 + w * c.c9)) + c.c7 * a * a)


def total_power(ws, accels, c: EnergyCoefficients):
    """Sum of the motors' electrical power [W], one term per rotor (``vehicle.n_rotors``),
    and the avionics' constant draw (``c.avionics_power``, once): the vehicle's power.
    Every sum of the power is this one or adds ``c.avionics_power`` the same way
    (``drawn_power``, ``systems.flight_power`` and the motors' LeafSystems)."""
    total = c.avionics_power
    for w, a in zip(ws, accels):
        total = total + rotor_power(w, a, c)
    return total


# Smooth max(0, p) = (p + sqrt(p^2 + eps^2)) / 2 for drives that cannot regenerate: it
# exceeds max(0, p) by at most eps / 2 (at p = 0) and by eps^2 / (4 |p|) away from it, so
# with eps = 0.5 W the energy of a motor braking at 50 W is overcounted by 1.25 mW.  The
# verification integrates the exact max(0, e i) and must agree within its 0.2 %.
DRAWN_POWER_EPS_W = 0.5


def drawn_power(ws, accels, c: EnergyCoefficients, eps: float = DRAWN_POWER_EPS_W):
    """Power drawn from the battery [W] by motors whose drive cannot regenerate: each
    motor's e*i counted only where positive (smoothed, see ``DRAWN_POWER_EPS_W``), and the
    avionics' constant draw."""
    total = c.avionics_power
    for w, a in zip(ws, accels):
        p = rotor_power(w, a, c)
        q = p * p + eps * eps
        root = np.sqrt(q) if isinstance(q, (float, np.floating, np.ndarray)) else \
            drake_math.sqrt(q)
        total = total + 0.5 * (p + root)
    return total


def cumulative_trapezoid(y, t) -> np.ndarray:
    """Running integral of samples ``y`` (last axis) over times ``t``, starting at 0."""
    y = np.asarray(y, float)
    steps = 0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t)
    return np.concatenate([np.zeros(y.shape[:-1] + (1,)), np.cumsum(steps, axis=-1)], axis=-1)


def hover_power(vehicle) -> float:
    """Electrical power of all motors at the boundary hover speed [W]."""
    n = vehicle.n_rotors
    return float(total_power([vehicle.hover_speed] * n, [0.0] * n, vehicle.energy))


def motor_current(w, a, vehicle: Vehicle):
    """Motor current [A], eq. (1) with T_L = kappa_tau w^2."""
    mot = _require_motor(vehicle)
    return (mot.T_f + vehicle.kappa_tau * w * w + mot.D_f * w + vehicle.J * a) / mot.K_T


def motor_voltage(w, i, motor: MotorParams):
    """Motor voltage [V], steady-state eq. (3): e = R i + K_E w."""
    return motor.R * i + motor.K_E * w


def kibam_rhs(y1, y2, i_dis, battery: Battery):
    """KiBaM eq. (11): d/dt of the available and bound charge [A s] for current i_dis [A]."""
    h1 = y1 / battery.gamma
    h2 = y2 / (1.0 - battery.gamma)
    flow = battery.k_F * (h2 - h1)
    return -i_dis + flow, -flow


def _elementary(name: str, v):
    """numpy's, CasADi's or Drake's ``name`` (exp, sqrt) for v's scalar type."""
    if isinstance(v, (int, float, np.floating, np.ndarray)):
        return getattr(np, name)(v)
    if type(v).__module__.startswith("casadi"):
        import casadi
        return getattr(casadi, name)(v)
    return getattr(drake_math, name)(v)


def battery_ocv(battery: Battery, soc):
    """Open-circuit voltage of the pack [V] at state of charge ``soc`` [-]: ``cells`` times
    one cell's smooth curve (``params.ocv_fit``: a quintic plus the exponential knee near
    empty, fitted to the battery's OCV table).  Smooth everywhere (also outside [0, 1],
    where it extrapolates the fit), so the solver has its second derivatives."""
    *poly, b = battery.ocv_coefficients
    v = 0.0
    for a in reversed(poly):
        v = v * soc + a
    return battery.cells * (v + b * _elementary("exp", -OCV_KNEE * soc))


def battery_max_power(battery: Battery, soc, v_rc=0.0):
    """The most power [W] the pack can deliver, V^2 / (4 R) with V = V_oc - v_rc, at the
    terminal voltage V / 2 (infinite when R_internal = 0)."""
    if not battery.R_internal:
        return np.inf
    v = battery_ocv(battery, soc) - v_rc
    return v * v / (4.0 * battery.R_internal)


def pack_current(battery: Battery, soc, power_W, v_rc=0.0, smooth_V2: float = 0.0):
    """Pack current [A] that delivers ``power_W`` [W] at the terminals: the smaller root of
    P = I (V - I R), V = V_oc(soc) - v_rc, written I = 2 P / (V + sqrt(V^2 - 4 R P)) so that
    R = 0 gives P / V exactly and the expression is smooth there.

    Beyond ``battery_max_power`` (P > V^2 / (4 R)) the pack cannot deliver the power: the
    radicand is negative and numbers give NaN (numpy's sqrt); symbolic types return the same
    expression, and the planner's battery terms keep the terminal voltage above V / 2 (and
    above ``--min-voltage``), which keeps the radicand positive.  ``smooth_V2`` > 0 [V^2]
    replaces the radicand q by its smoothed positive part (q + sqrt(q^2 + s^2)) / 2, so
    that the solver's infeasible iterates get a finite current (at a feasible q it changes
    the result by s^2 / (4 q) in the radicand).
    """
    v = battery_ocv(battery, soc) - v_rc
    R = battery.R_internal
    if not R:
        return power_W / v
    q = v * v - 4.0 * R * power_W
    if smooth_V2:
        q = 0.5 * (q + _elementary("sqrt", q * q + smooth_V2 * smooth_V2))
    if isinstance(q, (int, float, np.floating)) and q < 0:
        return float("nan")
    return 2.0 * power_W / (v + _elementary("sqrt", q))


def terminal_voltage(battery: Battery, soc, current, v_rc=0.0):
    """Terminal voltage of the pack under load [V]: V_oc(soc) - v_rc - R_internal I."""
    return battery_ocv(battery, soc) - v_rc - battery.R_internal * current


def battery_rates(battery: Battery, soc, v_rc, current):
    """(d soc/dt [1/s], d v_rc/dt [V/s]) of the equivalent circuit for pack current [A]:
    coulomb counting, d soc/dt = -I / C, and the RC pair, d v_rc/dt = I / C1 - v_rc /
    (R1 C1) (0 without the pair)."""
    dsoc = -current / battery.C
    if not battery.has_rc:
        return dsoc, 0.0 * v_rc
    return dsoc, current / battery.C1 - v_rc / (battery.R1 * battery.C1)


def _require_motor(vehicle: Vehicle) -> MotorParams:
    if vehicle.motor is None:
        from ..core.errors import InputError
        raise InputError(
            f"vehicle '{vehicle.name}' is given by energy coefficients only; its motor "
            "constants (K_V, R, T_f, D_f) are unknown, so current and voltage cannot be computed")
    return vehicle.motor
