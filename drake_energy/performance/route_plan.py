"""A delivery route planned with the forward-flight power, against the flight that flew it
(issue 36, item 5): vertical take-off to the cruise altitude, cruise, vertical landing.

The plan here is the route's steady-phase mission: a climb at a constant rate, a level cruise
at a constant airspeed and a descent at a constant rate, each entered and left at a bounded
acceleration (trapezoidal speed profiles, the phases one after another), priced by the
forward-flight model's power of the motion (``aero.motion_power``, the function ``predict``
prices a flown log with), and the three speeds chosen to spend the least energy
(``scipy.optimize.minimize``, bounded).  It is not the collocation OCP of ``solve``, which
would blend the phases (and so spend less) and now plans a forward-flight vehicle too (the
inflow an opaque Drake node that the CasADi walk unrolls, models/inflow.py).

The flown route (:func:`route_of`) is read from the log's motion alone: the height climbed
above the take-off point and the horizontal path length flown while airborne.  Compute only;
SI units."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models import aero

ACCEL = 1.0  # the acceleration at which each phase's speed is reached and left [m/s^2]:
# about what the CMU M100 flights show (their take-off reaches 2-3 m/s in 2-3 s)
SAMPLES = 2001  # samples of each leg's profile (a fixed number: its energy is then smooth
# in the leg's speed, which the minimization needs)
# The speeds' bounds [m/s]: climb and descent within what the M100 flights identified
# (2-3 m/s; descents faster than ~1.5 v_h are beyond the model), cruise up to 20 m/s.
BOUNDS = dict(climb=(0.5, 3.0), speed=(1.0, 20.0), descent=(0.5, 3.0))


def _leg(length: float, speed: float, accel: float = ACCEL, samples: int = SAMPLES):
    """A rest-to-rest leg of ``length`` [m] at cruise ``speed`` [m/s] (trapezoid, or a
    triangle if too short to reach it): time samples, speed and acceleration along it."""
    ramp = speed / accel
    if accel * ramp * ramp > length:  # a triangle: never reaches the speed
        ramp = float(np.sqrt(length / accel))
        speed = accel * ramp
    cruise = max(length - accel * ramp * ramp, 0.0) / speed
    T = 2.0 * ramp + cruise
    t = np.linspace(0.0, T, samples)
    v = np.minimum.reduce([accel * t, np.full_like(t, speed), accel * (T - t)])
    a = np.where(t < ramp, accel, np.where(t > T - ramp, -accel, 0.0))
    return t, v, a


@dataclass(frozen=True)
class Mission:
    """A planned route: its speeds [m/s], duration [s] and energy [J] per phase and in all."""

    climb: float
    speed: float
    descent: float
    phases: dict  # "takeoff", "cruise", "landing" -> dict(duration_s, energy_J)

    @property
    def energy_J(self) -> float:
        """The mission's energy [J]."""
        return float(sum(p["energy_J"] for p in self.phases.values()))

    @property
    def duration_s(self) -> float:
        """The mission's duration [s]."""
        return float(sum(p["duration_s"] for p in self.phases.values()))


def mission(vehicle, height: float, distance: float, climb: float, speed: float,
            descent: float, payload_kg: float = 0.0, accel: float = ACCEL) -> Mission:
    """The energy of the steady-phase mission of a forward-flight ``vehicle`` carrying
    ``payload_kg``: climb ``height`` [m] at ``climb`` [m/s], cruise ``distance`` [m] at
    ``speed``, descend at ``descent``, in still air (module docstring)."""
    ff, m = vehicle.forward_flight, vehicle.m + payload_kg
    phases = {}
    for name, length, vmax, axis, sign in (("takeoff", height, climb, 2, 1.0),
                                          ("cruise", distance, speed, 0, 1.0),
                                          ("landing", height, descent, 2, -1.0)):
        t, v, a = _leg(length, vmax, accel)
        z = np.zeros_like(t)
        vel = [z, z, z]
        acc = [z, z, z]
        vel[axis], acc[axis] = sign * v, sign * a
        p = np.asarray(aero.motion_power(vel, acc, (0.0, 0.0, 0.0), m, ff, vehicle.n_rotors,
                                         vehicle.g, vehicle.energy.avionics_power), float)
        phases[name] = dict(duration_s=float(t[-1]), energy_J=float(np.trapezoid(p, t)))
    return Mission(float(climb), float(speed), float(descent), phases)


def plan_route(vehicle, height: float, distance: float, payload_kg: float = 0.0,
               accel: float = ACCEL, bounds: dict | None = None) -> Mission:
    """The least-energy steady-phase mission: the climb rate, cruise speed and descent rate
    within ``bounds`` (default :data:`BOUNDS`) [m/s].  The phases' energies are independent
    (each leg starts and ends at rest), so each speed is one bounded scalar minimization
    (``scipy.optimize.minimize_scalar``)."""
    from scipy.optimize import minimize_scalar
    b = dict(BOUNDS, **(bounds or {}))
    best = dict(climb=1.0, speed=1.0, descent=1.0)
    for i, (name, phase) in enumerate((("climb", "takeoff"), ("speed", "cruise"),
                                       ("descent", "landing"))):
        def energy(s, i=i, phase=phase):
            speeds = [best["climb"], best["speed"], best["descent"]]
            speeds[i] = s
            return mission(vehicle, height, distance, *speeds, payload_kg=payload_kg,
                           accel=accel).phases[phase]["energy_J"]
        best[name] = float(minimize_scalar(energy, bounds=b[name], method="bounded",
                                           options=dict(xatol=1e-4)).x)
    return mission(vehicle, height, distance, best["climb"], best["speed"], best["descent"],
                   payload_kg=payload_kg, accel=accel)


def route_of(log) -> dict:
    """A flown log's route from its motion (airborne window): the height climbed above the
    take-off point [m], the horizontal path length [m], the mean speeds of its take-off
    climb, cruise and landing descent [m/s] (the log's phases)."""
    s = log.airborne
    pos, v, t = log.pos[s], log.v[s], log.t[s]
    dt = np.diff(t)
    horizontal = np.hypot(v[:, 0], v[:, 1])
    path = float(np.sum(0.5 * (horizontal[1:] + horizontal[:-1]) * dt))
    phase = log.phase[s][:-1]

    def mean(values, name):
        w = dt[phase == name]
        return float(np.sum(values[:-1][phase == name] * w) / w.sum()) if w.sum() else 0.0
    return dict(height_m=float(np.max(pos[:, 2]) - pos[0, 2]), distance_m=path,
                climb_m_s=mean(v[:, 2], "takeoff"), speed_m_s=mean(horizontal, "cruise"),
                descent_m_s=-mean(v[:, 2], "landing"), duration_s=float(t[-1] - t[0]))
