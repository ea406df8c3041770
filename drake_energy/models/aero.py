"""The forward-flight power of a multirotor: momentum theory with the inflow of the airspeed.

One rotor of thrust T_r [N] meets the air at an axial speed V_z (along its disk normal, > 0
when the air enters from above: climb, or the forward tilt of cruise) and an edgewise speed
V_xy [m/s].  Its shaft power [W] is

    P_shaft = kappa T_r v_i + T_r V_z + P_profile

* v_h = sqrt(T_r / (2 rho A)): the hover induced velocity (A = pi R^2);
* v_i = v_h (w + dw): Glauert's inflow, w the positive root of w^2 (X^2 + (Z + w)^2) = 1
  with Z = V_z / v_h, X = V_xy / v_h (Leishman, "Principles of Helicopter Aerodynamics",
  2nd ed., 2006, eq. 2.200 and Sect. 2.14), found by ``NEWTON_STEPS`` unrolled Newton steps
  from the axial root -Z/2 + sqrt(Z^2/4 + 1) (an upper bound); dw a smooth excess through
  the vortex-ring region of slow descent, c_vrs s / (1 + s^2) / (1 + X^2 / X_VRS^2) with s
  the smoothed descent rate max(0, -Z), zero in hover (it vanishes in climb and with
  edgewise flow; with
  c_vrs ~ 0.18 it follows Leishman's empirical axial-descent curve, Fig. 2.21, to Z ~ -1.5);
* kappa: the induced-power factor of a real rotor (tip losses, non-uniform inflow);
* T_r V_z: the work done on the air moving through the disk -- climb, the body's parasite
  drag and the change of kinetic energy, the thrust's work on the airspeed;
* P_profile = P0 (T_r / T_ref)^(3/2) (1 + k mu^2): the blades' profile power, which grows
  as the rotor speed cubed for a fixed-pitch rotor (T ~ Omega^2) and with the advance ratio
  mu = V_xy / (Omega R) (Leishman eq. 5.44: k = 4.65 for a uniform blade);
  mu^2 = V_xy^2 C_T rho A / T_r, from T_r = C_T rho A (Omega R)^2.

The drive (ESC and motor) turns P_shaft / eta into battery power and does not regenerate:
each rotor's electrical power is softplus(P_shaft / eta + P_accel), softplus(p) = (p +
sqrt(p^2 + eps^2)) / 2, eps = ``SOFTPLUS_SHARE`` of the rotor's ideal hover power at T_ref;
P_accel is the BLDC model's part in the rotor acceleration (c6 a + c7 a^2 + c8 w a + c9 w^2
a of morbidi2016 eq. 7: the rotor's inertia and its copper losses), zero in a flight log.
The vehicle's battery power adds the avionics' constant draw.

The reading of the 3D model (rotor speeds as states, morbidi2016): its BLDC electrical power
is a function of the rotor speed and acceleration only.  With a forward-flight model the
static aerodynamic part (the terms in w alone, c1..c5) is replaced by the momentum-theory
power above at the rotor's thrust kappa_b w^2 and the body's airspeed, through the drive's
efficiency; the terms in the acceleration stay.  The body's quadratic drag 1/2 rho CdA |v_a|
v_a then also acts on its motion (``drag_acceleration``), so that the power that overcomes it
(inside T_r V_z) is the work of a force the vehicle feels.  From a flight log (no rotor
speeds) the thrust is the one the motion needs, F = m (a + g e_z) + drag (``motion_power``).

Scalar-generic: only + - * / and sqrt, so float, numpy arrays, Drake's Expression and
AutoDiffXd and CasADi's SX give the same numbers, with exact second derivatives.  Valid for
descents slower than ~1.5 v_h (the windmill-brake state is not modelled).  SI units.
"""

from __future__ import annotations

import numpy as np
from . import dynamics as dyn
from .inflow import INFLOW_NODE, NEWTON_STEPS, glauert_inflow, has_inflow_node, inflow_node
from .base import model_of
from ..vehicles.params import ForwardFlight

__all__ = ["INFLOW_NODE", "NEWTON_STEPS", "glauert_inflow", "has_inflow_node", "inflow_node"]

X_VRS = 0.7  # edgewise speed (in v_h) at which the vortex-ring excess has halved [-]
EPS_Z = 0.1  # smoothing of the climb/descent switch of the vortex-ring excess (in v_h) [-]
EPS_V = 0.1  # smoothing of |v_a| in the drag, sqrt(v_a.v_a + EPS_V^2) [m/s]
SOFTPLUS_SHARE = 0.1  # width of the drive's softplus, a share of the ideal hover power [-]
THRUST_FLOOR = 1e-4  # share of T_ref added under v_h's root: finite at zero thrust [-]


def sqrt(v):
    """sqrt for float, numpy, AutoDiffXd, Expression and CasADi alike."""
    return dyn._elementary("sqrt", v)


def glauert_residual(w, Z, X2):
    """The implicit form w^2 (X^2 + (Z + w)^2) - 1 of :func:`glauert_inflow`."""
    return w * w * (X2 + (Z + w) * (Z + w)) - 1.0


def vortex_ring_excess(Z, X2, c_vrs: float):
    """The smooth excess of induced velocity (in v_h) of a descending rotor [-]."""
    # the descent rate max(0, -Z), smoothed over EPS_Z and exactly 0 in hover (so that no
    # excess of the hover's vanishes in climb: the climb then pays its potential energy)
    r = sqrt(Z * Z + EPS_Z * EPS_Z)
    s = 0.5 * (r - EPS_Z) * (1.0 - Z / r)
    return c_vrs * s / (1.0 + s * s) / (1.0 + X2 / (X_VRS * X_VRS))


def ideal_hover_power(ff: ForwardFlight) -> float:
    """Ideal induced power of one rotor at T_ref, T_ref^(3/2) / sqrt(2 rho A) [W]."""
    return ff.T_ref**1.5 / float(np.sqrt(2.0 * ff.rho * ff.area))


def rotor_shaft_power(T_r, V_z, V_xy2, ff: ForwardFlight, parts: bool = False):
    """Aerodynamic shaft power of one rotor [W] at thrust ``T_r`` [N], axial airspeed ``V_z``
    [m/s] and squared edgewise airspeed ``V_xy2`` [m^2/s^2] (module docstring); with
    ``parts`` also a dict of its terms (induced, work on the air, profile) and the inflow."""
    Ts = T_r + THRUST_FLOOR * ff.T_ref
    vh2 = Ts / (2.0 * ff.rho * ff.area)
    vh = sqrt(vh2)
    Z = V_z / vh
    X2 = V_xy2 / vh2
    w = glauert_inflow(Z, X2) + vortex_ring_excess(Z, X2, ff.c_vrs)
    induced = ff.kappa * T_r * vh * w
    tr = Ts / ff.T_ref
    mu2 = V_xy2 * ff.C_T * ff.rho * ff.area / Ts
    profile = ff.P0 * tr * sqrt(tr) * (1.0 + ff.k * mu2)
    air = T_r * V_z
    total = induced + air + profile
    if not parts:
        return total
    return total, dict(induced=induced, air=air, profile=profile, w=w, v_h=vh, mu2=mu2)


def drive_power(shaft, ff: ForwardFlight, accel_power=0.0):
    """Electrical power of one rotor's drive [W]: softplus(shaft / eta + accel_power), a drive
    that does not regenerate (module docstring)."""
    p = shaft / ff.eta + accel_power
    eps = SOFTPLUS_SHARE * ideal_hover_power(ff)
    return 0.5 * (p + sqrt(p * p + eps * eps))


def drag_force(va, ff: ForwardFlight):
    """The force [N] the air's drag 1/2 rho CdA |v_a| v_a takes *from* the thrust (so, the
    drag on the body is minus this) at airspeed ``va`` (3 components) [m/s]."""
    speed = sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2] + EPS_V * EPS_V)
    half = 0.5 * ff.rho * ff.CdA * speed
    return [half * va[0], half * va[1], half * va[2]]


def motion_power(v, a, wind, m, ff: ForwardFlight, n_rotors: int, g: float,
                 avionics_power: float, parts: bool = False):
    """Battery power [W] of a vehicle of mass ``m`` [kg] flying at ground velocity ``v`` and
    acceleration ``a`` (3 components each, world frame, z up; each a number, array or
    symbol) in the air moving at ``wind`` [m/s]: the thrust the motion needs, F = m (a + g
    e_z) + drag, shared by ``n_rotors`` equal rotors along F / |F| (a flight log's model:
    no rotor speeds, no rotor acceleration)."""
    va = [v[0] - wind[0], v[1] - wind[1], v[2] - wind[2]]
    d = drag_force(va, ff)
    F = [m * a[0] + d[0], m * a[1] + d[1], m * (a[2] + g) + d[2]]
    T = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2])
    FV = F[0] * va[0] + F[1] * va[1] + F[2] * va[2]
    c = (va[1] * F[2] - va[2] * F[1], va[2] * F[0] - va[0] * F[2],
         va[0] * F[1] - va[1] * F[0])
    V_xy2 = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / (T * T)
    shaft = rotor_shaft_power(T / n_rotors, FV / T, V_xy2, ff, parts=parts)
    if parts:
        shaft, terms = shaft
    total = avionics_power + n_rotors * drive_power(shaft, ff)
    if not parts:
        return total
    return total, dict(terms, thrust=T, shaft=n_rotors * shaft)


def accel_power(w, a, c):
    """The BLDC power in the rotor acceleration [W] (morbidi2016 eq. 7's c6, c7, c8, c9)."""
    return a * (c.c6 + w * (c.c8 + w * c.c9)) + c.c7 * a * a


def rotor_state_power(x, a, vehicle):
    """Battery power [W] of the 3D quadrotor at state ``x`` (the 16 states of
    :mod:`~drake_energy.models.quadrotor3d`) and rotor accelerations ``a`` [rad/s^2] with
    its forward-flight model: each rotor's thrust kappa_b w^2 along the body z axis, the
    body's airspeed v - wind (module docstring)."""
    ff = vehicle.forward_flight
    va = (x[1] - vehicle.wind[0], x[3] - vehicle.wind[1], x[5] - vehicle.wind[2])
    t = dyn.body_z_axis(x[6], x[8], x[10])
    V_z = va[0] * t[0] + va[1] * t[1] + va[2] * t[2]
    V_xy2 = va[0] * va[0] + va[1] * va[1] + va[2] * va[2] - V_z * V_z
    total = vehicle.energy.avionics_power
    for j in range(vehicle.n_rotors):
        w = x[12 + j]
        shaft = rotor_shaft_power(vehicle.kappa_b * w * w, V_z, V_xy2, ff)
        total = total + drive_power(shaft, ff, accel_power(w, a[j], vehicle.energy))
    return total


def drag_acceleration(x, vehicle):
    """The acceleration [m/s^2, world] of the body's quadratic drag, -1/2 rho CdA |v_a| v_a
    / m, of a forward-flight vehicle at state ``x``."""
    va = (x[1] - vehicle.wind[0], x[3] - vehicle.wind[1], x[5] - vehicle.wind[2])
    d = drag_force(va, vehicle.forward_flight)
    m = vehicle.m
    return [-d[0] / m, -d[1] / m, -d[2] / m]


def level_power(vehicle, speed, wind: float = 0.0):
    """Battery power [W] of steady level flight at ground speed ``speed`` [m/s] (numbers or
    an array) along x against a head wind ``wind`` [m/s], the forward-flight model's."""
    V = np.asarray(speed, float)
    z = np.zeros_like(V)
    return motion_power((V, z, z), (z, z, z), (z - wind, z, z), vehicle.m,
                        vehicle.forward_flight, vehicle.n_rotors, vehicle.g,
                        vehicle.energy.avionics_power)


def flies_forward(vehicle) -> bool:
    """Whether ``vehicle``'s power is the forward-flight model's (a planar vehicle: never)."""
    return getattr(vehicle, "power_model", "static") == "forward-flight"


def vehicle_power(x, a, vehicle, model, *, drawn: bool = False, eps: float | None = None):
    """The vehicle's battery power [W] at SI state ``x`` and rotor accelerations ``a`` of
    ``model``, the avionics' draw included once: the forward-flight model's
    (:func:`rotor_state_power`, whose drive does not regenerate, so ``drawn`` changes
    nothing) or, static, the motors' eq. (7) (``dynamics.total_power``; with ``drawn`` each
    motor's part where positive, smoothed over ``eps`` [W], ``dynamics.drawn_power``).
    Every energy of a plan, its replay and its battery calls this: the transcription's
    energy state (``plant.scaled_rhs``), the pack's load (``transcription.battery``,
    ``problems.battery.electrical_power``), ``systems.flight_power``, the flight Diagram's
    meter and the thrust-torque method's.  Scalar-generic: with numpy arrays (one per state
    and input) it prices many samples at once."""
    if flies_forward(vehicle):
        return rotor_state_power(x, a, vehicle)
    w = [x[model.rotors.start + j] for j in range(model.n_u)]
    if drawn:
        return dyn.drawn_power(w, a, vehicle.energy,
                               dyn.DRAWN_POWER_EPS_W if eps is None else eps)
    return dyn.total_power(w, a, vehicle.energy)


def samples_power(vehicle, x, u, *, drawn: bool = False, eps: float | None = None):
    """:func:`vehicle_power` of SI samples ``x`` (M, n_x) and ``u`` (M, n_u) [W] (M)."""
    x, u = np.asarray(x, float), np.asarray(u, float)
    return np.asarray(vehicle_power(list(x.T), list(u.T), vehicle, model_of(vehicle),
                                    drawn=drawn, eps=eps), float) * np.ones(len(x))


def hover_state(vehicle):
    """The SI state of hover at the origin, at rest, every rotor at the boundary hover
    speed (``vehicle.hover_speed``), and the zero rotor accelerations."""
    m = model_of(vehicle)
    x = [0.0] * m.n_x
    for j in range(m.n_u):
        x[m.rotors.start + j] = vehicle.hover_speed
    return x, [0.0] * m.n_u


def hover_power(vehicle) -> float:
    """The vehicle's battery power in hover [W], avionics included: :func:`vehicle_power`
    at :func:`hover_state` (static: ``dynamics.hover_power``, eq. (7) at the hover speed)."""
    x, a = hover_state(vehicle)
    return float(vehicle_power(x, a, vehicle, model_of(vehicle)))
