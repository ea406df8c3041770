"""The program's units, from the vehicle and the mission: :class:`Scaling`.

Computed once per transcription (``Transcription.scaling``) by :func:`scaling_for` and
printed by ``drake-energy solve --verbose``.  No number in it is a constant chosen for one
vehicle: each is a figure of the problem (the vehicle's hover, the flight's time and mesh).

* rotor speeds in units of the hover speed w_h, rotor accelerations (the inputs) in w_h per
  second;
* the energy state in units of the hover energy of one mean interval, P_h T / (N - 1), so
  the energy's collocation rows and the objective weigh alike whatever the vehicle's size.
  The energy objective is that state, so it is scaled the same way.  (Half of it solved the
  Crazyflie faster but let a waypoint flight of the Phantom 2, free passing time, run away
  to negative energies: an objective that large outweighs the rows.)  (A fixed 1 kJ, tuned
  on the Phantom 2's 1.3 kW, left the Crazyflie's 7 W hop an objective of 0.03: 507
  iterations at 101 knots and 2856 for an identified copy, against 6 for the Phantom 2;
  the measurements are in DESIGN.md.)
* positions, velocities, angles and body rates, and the time steps, in SI units: the
  interior points' Hermite rows and the terms' placement are written in them, and on the
  vehicles measured (27 g to 3 kg) they were not what slowed the solves.
* the collocation rows (Drake's Hermite-Simpson defects, a rate: state units per second)
  times the mean interval, each the state's mismatch over one interval in its own units
  (``Transcription.dynamics``): a 27 g vehicle's body-rate rows, 435 rad/s^2 per hover
  speed of rotor difference, no longer trip IPOPT's gradient-based row scaling, which
  weighed them down (DESIGN.md, "Measurements behind the design").

Light on purpose (no pydrake): the CLI and the benchmarks read it before any solve.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Scaling:
    """One unit of each scaled quantity, in SI units (value_SI = scaled * unit)."""

    rotor_speed_rad_s: float  # the hover speed w_h [rad/s] (the vehicle's, as its boundary)
    energy_J: float  # the energy state's and the energy objective's unit [J]
    hover_power_W: float  # P_h, all motors at w_h and the avionics [W]
    time_s: float  # the flight's time T [s] (the fixed end time, else the guess's)
    interval_s: float  # the mean interval T / (N - 1) [s]
    length_m: float  # the flight's straight-line length [m] (reported; positions are SI)

    def describe(self) -> list:
        """(label, value) rows for ``solve --verbose``."""
        return [("rotor speed", f"{self.rotor_speed_rad_s:.6g} rad/s (hover)"),
                ("rotor acceleration", f"{self.rotor_speed_rad_s:.6g} rad/s^2 (hover speed "
                                       "per second)"),
                ("energy (state, objective)", f"{self.energy_J:.6g} J (hover power "
                                              f"{self.hover_power_W:.6g} W x an interval "
                                              f"{self.interval_s:.6g} s)"),
                ("time", f"{self.time_s:.6g} s, intervals {self.interval_s:.6g} s (SI)"),
                ("collocation rows", f"state units per {self.interval_s:.6g} s (an interval)"),
                ("length", f"{self.length_m:.6g} m (positions and velocities in SI)")]

    def to_dict(self) -> dict:
        """The units by field name (SI values), for a report or a result's extra."""
        return asdict(self)


def scaling_for(problem, knots: int) -> Scaling:
    """The units of ``problem``'s program on ``knots`` knots (see the module)."""
    import math

    from ..models.dynamics import hover_power
    v = problem.vehicle
    w_h = float(v.hover_speed)
    tf = float(problem.time.fixed_tf or problem.tf_guess())
    interval = tf / max(int(knots) - 1, 1)
    p_h = float(hover_power(v))
    if not (math.isfinite(p_h) and p_h > 0):  # a vehicle that hovers on nothing (never
        p_h = v.m * v.g * 1.0  # seen): its weight lifted at 1 m/s [W] keeps the unit > 0
    length = math.dist(tuple(problem.start), tuple(problem.goal))
    return Scaling(rotor_speed_rad_s=w_h, energy_J=p_h * interval,
                   hover_power_W=p_h, time_s=tf, interval_s=interval, length_m=length)
