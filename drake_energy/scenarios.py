"""The papers' cases and published numbers, as data (used by tests, benchmarks, reports)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from .params import Battery, phantom2
from .problems import FixedEnergy, FixedTime, Problem


@dataclass(frozen=True)
class Published:
    """A number printed in a paper, with where it is printed."""

    value: float
    unit: str
    source: str


MORBIDI2016 = {
    "scenario1_energy": Published(26.2372e3, "J", "morbidi2016 Sect. IV-A, [4,5,6], psi_f=pi/4"),
    "scenario1_y1_start": Published(15912.0, "A s", "morbidi2016 Sect. IV-A, KiBaM"),
    "scenario1_y1_end": Published(14054.0, "A s", "morbidi2016 Sect. IV-A, KiBaM"),
    "scenario1_discharge": Published(11.67, "%", "morbidi2016 Sect. IV-A, KiBaM"),
    "scenario2_energy": Published(20.5513e3, "J", "morbidi2016 Sect. IV-B, m = 1.0 kg"),
    "scenario3_tf": Published(16.7704, "s", "morbidi2016 Sect. IV-C, E_tot = 22 kJ"),
    "scenario3_intervals": Published(60, "-", "morbidi2016 Sect. IV-C"),
    "baseline_energy": Published(27.0168e3, "J", "morbidi2016 Sect. IV-A, sliding mode"),
    "hover_1300g": Published(912.109, "rad/s", "morbidi2016 Sect. IV-A (8710 rpm)"),
    "hover_1000g": Published(800.059, "rad/s", "morbidi2016 Sect. IV-B (7640 rpm)"),
}

# ganchaudhuri Table III: mission -> {vehicle: (energy [J], optimal time [s])}.
GANCHAUDHURI_TABLE3 = {
    "M1": ((0.0, 0.0, 25.0), {"q1": (7624.0, 5.8), "q2": (2817.6, 4.2)}),
    "M2": ((20.0, 0.0, 30.0), {"q1": (9079.1, 6.7), "q2": (3364.3, 5.0)}),
    "M3": ((30.0, 0.0, 20.0), {"q1": (8507.4, 6.0), "q2": (3476.6, 5.0)}),
    "M4": ((40.0, 30.0, 20.0), {"q1": (9896.8, 6.9), "q2": (4135.9, 5.8)}),
}
GANCHAUDHURI_THEOREM1_Q1 = {"T": 16.79, "T_dot": 32.08, "tau": 0.73, "tau_dot": 2.81}


def mission(name: str, vehicle: str = "q1", *, tf_min: float = 0.5,
            tf_max: float = 60.0) -> Problem:
    """ganchaudhuri OCP-I: open final time, Table II bounds, hover to hover from the origin."""
    from .params import get_vehicle
    from .problems import FreeTime
    goal, _ = GANCHAUDHURI_TABLE3[name]
    return Problem(vehicle=get_vehicle(vehicle), goal=goal, time=FreeTime(tf_min, tf_max),
                   name=f"ganchaudhuri {name} on {vehicle.upper()}")


SCENARIO1_BATTERY = Battery(C=18720.0, gamma=0.85, k_F=4.5e-5)


def scenario1(goal=(4.0, 5.0, 6.0), *, mass: float = 1.3) -> Problem:
    """morbidi2016 scenario 1 (eq. 13): origin to a vertex, psi_f = pi/4, tf = 20 s."""
    return Problem(vehicle=phantom2(mass), goal=tuple(goal), goal_yaw=math.pi / 4,
                   time=FixedTime(20.0), name=f"morbidi2016 scenario 1 {list(goal)}")


def scenario1_vertices() -> list[tuple]:
    """The eight vertices x in {-4, 4}, y in {-5, 5}, z in {6, 12} [m]."""
    return list(itertools.product((-4.0, 4.0), (-5.0, 5.0), (6.0, 12.0)))


def scenario2() -> Problem:
    """morbidi2016 scenario 2: scenario 1 to [4, 5, 6] with the dry mass 1.0 kg."""
    p = scenario1(mass=1.0)
    return Problem(vehicle=p.vehicle, goal=p.goal, goal_yaw=p.goal_yaw, time=p.time,
                   name="morbidi2016 scenario 2 (m = 1.0 kg)")


def scenario3(*, tf_min: float = 0.5, tf_max: float = 30.0,
              max_rotor_accel: float | None = 1000.0) -> Problem:
    """morbidi2016 scenario 3: E_tot = 22 kJ, eta = 1, Q = 0, free end time (eq. 12).

    The paper sets no rotor-acceleration bound.  Without one, with Q = 0, the c7 a^2 term
    lets rotor-acceleration chattering burn any budget arbitrarily fast, so the minimum time
    is not attained (IPOPT drifted to tf = 2.4 s with 3632 rad/s rotor speeds in the replay).
    The default bound +-1000 rad/s^2 is ganchaudhuri's for this motor (Table I, Q1).
    """
    return Problem(vehicle=phantom2(), goal=(4.0, 5.0, 6.0), goal_yaw=math.pi / 4,
                   time=FixedEnergy(22e3, eta=1.0, effort_weight=0.0, tf_min=tf_min,
                                    tf_max=tf_max),
                   max_rotor_accel=max_rotor_accel,
                   name="morbidi2016 scenario 3 (E_tot = 22 kJ)")
