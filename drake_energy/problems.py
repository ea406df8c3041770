"""Declarative problem objects: what to optimize, not how.

Three time modes (morbidi2016): :class:`FixedTime` (eq. 10), :class:`FreeTime` (minimum
energy with the end time in bounds) and :class:`FixedEnergy` (eq. 12, isoperimetric state
x17(tf) = E_tot, minimize int(eta + a'Qa) dt with Q = effort_weight * I).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from .dynamics import STATE_NAMES_3D
from .errors import InputError
from .params import Vehicle


@dataclass(frozen=True)
class FixedTime:
    """Minimum energy with fixed end time tf [s]."""

    tf: float

    def __post_init__(self):
        _check_positive("end time --tf", self.tf)


@dataclass(frozen=True)
class FreeTime:
    """Minimum energy with the end time free in [tf_min, tf_max] [s]."""

    tf_min: float
    tf_max: float

    def __post_init__(self):
        _check_time_range(self.tf_min, self.tf_max)


@dataclass(frozen=True)
class FixedEnergy:
    """Fixed energy E_tot [J], free end time: minimize int(eta + w a'a) dt, eq. (12)."""

    energy_J: float
    eta: float = 1.0  # weight on elapsed time [-]
    effort_weight: float = 0.0  # Q = effort_weight * I [s^4/rad^2]
    tf_min: float = 0.5
    tf_max: float = 100.0

    def __post_init__(self):
        _check_positive("energy budget --energy-budget", self.energy_J)
        if not (self.eta >= 0 and self.effort_weight >= 0 and self.eta + self.effort_weight > 0):
            raise InputError("--eta and --effort-weight must be >= 0 and not both zero, got "
                             f"eta={self.eta}, effort weight={self.effort_weight}")
        _check_time_range(self.tf_min, self.tf_max)


TimeMode = Union[FixedTime, FreeTime, FixedEnergy]


@dataclass(frozen=True)
class Problem:
    """Hover-to-hover flight of a 3D quadrotor (morbidi2016 eq. 13 boundary states).

    Positions [m], yaw [rad]; both ends have zero velocities, zero roll and pitch and
    all rotors at the vehicle's hover speed.  ``state_bounds`` maps state names of
    ``STATE_NAMES_3D`` to (lower, upper) in SI units.
    """

    vehicle: Vehicle
    goal: tuple
    time: TimeMode
    start: tuple = (0.0, 0.0, 0.0)
    start_yaw: float = 0.0
    goal_yaw: float = 0.0
    max_rotor_accel: float | None = None  # |a_j| bound [rad/s^2]; None: vehicle default
    state_bounds: dict = field(default_factory=dict)
    name: str = ""

    def __post_init__(self):
        for label, p in (("goal", self.goal), ("start", self.start)):
            if len(p) != 3 or not all(math.isfinite(float(c)) for c in p):
                raise InputError(f"--{label} needs three finite coordinates X Y Z in m, got {p}")
        object.__setattr__(self, "goal", tuple(float(c) for c in self.goal))
        object.__setattr__(self, "start", tuple(float(c) for c in self.start))
        if self.max_rotor_accel is not None and not self.max_rotor_accel > 0:
            raise InputError(
                f"--max-rotor-accel must be positive (rad/s^2), got {self.max_rotor_accel}")
        for name, (lo, hi) in self.state_bounds.items():
            if name not in STATE_NAMES_3D:
                raise InputError(f"unknown state '{name}' in state bounds; known: "
                                 + " ".join(STATE_NAMES_3D))
            if lo > hi:
                raise InputError(f"state bound for {name} has lower {lo} > upper {hi}")
        for label, x in (("start", self.x_start), ("goal", self.x_goal)):
            lo, hi = self.state_lower_upper()
            bad = [(n, x[i], lo[i], hi[i]) for i, n in enumerate(STATE_NAMES_3D)
                   if not lo[i] - 1e-9 <= x[i] <= hi[i] + 1e-9]
            if bad:
                n, val, lo_i, hi_i = bad[0]
                raise InputError(f"the {label} state is outside the state bounds of "
                                 f"{self.vehicle.name}: {n} = {val:g} not in "
                                 f"[{lo_i:g}, {hi_i:g}]")

    @property
    def accel_bound(self) -> float | None:
        """Effective |rotor acceleration| bound [rad/s^2] or None."""
        if self.max_rotor_accel is not None:
            return self.max_rotor_accel
        return self.vehicle.max_rotor_accel

    def _boundary(self, p, yaw) -> np.ndarray:
        x = np.zeros(16)
        x[[0, 2, 4]] = p
        x[10] = yaw
        x[12:16] = self.vehicle.hover_speed
        return x

    @property
    def x_start(self) -> np.ndarray:
        """Initial state (16) in SI units."""
        return self._boundary(self.start, self.start_yaw)

    @property
    def x_goal(self) -> np.ndarray:
        """Final state (16) in SI units."""
        return self._boundary(self.goal, self.goal_yaw)

    def state_lower_upper(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper state bounds (16): rotor speeds in [0, w_max] always."""
        lo = np.full(16, -np.inf)
        hi = np.full(16, np.inf)
        lo[12:16] = 0.0
        hi[12:16] = self.vehicle.w_max
        merged = {name: (a, b) for name, a, b in self.vehicle.state_bounds}
        merged.update(self.state_bounds)  # the problem's bounds override the vehicle's
        for name, (a, b) in merged.items():
            i = STATE_NAMES_3D.index(name)
            lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
        return lo, hi

    @property
    def kind(self) -> str:
        return {FixedTime: "fixed_time", FreeTime: "free_time",
                FixedEnergy: "fixed_energy"}[type(self.time)]

    def tf_guess(self) -> float:
        """End time [s] used to build the initial guess."""
        t = self.time
        if isinstance(t, FixedTime):
            return t.tf
        if isinstance(t, FixedEnergy):
            # Hover dominates the power: the budget lasts about E_tot / P_hover seconds.
            from .dynamics import hover_power
            guess = t.energy_J / hover_power(self.vehicle)
        else:
            dist = float(np.linalg.norm(np.subtract(self.goal, self.start)))
            guess = max(2.0, 2.0 * math.sqrt(max(dist, 1e-3)))  # gentle pace
        return float(np.clip(guess, t.tf_min, t.tf_max))


def _check_positive(label, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(f"{label} must be a positive number, got {value}")


def _check_time_range(tf_min, tf_max):
    _check_positive("--tf-min", tf_min)
    _check_positive("--tf-max", tf_max)
    if tf_min > tf_max:
        raise InputError(f"--tf-min ({tf_min} s) is larger than --tf-max ({tf_max} s)")
