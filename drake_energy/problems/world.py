"""The world the drone flies in: a floor, a geofence and obstacles, as problem terms.

Coordinates are the model's positions [m] (3D: x, y, z with z up; planar: x, z).  The
clearance [m] is the least distance kept between the vehicle's centre and every obstacle
surface and geofence wall (default: the vehicle's radius plus 0.1 m); the floor is
z >= floor for the centre, so a flight may take off from it and land on it.

Each part is a :class:`~drake_energy.problems.terms.Term`: smooth constraints at every knot
and collocation midpoint (the exact-Hessian backend translates them) and a check of the
exact clearance on the result's dense interpolant and its open-loop replay.  The
obstacles' shapes (:mod:`.shapes`) bring their distances and smooth constraints.
"""

from __future__ import annotations

import copy

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import InputError
from .shapes import (OVERSHOOT_M, SMOOTHING_M, Box, Cylinder, Shape, Sphere,  # noqa: F401
                     _finite, _fmt, obstacle_dict, obstacle_from_dict, shapes)
from .terms import Term

CLEARANCE_MARGIN_M = 0.1  # default clearance = vehicle radius + this [m]


@dataclass(frozen=True)
class World:
    """The floor z >= ``floor`` [m] (None: none), a ``geofence`` box (xmin, xmax, ymin, ymax,
    zmin, zmax) [m] (planar: xmin, xmax, zmin, zmax; None: none), ``obstacles`` and the
    ``clearance`` [m] kept from obstacles and geofence walls (None: the vehicle's radius +
    0.1 m).  ``World()`` is the ground at z = 0; ``World.empty()`` is empty space (the
    papers' flights)."""

    floor: float | None = 0.0
    geofence: tuple | None = None
    obstacles: tuple = field(default_factory=tuple)
    clearance: float | None = None

    def __post_init__(self):
        if self.floor is not None and not math.isfinite(self.floor):
            raise InputError(f"the floor must be a finite height [m] or 'none', got {self.floor}")
        if self.geofence is not None:
            g = _finite("the geofence", self.geofence)
            if len(g) not in (4, 6) or any(g[i] >= g[i + 1] for i in range(0, len(g), 2)):
                raise InputError("the geofence needs xmin xmax ymin ymax zmin zmax (planar: xmin "
                                 f"xmax zmin zmax) with each min < max, got {g}")
            object.__setattr__(self, "geofence", g)
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        if self.clearance is not None and not (math.isfinite(self.clearance)
                                               and self.clearance >= 0):
            raise InputError(f"the clearance must be >= 0 m, got {self.clearance}")

    @staticmethod
    def empty() -> "World":
        return World(floor=None)

    @property
    def is_empty(self) -> bool:
        return self.floor is None and self.geofence is None and not self.obstacles

    def describe(self) -> dict:
        """JSON-friendly (saved with the result, read by the replay and the figures)."""
        return dict(floor=self.floor, geofence=None if self.geofence is None
                    else list(self.geofence), clearance_m=self.clearance,
                    obstacles=[obstacle_dict(o) for o in self.obstacles])

    @staticmethod
    def from_dict(d: dict) -> "World":
        floor = d.get("floor")
        if floor is not None and (isinstance(floor, bool)
                                  or not isinstance(floor, (int, float))):
            raise InputError(f"floor must be a height [m] or null, got {floor!r}")
        return World(floor=floor, geofence=d.get("geofence"),
                     obstacles=tuple(obstacle_from_dict(o) for o in d.get("obstacles", [])),
                     clearance=d.get("clearance_m"))

    def terms(self, problem) -> list:
        """The world's terms for ``problem``, in its model's positions, keeping its
        clearance (:func:`clearance_of`)."""
        return self.terms_for(problem.model, clearance_of(problem))

    def terms_for(self, model, clearance: float) -> list:
        """The world's terms in ``model``'s positions, keeping ``clearance`` [m]."""
        out = []
        if self.floor is not None:
            out.append(Floor(model, self.floor))
        if self.geofence is not None:
            out.append(Geofence(model, self.geofence, clearance))
        if self.obstacles:
            out.append(Obstacles(model, self.obstacles, clearance))
        return out

    def clearance_for(self, vehicle) -> float:
        """The clearance [m] kept from obstacles and geofence walls: the world's, else the
        vehicle's radius + 0.1 m."""
        if self.clearance is not None:
            return float(self.clearance)
        return vehicle_radius(vehicle) + CLEARANCE_MARGIN_M

    def validate(self, problem, points: dict) -> None:
        """Refuse in one line a world that does not fit the model, and named ``points``
        [m] (start, goal, waypoints) below the floor, outside the geofence or inside an
        obstacle's clearance."""
        m = problem.model
        dim = m.dimension
        if self.geofence is not None and len(self.geofence) != 2 * dim:
            raise InputError(f"the geofence needs {2 * dim} numbers for the {m.name} model")
        for o in self.obstacles:
            if not isinstance(o, Shape):
                raise InputError(f"an obstacle must be a shape (problems.shapes.Shape), got "
                                 f"{type(o).__name__}")
            if dim not in o.dimensions:
                fit = [f"{s.name} {s.usage[dim]}" for s in shapes() if dim in s.dimensions]
                raise InputError(f"a {o.name} is for {' and '.join(map(str, o.dimensions))}D "
                                 f"worlds; the {m.name} model takes {', '.join(fit)}")
            if len(o.centre) != dim:
                raise InputError(f"obstacle {o.label()} has {len(o.centre)} coordinates; the "
                                 f"{m.name} model needs {dim}")
        c = clearance_of(problem)
        for name, p in points.items():
            P = np.asarray(p, float)[None, :]
            for term in self.terms(problem):
                margin, label = term.margin_of(P)
                if margin[0] < -1e-9:
                    kept = "" if isinstance(term, Floor) else f"; clearance {c:g} m"
                    raise InputError(f"the {name} {_fmt(p)} is {label}"
                                     f" (by {-margin[0]:.3g} m{kept})")


def vehicle_radius(vehicle) -> float:
    """The vehicle's radius [m]: its file's, else the arm plus a propeller radius."""
    r = getattr(vehicle, "radius", None)
    if r:
        return float(r)
    arm = vehicle.airframe.ell if hasattr(vehicle, "airframe") else vehicle.d
    prop = vehicle.propeller.r if getattr(vehicle, "propeller", None) else 0.0
    return float(arm + prop)


def clearance_of(problem) -> float:
    """The clearance [m] the problem keeps from obstacles and geofence walls."""
    return problem.world.clearance_for(problem.vehicle)


class _WorldTerm(Term):
    """A world term: ``margins(P)`` (M, k) [m] >= 0 where points P (M, dim) are clear, with
    a label per column; constraints from ``expressions(p)``; checks on the dense
    interpolant (decides) and the replay (reported)."""

    name = ""
    linear = False  # expressions linear in the position (placed as linear rows inside)
    labels: list

    def margins(self, P: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def expressions(self, p) -> tuple[list, list]:
        """Expressions of the position ``p`` and their lower bounds (upper: inf)."""
        raise NotImplementedError

    def margin_of(self, P) -> tuple[np.ndarray, str]:
        """The least margin of each point and what it belongs to (for messages)."""
        M = self.margins(P)
        j = int(np.argmin(M.min(axis=0)))
        return M.min(axis=1), self.broken[j]

    def add_to(self, tr) -> None:
        """``expressions`` at the "path" knots (every knot but the fixed start and an
        imposed end), in the model's positions, and at the transcription's interior points
        of every interval (none but in a re-plan's coarse mesh); kept with the
        transcription's ``world_margin`` [m] more (a re-plan's: room for the tracking)."""
        term = self.widened(tr.world_margin) if tr.world_margin else self
        dim = len(tr.model.position)
        lb = term.expressions([0.0] * dim)[1]  # the bounds do not depend on the point
        tr.subject_to(lambda p: term.expressions(p)[0], lb, grid="path",
                      states=tr.model.position, key=self.name)
        tr.subject_to(lambda p: term.expressions(p)[0], lb, grid="interior", key=self.name,
                      linear=self.linear)

    def widened(self, margin: float) -> "_WorldTerm":
        """The term kept ``margin`` [m] further: a copy with its clearance ``c`` grown by
        it (the floor moves its height instead); the checks stay the original's."""
        term = copy.copy(self)
        term.c = self.c + margin
        return term

    def _positions(self, flight, x) -> np.ndarray:
        return np.asarray(x)[:, list(flight.model.position)]

    def check(self, flight, tol) -> tuple[dict, dict]:
        dense = self.margins(self._positions(flight, flight.dense_x))
        replay = self.margins(self._positions(flight, flight.sim["x"]))
        j = int(np.argmin(dense.min(axis=0)))
        k = int(np.argmin(dense[:, j]))
        key = self.name
        fields = {f"{key}_min_margin_m": float(dense.min()),
                  f"{key}_min_margin_replay_m": float(replay.min()),
                  f"{key}_closest": self.labels[j],
                  f"{key}_closest_time_s": float(flight.dense_t[k])}
        return fields, {key: bool(dense.min() >= -tol.clearance_m)}

    def refine(self, flight, tol) -> np.ndarray:
        """Per interval, how much finer it must be (> 1: it cuts a corner; split it): the
        worst shortfall of the clearance on the interpolant over the check's tolerance,
        squared.  A cut corner's depth falls as h^2, and the refinement splits an interval
        into ratio^(1/4) pieces (the defects fall as h^4), so a deep cut is split in
        several pieces at once rather than in 2 each of several rounds."""
        n = len(flight.result.t) - 1
        M = self.margins(self._positions(flight, flight.dense_x)).min(axis=1)
        per = M[:-1].reshape(n, -1).min(axis=1)
        per = np.minimum(per, M[1:].reshape(n, -1).min(axis=1))
        return (np.maximum(-per, 0.0) / tol.clearance_m) ** 2


class Floor(_WorldTerm):
    """z >= floor for the vehicle's centre [m] (the last position coordinate is up)."""

    name = "floor"
    linear = True

    def widened(self, margin: float) -> "Floor":
        term = copy.copy(self)
        term.floor = self.floor + margin
        return term

    def __init__(self, model, floor: float):
        self.floor = float(floor)
        self.labels = [f"the floor at z = {self.floor:g} m"]
        self.broken = [f"below the floor at z = {self.floor:g} m"]

    def margins(self, P):
        return (P[:, -1] - self.floor)[:, None]

    def expressions(self, p):
        return [p[-1]], [self.floor]


class Geofence(_WorldTerm):
    """Inside the geofence box, ``clearance`` [m] from each wall."""

    name = "geofence"
    linear = True

    def __init__(self, model, box: tuple, clearance: float):
        self.box, self.c = tuple(box), float(clearance)
        axes = model.position_names
        self.labels = [f"the geofence wall {a} = {box[2 * i + s]:g} m"
                       for i, a in enumerate(axes) for s in (0, 1)]
        self.broken = [f"outside the geofence (wall {a} = {box[2 * i + s]:g} m)"
                       for i, a in enumerate(axes) for s in (0, 1)]

    def margins(self, P):
        cols = []
        for i in range(P.shape[1]):
            cols += [P[:, i] - self.box[2 * i] - self.c, self.box[2 * i + 1] - self.c - P[:, i]]
        return np.column_stack(cols)

    def expressions(self, p):
        lo = [self.box[2 * i] + self.c for i in range(len(p))]
        hi = [self.box[2 * i + 1] - self.c for i in range(len(p))]
        return [p[i] for i in range(len(p))] + [-p[i] for i in range(len(p))], lo + [
            -h for h in hi]


class Obstacles(_WorldTerm):
    """``clearance`` [m] from every obstacle's surface."""

    name = "obstacles"

    def __init__(self, model, obstacles: tuple, clearance: float):
        self.obstacles, self.c = tuple(obstacles), float(clearance)
        self.labels = [o.label() for o in obstacles]
        self.broken = [f"inside the clearance of the {o.label()}" for o in obstacles]

    def margins(self, P):
        return np.column_stack([o.distance(P) - self.c for o in self.obstacles])

    def expressions(self, p):
        return [o.constraint(p, self.c) for o in self.obstacles], [0.0] * len(self.obstacles)

    def check(self, flight, tol) -> tuple[dict, dict]:
        """Also the least distance to a surface [m] (a margin is the distance less the one
        clearance, so the nearest obstacle is the one of the least margin) and the sides."""
        fields, checks = super().check(flight, tol)
        fields.update(min_clearance_m=fields["obstacles_min_margin_m"] + self.c,
                      min_clearance_obstacle=fields["obstacles_closest"],
                      required_clearance_m=self.c,
                      min_clearance_replay_m=fields["obstacles_min_margin_replay_m"] + self.c,
                      obstacle_sides=passing_sides(self._positions(flight, flight.dense_x),
                                                   self.obstacles, flight.problem.start,
                                                   flight.problem.goal))
        return fields, checks


def passing_sides(P: np.ndarray, obstacles, start, goal) -> list:
    """Which way round each obstacle the path P (M, dim) goes, seen from the start looking
    at the goal: 'left', 'right', 'over' or 'under', by the direction from the obstacle's
    nearest surface point to the path where they are closest (a pole rooted in the floor is
    passed left or right); 'ahead' or 'behind' when that direction is mostly along the flight
    (an obstacle the flight does not reach, or leaves behind)."""
    d = np.asarray(goal, float) - np.asarray(start, float)
    d = d / max(np.linalg.norm(d), 1e-9)
    out = []
    for o in obstacles:
        k = int(np.argmin(o.distance(P)))
        sep = P[k] - o.nearest(P[k:k + 1])[0]  # from the obstacle to the path
        along = sep @ d
        across = sep - d * along
        if np.linalg.norm(across) < 0.5 * np.linalg.norm(sep):
            out.append("behind" if along > 0 else "ahead")
            continue
        if len(across) == 2:  # planar (x, z)
            out.append("over" if across[1] >= 0 else "under")
            continue
        up = np.array([0.0, 0.0, 1.0])
        left = np.cross(up, d)
        if np.linalg.norm(left) < 1e-9:
            left = np.array([0.0, 1.0, 0.0])
        left /= np.linalg.norm(left)
        a, b = across @ left, across @ up
        out.append(("left" if a > 0 else "right") if abs(a) >= abs(b) else
                   ("over" if b > 0 else "under"))
    return out
