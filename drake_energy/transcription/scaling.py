"""The program's units, from the vehicle and the mission: :class:`Scaling`.

Computed once per transcription (``Transcription.scaling``) by :func:`scaling_for` and
printed by ``drake-energy solve --verbose``.  No number in it is a constant chosen for one
vehicle: each is a figure of the problem (the vehicle's hover, the flight's time and mesh).

* rotor speeds in units of the hover speed w_h, rotor accelerations (the inputs) in w_h per
  second;
* the energy objective in units of the hover energy of one mean interval, P_h T / (N - 1), so
  the energy's collocation rows and the objective weigh alike whatever the vehicle's size
  (a constant unit, or one much larger or smaller, outweighs one or the other: DESIGN.md).
  Where the objective is the energy state (drives that regenerate, the forward-flight
  drive, whose state is its drawn energy) the state takes that unit too.  Without
  regeneration the objective is the per-interval drawn energies (each about one such
  unit) and the net energy state only rides along; where the time steps are variables
  (a free end time, waypoints' free passing times) its rows are differentiated in them,
  P_h / unit each, so there it takes the size it reaches, the whole flight's hover
  energy P_h T (``energy_J``; ``objective_J`` is then the interval's).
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
    energy_J: float  # the energy state's unit [J]
    hover_power_W: float  # P_h, all motors at w_h and the avionics [W]
    time_s: float  # the flight's time T [s] (the fixed end time, else the guess's)
    interval_s: float  # the mean interval T / (N - 1) [s]
    length_m: float  # the flight's straight-line length [m] (reported; positions are SI)
    objective_J: float | None = None  # the energy objective's and the drawn energies' unit
    # [J] (None: energy_J, the state is the objective)

    @property
    def objective_unit_J(self) -> float:
        """The energy objective's unit [J] (the per-interval drawn energies' too)."""
        return self.energy_J if self.objective_J is None else self.objective_J

    def describe(self) -> list:
        """(label, value) rows for ``solve --verbose``."""
        return [("rotor speed", f"{self.rotor_speed_rad_s:.6g} rad/s (hover)"),
                ("rotor acceleration", f"{self.rotor_speed_rad_s:.6g} rad/s^2 (hover speed "
                                       "per second)"),
                *self._energy_rows(),
                ("time", f"{self.time_s:.6g} s, intervals {self.interval_s:.6g} s (SI)"),
                ("collocation rows", f"state units per {self.interval_s:.6g} s (an interval)"),
                ("length", f"{self.length_m:.6g} m (positions and velocities in SI)")]

    def _energy_rows(self) -> list:
        interval = (f"{self.objective_unit_J:.6g} J (hover power {self.hover_power_W:.6g} W x "
                    f"an interval {self.interval_s:.6g} s)")
        if self.objective_J is None:
            return [("energy (state, objective)", interval)]
        return [("energy (objective, drawn)", interval),
                ("energy state", f"{self.energy_J:.6g} J (hover power x the flight's "
                                 f"{self.time_s:.6g} s: it only rides along)")]

    def to_dict(self) -> dict:
        """The units by field name (SI values), for a report or a result's extra."""
        return asdict(self)


def free_steps(fixed_tf: float | None, via) -> bool:
    """Whether a problem's time steps are variables of its program: its end time free
    (``fixed_tf`` None), or waypoints ``via`` passed at free times (else the fixed end time
    pins them)."""
    return fixed_tf is None or bool(via)


def scaling_for(problem, knots: int) -> Scaling:
    """The units of ``problem``'s program on ``knots`` knots (see the module)."""
    import math

    from ..models.aero import flies_forward
    from ..models.dynamics import hover_power
    v = problem.vehicle
    w_h = float(v.hover_speed)
    tf = float(problem.time.fixed_tf or problem.tf_guess())
    interval = tf / max(int(knots) - 1, 1)
    p_h = float(hover_power(v))
    if not (math.isfinite(p_h) and p_h > 0):  # a vehicle that hovers on nothing (never
        p_h = v.m * v.g * 1.0  # seen): its weight lifted at 1 m/s [W] keeps the unit > 0
    length = math.dist(tuple(problem.start), tuple(problem.goal))
    ride_along = (not getattr(problem, "regeneration", True) and not flies_forward(v)
                  and free_steps(problem.time.fixed_tf, getattr(problem, "via", ())))
    return Scaling(rotor_speed_rad_s=w_h, energy_J=p_h * (tf if ride_along else interval),
                   hover_power_W=p_h, time_s=tf, interval_s=interval, length_m=length,
                   objective_J=p_h * interval if ride_along else None)
