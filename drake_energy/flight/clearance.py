"""The flown path against the problem's world (floor, geofence, obstacles).

A closed loop does not fly the plan exactly (wind, model error, a start offset), so the
world the plan keeps at its knots is checked again on the flown path: for each world term
(:mod:`drake_energy.problems.world`) its least margin [m] (>= 0: kept; the obstacles' and
geofence's margins include the problem's clearance), where and when; the least distance of
the vehicle's centre to any obstacle surface [m]; and whether any term is broken by more
than :data:`WORLD_TOL_M` (the verification's clearance tolerance): such a flight failed.
"""

from __future__ import annotations

import numpy as np

from ..vehicles.params import TUBE_M
from ..problems import Problem
from ..problems.world import Obstacles, World

WORLD_TOL_M = 1e-3  # a flown path may break a world term by this much [m]
AIRBORNE_M = 0.05  # above the floor by this much [m], the vehicle has left the ground


def _on_ground(P: np.ndarray, floor: float, start, goal) -> np.ndarray:
    """Samples before the first and after the last time the path is AIRBORNE_M above the
    floor, within TUBE_M (across the ground) of where the flight takes off or lands (the
    planned start, the planned goal).  There a real vehicle rests on the ground; the
    simulation has no ground contact, so a vehicle heavier than planned sinks through it at
    take-off (scenario 1 with +10 % mass: 4.9 cm), which is not a flight through the floor.
    A path that goes down through the floor anywhere else (a flight that strayed 10 m off
    and sank 2 m) flies through it."""
    up = np.nonzero(P[:, -1] > floor + AIRBORNE_M)[0]
    first, last = (up[0], up[-1]) if len(up) else (len(P), len(P))
    index = np.arange(len(P))

    def near(point):
        return np.linalg.norm(P[:, :-1] - np.asarray(point, float)[:-1], axis=1) <= TUBE_M
    return ((index < first) & near(start)) | ((index > last) & near(goal))


def flown_clearance(problem: dict, vehicle, model, t, x, tol: float = WORLD_TOL_M) -> dict:
    """Report fields of the flown path ``x`` (N, n_x) at times ``t`` (N,) in the world of
    ``problem`` (a result's problem dict, or that problem read back; no world or an empty
    one: {}).  The floor counts
    while airborne (:func:`_on_ground`); the sink on the ground at take-off and landing is
    reported as ``flown_floor_sink_on_ground_m``.  Per term
    ``flown_<term>_min_margin_m``, ``flown_<term>_closest`` (label) and
    ``flown_<term>_closest_time_s``; with obstacles ``flown_min_clearance_m`` (distance to
    the nearest surface), ``flown_min_clearance_obstacle`` and
    ``flown_required_clearance_m``; ``flown_world_kept`` and ``flown_world_breach`` (one
    line, or None).  ``vehicle``: the planned one (its radius sets the default
    clearance)."""
    if not isinstance(problem, dict):  # read back already (a Problem or a PlanarProblem)
        planned = problem
        if planned.world.is_empty:
            return {}
    else:
        if not problem.get("world") or World.from_dict(problem["world"]).is_empty:
            return {}
        planned = Problem.from_dict(problem, vehicle=vehicle)  # the world's terms need it
    world = planned.world
    t, P = np.asarray(t, float), np.asarray(x, float)[:, list(model.position)]
    fields, breaches = {}, []
    for term in world.terms(planned):
        M = term.margins(P)
        if term.name == "floor":
            ground = _on_ground(P, world.floor, planned.start, planned.goal)
            if ground.any():
                fields["flown_floor_sink_on_ground_m"] = float(max(0.0, -M[ground].min()))
            M = np.where(ground[:, None], np.inf, M) if (~ground).any() else M
        k, j = np.unravel_index(int(np.argmin(M)), M.shape)
        least = float(M[k, j])
        fields.update({f"flown_{term.name}_min_margin_m": least,
                       f"flown_{term.name}_closest": term.labels[j],
                       f"flown_{term.name}_closest_time_s": float(t[k])})
        if isinstance(term, Obstacles):
            D = np.column_stack([o.distance(P) for o in term.obstacles])
            fields.update(flown_min_clearance_m=float(D.min()),
                          flown_min_clearance_obstacle=term.labels[int(np.argmin(D.min(axis=0)))],
                          flown_required_clearance_m=term.c)
        if least < -tol:
            kept = f" (clearance {term.c:g} m)" if hasattr(term, "c") else ""
            breaches.append(f"{term.broken[j]} by {-least:.3g} m at t = {t[k]:.2f} s{kept}")
    fields.update(flown_world_kept=not breaches,
                  flown_world_breach="the flown path is " + "; ".join(breaches)
                  if breaches else None)
    return fields


def world_lines(report: dict, world: dict | None) -> list:
    """The summary's lines of the flown path in the world (none for an empty world)."""
    world = world or {}
    parts = []
    if "flown_floor_min_margin_m" in report:
        lowest = world["floor"] + report["flown_floor_min_margin_m"]
        sink = report.get("flown_floor_sink_on_ground_m", 0.0)
        parts.append(f"floor z >= {world['floor']:g} m (lowest {lowest:.3f} m once airborne"
                     + (f"; sank {sink:.3f} m on the ground, which the simulation does not "
                        "model" if sink > WORLD_TOL_M else "") + ")")
    if "flown_geofence_min_margin_m" in report:
        spare = round(report["flown_geofence_min_margin_m"], 3) + 0.0
        parts.append(f"geofence walls kept at the clearance with {spare:.3f} m to spare")
    lines = [f"world          flown: {'; '.join(parts)}"] if parts else []
    if "flown_min_clearance_m" in report:
        n = len(world.get("obstacles") or [])
        lines.append(f"clearance      flown, {n} obstacle{'s' if n > 1 else ''}: least "
                     f"{report['flown_min_clearance_m']:.3f} m (required "
                     f"{report['flown_required_clearance_m']:.3f} m) from the "
                     f"{report['flown_min_clearance_obstacle']}")
    return lines




def tube_distance(plan: np.ndarray, flown: np.ndarray) -> np.ndarray:
    """Each flown point's distance [m] to the planned path: the polyline through ``plan``
    (M, dim) positions, densely sampled (every segment projected on exactly)."""
    a, b = plan[:-1], plan[1:]
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
    out = np.empty(len(flown))
    for k in range(0, len(flown), 256):  # (chunk x segments) at a time
        P = flown[k:k + 256, None, :]
        s = np.clip(np.einsum("kij,ij->ki", P - a, ab) / L2, 0.0, 1.0)
        out[k:k + 256] = np.linalg.norm(P - (a + s[..., None] * ab), axis=2).min(axis=1)
    return out


def flown_tube(plan: np.ndarray, t, flown: np.ndarray, radius: float = TUBE_M) -> dict:
    """Report fields of the flown positions ``flown`` (N, dim) at times ``t`` against the
    tube of ``radius`` [m] round the planned path ``plan`` (M, dim): the largest distance
    from the path (not from the plan's point at the same time: a re-planned flight may be
    early or late on the same path), when, and ``flown_tube_kept`` / ``flown_tube_breach``
    (one line, or None)."""
    d = tube_distance(np.asarray(plan, float), np.asarray(flown, float))
    k = int(np.argmax(d))
    kept = bool(d[k] <= radius)
    return dict(flown_tube_radius_m=float(radius), flown_tube_max_distance_m=float(d[k]),
                flown_tube_worst_time_s=float(np.asarray(t)[k]), flown_tube_kept=kept,
                flown_tube_breach=None if kept else (
                    f"the flown path leaves the {radius:g} m tube round the plan: "
                    f"{d[k]:.3g} m from it at t = {float(np.asarray(t)[k]):.2f} s"))
