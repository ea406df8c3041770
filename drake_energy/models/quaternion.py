"""The full-attitude rigid body: position, velocity (world frame), unit quaternion
(w, x, y, z; body to world) and body rates, Newton-Euler ``J^-1 (tau - w x J w)``.  No
angle in the state, so no attitude is singular (a flip passes upside down).

Two input layers on the same rigid body (:func:`rigid_body`):

* the package's own (:data:`MODEL`, ``--attitude quaternion``): rotor speeds as states,
  rotor accelerations as inputs, the BLDC energy of morbidi2016 eq. (7) as the objective,
  for any 3D vehicle file (:class:`QuaternionVehicle` is such a vehicle flying this model);
* the Rehberg et al. 2023 benchmark's (:func:`benchmark_rhs`): the four rotor forces [N]
  as inputs, the constants of :class:`~drake_energy.vehicles.rehberg.RehbergCrazyflie`.

On the unit sphere: the thrust is rotated by ``q (0, f) q* / |q|^2`` (an exact rotation for
any q != 0) and the kinematics carry the stabilising term ``k (1 - |q|^2) q`` (zero on the
sphere, ``k`` = :data:`NORM_GAIN` [1/s]), so the package's collocation keeps ``|q| = 1``
without a constraint that would over-determine the knots (the quaternion's four numbers
are three degrees of freedom; a norm row at every knot beside the collocation defects
would be one equation too many per knot).  The benchmark's own step keeps its model as it
is: ``q (0, f) q*`` unnormalised, no correction term (see DESIGN.md, "The field's
benchmark").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.errors import InputError
from ..vehicles.params import Vehicle
from . import dynamics as dyn
from .base import Model, get_model, model_of
from .quadrotor3d import flat_body

STATE_NAMES = ("x y z vx vy vz qw qx qy qz wx wy wz w1 w2 w3 w4").split()
INPUT_NAMES = ("a1", "a2", "a3", "a4")
STATE_UNITS = ("m",) * 3 + ("m/s",) * 3 + ("-",) * 4 + ("rad/s",) * 3 + ("rad/s",) * 4
INPUT_UNITS = ("rad/s^2",) * 4
ATTITUDE = tuple(STATE_NAMES[6:10])  # the quaternion's states, w x y z
BENCHMARK_STATE_NAMES = tuple(STATE_NAMES[:13])
BENCHMARK_INPUT_NAMES = ("f1", "f2", "f3", "f4")  # rotor forces [N]
NORM_GAIN = 1.0  # [1/s] pull of the quaternion kinematics back onto the unit sphere (see rhs)


@dataclasses.dataclass(frozen=True)
class QuaternionVehicle(Vehicle):
    """A 3D vehicle file's vehicle flying the quaternion rigid body (``--attitude
    quaternion``): the same fields, another model."""

    model_name = "quaternion"  # class constant: MODEL below


def with_quaternion(vehicle: Vehicle) -> QuaternionVehicle:
    """The same 3D vehicle flying the quaternion model."""
    if isinstance(vehicle, QuaternionVehicle):
        return vehicle
    if model_of(vehicle) is not get_model("quadrotor3d"):  # the Euler-angle body it replaces
        raise InputError(f"--attitude quaternion needs a 3D quadrotor; vehicle "
                         f"'{vehicle.name}' flies the {vehicle.model_name} model")
    return QuaternionVehicle(**{f.name: getattr(vehicle, f.name)
                                for f in dataclasses.fields(vehicle)})


# -- the rigid body, scalar-generic (float, AutoDiffXd, Expression, CasADi SX) ---------------

def rotate(q, v, normalise: bool = True):
    """``q (0, v) q*`` (divided by |q|^2 with ``normalise``): v in the body frame -> world."""
    w, x, y, z = q
    vx, vy, vz = v
    # R(q) v, the homogeneous form (|q|^2 R for a non-unit q)
    out = [(w * w + x * x - y * y - z * z) * vx + 2 * (x * y - w * z) * vy
           + 2 * (x * z + w * y) * vz,
           2 * (x * y + w * z) * vx + (w * w - x * x + y * y - z * z) * vy
           + 2 * (y * z - w * x) * vz,
           2 * (x * z - w * y) * vx + 2 * (y * z + w * x) * vy
           + (w * w - x * x - y * y + z * z) * vz]
    if normalise:
        n2 = w * w + x * x + y * y + z * z
        out = [c / n2 for c in out]
    return out


def thrust_axes(q) -> np.ndarray:
    """The body z axis in the world frame (M, 3) of quaternions ``q`` (M, 4: w, x, y, z),
    normalised first."""
    q = np.asarray(q, float)
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x),
                            w * w - x * x - y * y + z * z])


def quaternion_rate(q, rates, gain: float = 0.0):
    """dq/dt = 1/2 q (x) (0, w_body) (+ gain (1 - |q|^2) q)."""
    w, x, y, z = q
    p, r_, s = rates
    d = [0.5 * (-x * p - y * r_ - z * s), 0.5 * (w * p + y * s - z * r_),
         0.5 * (w * r_ + z * p - x * s), 0.5 * (w * s + x * r_ - y * p)]
    if gain:
        c = gain * (1 - (w * w + x * x + y * y + z * z))
        d = [di + c * qi for di, qi in zip(d, q)]
    return d


def rigid_body(x, thrust, torques, m, inertia, g, *, normalise=True, gain=0.0):
    """Time derivative of the 13 states p, v, q, w_body for a body thrust along its z axis
    [N] and body torques [N m]; ``inertia`` diag(J) [kg m^2]."""
    v, q, rates = x[3:6], x[6:10], x[10:13]
    f = rotate(q, (0.0, 0.0, thrust), normalise)
    Jx, Jy, Jz = inertia
    p, r_, s = rates
    tx, ty, tz = torques
    return (list(v) + [f[0] / m, f[1] / m, f[2] / m - g] + quaternion_rate(q, rates, gain)
            + [(tx - (r_ * Jz * s - s * Jy * r_)) / Jx,
               (ty - (s * Jx * p - p * Jz * s)) / Jy,
               (tz - (p * Jy * r_ - r_ * Jx * p)) / Jz])


def benchmark_rhs(x, f, vehicle):
    """The benchmark's continuous model (13 states, rotor forces ``f`` [N]): thrust rotated
    with the conjugate, unnormalised, as its step_RK has it."""
    B = vehicle.allocation
    wrench = [sum(B[r, i] * f[i] for i in range(4)) for r in range(4)]
    return rigid_body(x, wrench[0], wrench[1:], vehicle.m, vehicle.inertia, vehicle.g,
                      normalise=False)


def rhs(x, a, vehicle):
    """The 17 states' derivative: the rigid body driven by the rotors of eq. (4)'s
    allocation (rotors 1, 3 on the body x axis, counter-clockwise), the rotors' gyroscopic
    torque -w x (0, 0, J (w1 - w2 + w3 - w4)), rotor speeds integrating ``a``."""
    if any(vehicle.drag) or any(vehicle.wind):
        raise InputError("--attitude quaternion flies without drag and wind")
    w1, w2, w3, w4 = x[13], x[14], x[15], x[16]
    T, tphi, tth, tpsi = dyn.thrust_torques((w1 * w1, w2 * w2, w3 * w3, w4 * w4), vehicle)
    af = vehicle.airframe
    p, q_ = x[10], x[11]
    w5 = vehicle.J * (w1 - w2 + w3 - w4)
    body = rigid_body(x[:13], T, (tphi - q_ * w5, tth + p * w5, tpsi),
                      af.m, (af.I_x, af.I_y, af.I_z), vehicle.g, gain=NORM_GAIN)
    return np.array(body + [a[0], a[1], a[2], a[3]])


# -- conversions (numpy) ---------------------------------------------------------------------

def from_euler(roll, pitch, yaw) -> np.ndarray:
    """Quaternions (M, 4) of R = Rz(yaw) Ry(pitch) Rx(roll) (eq. 4's rotation)."""
    cr, sr = np.cos(np.asarray(roll) / 2), np.sin(np.asarray(roll) / 2)
    cp, sp = np.cos(np.asarray(pitch) / 2), np.sin(np.asarray(pitch) / 2)
    cy, sy = np.cos(np.asarray(yaw) / 2), np.sin(np.asarray(yaw) / 2)
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)


def to_euler(q) -> tuple:
    """Roll, pitch, yaw [rad] (Z-Y-X) of quaternions (M, 4), normalised first: any
    attitude, upside down included (the angles only name it, nothing integrates them)."""
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def body_rates(phi, theta, dphi, dtheta, dpsi):
    """Body rates (p, q, r) [rad/s] of Z-Y-X Euler angles and their rates."""
    sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    return (dphi - st * dpsi, cp * dtheta + sp * ct * dpsi, -sp * dtheta + cp * ct * dpsi)


def flat_guess(problem, tf: float, samples: int = 401):
    """The 3D flatness guess (:func:`~drake_energy.models.quadrotor3d.flat_body`) with its
    attitude as quaternions and its Euler rates as body rates; rotor speeds by eq. (2)."""
    from .quadrotor3d import rotors_of
    t, z, wrench = flat_body(problem, tf, samples)
    quat = from_euler(z[:, 6], z[:, 8], z[:, 10])
    rates = np.column_stack(body_rates(z[:, 6], z[:, 8], z[:, 7], z[:, 9], z[:, 11]))
    body = np.column_stack([z[:, 0], z[:, 2], z[:, 4], z[:, 1], z[:, 3], z[:, 5], quat, rates])
    return rotors_of(problem.vehicle, t, body, wrench)


def world_pose(col: dict) -> dict:
    """Position and the quaternion's roll, pitch, yaw (any attitude), roll and yaw unwrapped
    along the samples (the replay interpolates them: a flip's roll runs on through pi
    instead of jumping back through level)."""
    q = np.column_stack([np.atleast_1d(col[n]) for n in ("qw", "qx", "qy", "qz")])
    roll, pitch, yaw = to_euler(q)
    return dict(x=col["x"], y=col["y"], z=col["z"], roll=np.unwrap(roll), pitch=pitch,
                yaw=np.unwrap(yaw))


MODEL = Model(
    name="quaternion", state_names=tuple(STATE_NAMES), input_names=INPUT_NAMES,
    rotors=slice(13, 17), position=(0, 1, 2), velocity=(3, 4, 5), attitude=(6, 7, 8, 9),
    rates=(10, 11, 12), rhs=rhs, flat_guess=flat_guess, world_pose=world_pose,
    rotor_arms=(0.0, np.pi / 2, np.pi, 3 * np.pi / 2), rotor_spins=(1.0, -1.0, 1.0, -1.0),
    histories=(("position [m]", ("x", "y", "z")), ("velocity [m/s]", ("vx", "vy", "vz")),
               ("attitude quaternion [-]", ("qw", "qx", "qy", "qz")),
               ("body rate [rad/s]", ("wx", "wy", "wz")),
               ("rotor speed [rad/s]", ("w1", "w2", "w3", "w4"))),
    path=("x", "y", "z"), state_units=STATE_UNITS, input_units=INPUT_UNITS,
    unit_sphere=("qw", "qx", "qy", "qz"),
    doc="17-state quaternion rigid body (rotor speeds as states), any attitude")
