"""Seeded random missions inside each vehicle's envelope, for reliability studies
(``benchmarks/reliability.py``): flights nobody tuned the package to.

Groups: Phantom 2 fixed and free time; the planar vehicle fixed and free time; Q1 and Q2
open final time inside their state bounds; energy budgets on the Phantom 2, feasible
(above the flight's least energy) and infeasible (below it); end times too short for the
rotor limits.  Each mission says whether it is expected to be refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .vehicle_files import get_vehicle
from .problems import FixedEnergy, FixedTime, FreeTime, PlanarProblem, Problem
from .problems.world import World

SPACE = World.empty()  # the envelope of the dynamics: goals below the start, no floor

GROUPS = ("phantom2 fixed time", "phantom2 free time", "planar fixed time",
          "planar free time", "q1 open time", "q2 open time", "budget feasible",
          "budget infeasible", "end time too short")


@dataclass(frozen=True)
class Mission:
    """One random flight: its group, the problem, and whether it should be refused."""

    group: str
    seed: int
    problem: object
    infeasible: bool = False
    note: str = ""


def _goal3(rng, lo=(-8.0, -8.0, -4.0), hi=(8.0, 8.0, 8.0), min_dist=1.0):
    while True:
        g = rng.uniform(lo, hi)
        if np.linalg.norm(g) >= min_dist:
            return tuple(float(c) for c in g)


def mission(group: str, seed: int) -> Mission:
    """The mission ``seed`` of ``group`` (deterministic)."""
    rng = np.random.default_rng([GROUPS.index(group), seed])
    if group in ("phantom2 fixed time", "phantom2 free time"):
        goal = _goal3(rng)
        dist = float(np.linalg.norm(goal))
        yaw = float(rng.uniform(-math.pi / 2, math.pi / 2))
        time = (FixedTime(float(rng.uniform(3.0, 4.0) * math.sqrt(dist) + 2.0))
                if group.endswith("fixed time") else FreeTime(1.0, 30.0))
        return Mission(group, seed, Problem(get_vehicle("phantom2"), goal, time,
                                            goal_yaw=yaw, max_rotor_accel=1000.0, world=SPACE))
    if group.startswith("planar"):
        start = (float(rng.uniform(-3, 3)), float(rng.uniform(0, 5)))
        goal = (start[0] + float(rng.uniform(-4, 4)), start[1] + float(rng.uniform(-6, 8)))
        dist = math.dist(start, goal)
        T = float(np.clip(0.6 * math.sqrt(max(dist, 0.5)) + 1.2, 1.5, 5.0))
        time = FixedTime(T) if group.endswith("fixed time") else FreeTime(T, 10.0)
        return Mission(group, seed, PlanarProblem(get_vehicle("planar-morbidi2021"), goal,
                                                  time, start=start, world=SPACE))
    if group in ("q1 open time", "q2 open time"):
        vehicle = get_vehicle(group[:2])
        goal = (float(rng.uniform(0, 40)), float(rng.uniform(0, 40)), float(rng.uniform(2, 35)))
        return Mission(group, seed, Problem(vehicle, goal, FreeTime(0.5, 60.0), world=SPACE))
    if group.startswith("budget"):
        goal = _goal3(rng, min_dist=2.0)
        feasible = group == "budget feasible"
        factor = float(rng.uniform(1.2, 1.8) if feasible else rng.uniform(0.2, 0.9))
        # The budget is a factor of the hover energy over the gentle-pace time, a scale
        # known before solving (feasible: at least 1.2x, so above the least energy).
        from .dynamics import hover_power
        v = get_vehicle("phantom2")
        pace = 2.0 * math.sqrt(float(np.linalg.norm(goal)))
        budget = factor * hover_power(v) * (pace if feasible else 0.5 * pace)
        return Mission(group, seed, Problem(v, goal, FixedEnergy(budget, tf_min=0.5,
                                                                  tf_max=30.0),
                                            max_rotor_accel=1000.0, world=SPACE),
                       infeasible=not feasible, note=f"budget {budget:.0f} J")
    if group == "end time too short":
        goal = _goal3(rng, min_dist=3.0)
        tf = float(rng.uniform(0.3, 1.5))
        return Mission(group, seed, Problem(get_vehicle("phantom2"), goal, FixedTime(tf),
                                            max_rotor_accel=1000.0, world=SPACE),
                       infeasible=True, note=f"tf {tf:.2f} s")
    raise ValueError(f"unknown mission group '{group}'")


def missions(per_group: int, seed: int = 0) -> list[Mission]:
    """``per_group`` missions of every group."""
    return [mission(g, seed * 1000 + i) for g in GROUPS for i in range(per_group)]
