"""The equations, written once and scalar-generic (float, AutoDiffXd, symbolic Expression).

Every path (LeafSystems, transcription, verification) calls these functions, so an equation
changes in one place.  Arguments are sequences of one scalar type; results are numpy object
arrays (or floats).  Units: SI (m, s, rad, rad/s, rad/s^2, W, A, V).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake import math as drake_math

from .params import Battery, EnergyCoefficients, MotorParams, Vehicle

STATE_NAMES_3D = ("x vx y vy z vz phi phi_dot theta theta_dot psi psi_dot "
                  "w1 w2 w3 w4").split()
INPUT_NAMES_3D = ("a1", "a2", "a3", "a4")
STATE_NAMES_PLANAR = ("x", "vx", "z", "vz", "theta", "theta_dot", "w_r", "w_l")
INPUT_NAMES_PLANAR = ("a_r", "a_l")


def _sin(v):
    return drake_math.sin(v)  # dispatches on float, AutoDiffXd and Expression


def _cos(v):
    return drake_math.cos(v)


def body_z_axis(phi, theta, psi):
    """The thrust direction R e3 in the world frame for roll, pitch, yaw [rad] (eq. 4)."""
    sphi, cphi = _sin(phi), _cos(phi)
    sth, cth = _sin(theta), _cos(theta)
    spsi, cpsi = _sin(psi), _cos(psi)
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


def quad3d_rhs(x, a, vehicle: Vehicle):
    """Time derivative of the 16 states of morbidi2016 eq. (9).

    x = [x vx y vy z vz phi phi_dot theta theta_dot psi psi_dot w1 w2 w3 w4] (m, m/s, rad,
    rad/s), a = rotor accelerations [rad/s^2].  Rotors 1 and 3 spin counter-clockwise.
    """
    w1, w2, w3, w4 = x[12], x[13], x[14], x[15]
    T, tau_phi, tau_theta, tau_psi = thrust_torques((w1 * w1, w2 * w2, w3 * w3, w4 * w4),
                                                    vehicle)
    body = rigid_body_rhs(x[:12], T, tau_phi, tau_theta, tau_psi, w1 - w2 + w3 - w4, vehicle)
    return np.array(body + [a[0], a[1], a[2], a[3]])


def planar_rhs(x, a, vehicle):
    """Time derivative of the 8 states of morbidi2021 Sect. V, eqs. (21)-(22).

    x = [x vx z vz theta theta_dot w_r w_l] (m, m/s, rad, rad/s), a = [a_r a_l] [rad/s^2].
    Thrust f = c_f (w_r^2 + w_l^2), moment tau = d c_f (w_r^2 - w_l^2); body-frame drag
    B(theta) v with B = R diag(beta_x, beta_z) R^T, expanded as printed in f(x, u).
    """
    px, vx, pz, vz, th, om, wr, wl = x
    qr, ql = wr * wr, wl * wl
    f = vehicle.kappa_b * (qr + ql)
    tau = vehicle.d * vehicle.kappa_b * (qr - ql)
    s, c = _sin(th), _cos(th)
    bx, bz = vehicle.beta_x, vehicle.beta_z
    b_xx = bx * c * c + bz * s * s
    b_xz = (bx - bz) * c * s
    b_zz = bz * c * c + bx * s * s
    return np.array([
        vx,
        -f / vehicle.m * s - b_xx * vx - b_xz * vz,
        vz,
        -vehicle.g + f / vehicle.m * c - b_zz * vz - b_xz * vx,
        om,
        tau / vehicle.I,
        a[0],
        a[1],
    ])


@dataclass(frozen=True)
class Model:
    """Where things are in a model's state vector; ``rhs(x, a, vehicle)`` its dynamics."""

    name: str
    state_names: tuple
    input_names: tuple
    rotors: slice  # rotor speeds [rad/s]
    position: tuple  # indices of positions [m]
    velocity: tuple  # indices of velocities [m/s]
    attitude: tuple  # indices of angles [rad]
    rates: tuple  # indices of angular rates [rad/s]
    rhs: Callable

    @property
    def n_x(self) -> int:
        return len(self.state_names)

    @property
    def n_u(self) -> int:
        return len(self.input_names)


MODEL_3D = Model("quadrotor3d", tuple(STATE_NAMES_3D), INPUT_NAMES_3D, slice(12, 16),
                 (0, 2, 4), (1, 3, 5), (6, 8, 10), (7, 9, 11), quad3d_rhs)
MODEL_PLANAR = Model("planar", STATE_NAMES_PLANAR, INPUT_NAMES_PLANAR, slice(6, 8),
                     (0, 2), (1, 3), (4,), (5,), planar_rhs)


def model_of(vehicle) -> Model:
    """The state layout and dynamics of a vehicle (3D or planar)."""
    return MODEL_PLANAR if getattr(vehicle, "planar", False) else MODEL_3D


def rotor_power(w, a, c: EnergyCoefficients):
    """Electrical power of one motor [W], eq. (7): e*i expanded in w [rad/s], a [rad/s^2]."""
    return (c.c1 + w * (c.c2 + w * (c.c3 + w * (c.c4 + w * c.c5)))
            + a * (c.c6 + w * (c.c8 + w * c.c9)) + c.c7 * a * a)


def total_power(ws, accels, c: EnergyCoefficients):
    """Sum of the motors' electrical power [W] (four, or two for the planar model)."""
    total = 0.0
    for w, a in zip(ws, accels):
        total = total + rotor_power(w, a, c)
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


def _require_motor(vehicle: Vehicle) -> MotorParams:
    if vehicle.motor is None:
        from .errors import InputError
        raise InputError(
            f"vehicle '{vehicle.name}' is given by energy coefficients only; its motor "
            "constants (K_V, R, T_f, D_f) are unknown, so current and voltage cannot be computed")
    return vehicle.motor
