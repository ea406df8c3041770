"""Obstacle shapes: each brings its exact distance, its smooth constraint, its drawing data
and its serialisation; the world (:mod:`.world`) and everything after it ask the shape.

A shape is a frozen dataclass subclassing :class:`Shape` (defined anywhere: it registers
itself by its import path and its :attr:`Shape.name`, :mod:`drake_energy.core.registry`)
with ``centre``, ``distance``, ``nearest``, ``constraint``, ``label`` and its surface for the
figures and the replay (``mesh``; a planar shape its ``outline``); ``from_numbers`` reads
``--obstacle NAME NUMBERS`` and ``from_table`` a scene file's ``[[NAME]]`` table.

Boxes and cylinders are constrained by a smooth approximation of their exact distance
outside (:func:`_outside_distance`: the norm of the smoothed positive parts of the face
excesses, which never falls below the exact distance), less a stated offset that makes it
conservative, plus a smooth negative term that gives it a gradient inside: a constraint
kept is a clearance kept, and where it is active the exact distance exceeds the clearance
by at most :data:`OVERSHOOT_M` (for clearances of 0.05 m and more; tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError
from ..core.registry import build, find, register, registered, to_data

PLANAR_DEPTH_M = 0.3  # [m] how thick a planar shape is drawn across the plane (replay)


class Shape:
    """An obstacle's shape (subclasses are frozen dataclasses of their own numbers [m]).

    Each answers, in the model's positions P (M, dim) [m]: ``distance(P)`` (signed, negative
    inside), ``nearest(P)`` (the surface points nearest to points outside),
    ``constraint(p, c)`` (a smooth expression of a position >= 0 where it keeps clearance
    ``c``: it never promises a clearance the exact distance does not keep), ``label()``,
    and for drawing ``mesh()`` (3D: its surface as triangles) or ``outline()`` (a planar
    shape: its boundary in its plane).  ``dimensions`` says which models it fits."""

    name = ""  # its word: --obstacle NAME, a scene file's [[NAME]], the "kind" of old files
    dimensions = (2, 3)  # the position dimensions it is defined in (3D, planar)
    usage: dict = {}  # dimension -> the numbers --obstacle NAME takes ("X Y Z R")
    table_keys: tuple = ()  # the keys of its scene-file table

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        register(cls, cls.name)

    @property
    def dimension(self) -> int:
        return len(self.centre)

    def describe(self) -> dict:
        """Its type key and its fields (JSON data; :func:`obstacle_from_dict` inverts it)."""
        return to_data(self)

    @classmethod
    def from_numbers(cls, v: list, dim: int) -> "Shape":
        """The shape ``--obstacle NAME`` ``v`` asks for in a ``dim``-dimensional world (the
        count of ``v`` is checked against :attr:`usage` first)."""
        return cls(*v)

    @classmethod
    def from_table(cls, number, vector) -> "Shape":
        """The shape of a scene file's 3D table, read by ``number(key, unit="m", low=None,
        default=None)`` and ``vector(key, n)`` [m] (each an InputError naming the file, the
        table and the key)."""
        raise NotImplementedError

    def moved(self, centre: tuple) -> "Shape":
        """The same shape with its centre at ``centre`` [m]."""
        raise NotImplementedError

    @property
    def extent(self) -> float:
        """A size [m] to scale it by (a radius; half a box's largest side)."""
        raise NotImplementedError

    def scaled(self, extent: float) -> "Shape":
        """The same shape scaled to the :attr:`extent` ``extent`` [m] about its centre."""
        raise NotImplementedError

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """Its surface as triangles: vertices (n, 3) [m] in the world (a planar shape's
        (x, z) at y = 0, drawn :data:`PLANAR_DEPTH_M` thick) and faces (m, 3) (indices)."""
        if self.dimension == 2:
            return _extruded(self.outline())
        raise NotImplementedError

    def outline(self, axes=(0, 1)) -> np.ndarray:
        """Its boundary (K, 2) [m] in the plane of two position ``axes`` (a 3D shape: the
        convex hull of its surface seen along the third axis, (0, 1) the top view; a planar
        shape: its own outline in (x, z))."""
        V, _ = self.mesh()
        return _convex_hull(V[:, list(axes)])

    @property
    def enclosing_radius(self) -> float:
        """A radius [m] about its centre that encloses it (its surface's farthest vertex:
        exact for a polytope and for a surface whose vertices lie on it)."""
        P = self.outline() if self.dimension == 2 else self.mesh()[0]
        return float(np.max(np.linalg.norm(P - np.asarray(self.centre, float), axis=1)))

    def drake_geometry(self):
        """A ``pydrake.geometry`` shape and its pose (a ``RigidTransform``) to draw it with,
        or None: the replay draws :meth:`mesh`."""
        return None


def shapes() -> list:
    """The registered obstacle shapes (the package's first), each with its :attr:`name`."""
    return [s for s in registered(Shape) if s.name]


def obstacle_dict(o) -> dict:
    """An obstacle as JSON data: its type key and its fields."""
    return o.describe()


def obstacle_from_dict(d: dict):
    """The obstacle :func:`obstacle_dict` wrote: its class by its type key (import path),
    or by the "kind" of files written before (its :attr:`Shape.name`)."""
    if not isinstance(d, dict):
        raise InputError(f"an obstacle must be a table, got {d!r}"[:200])
    cls = find(d.get("type", d.get("kind")), Shape, "obstacle kind")
    return build(cls, {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()},
                 "obstacle", skip=("type", "kind"))


def _convex_hull(P: np.ndarray) -> np.ndarray:
    """The convex hull (K, 2) of points P (M, 2), anticlockwise (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, np.round(P, 12))))
    if len(pts) < 3:
        return np.asarray(pts, float)

    def half(points):
        out = []
        for p in points:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.asarray(half(pts) + half(pts[::-1]), float)


def _extruded(outline: np.ndarray, depth: float = PLANAR_DEPTH_M):
    """A planar outline (K, 2) in (x, z) as a prism across y (vertices, faces)."""
    K = len(outline)
    V = np.vstack([np.column_stack([outline[:, 0], np.full(K, y), outline[:, 1]])
                   for y in (-depth / 2, depth / 2)])
    sides = [f for k in range(K) for f in ((k, (k + 1) % K, K + k),
                                           ((k + 1) % K, K + (k + 1) % K, K + k))]
    caps = [f for k in range(1, K - 1) for f in ((0, k + 1, k), (K, K + k, K + k + 1))]
    return V, np.asarray(sides + caps, int)


def _revolved(profile: np.ndarray, centre, segments: int = 24):
    """A surface of revolution about the vertical through ``centre``: ``profile`` (L, 2) of
    (radius, z offset) from bottom to top (vertices, faces)."""
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    V = np.vstack([np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a),
                                    np.full(segments, centre[2] + z)]) for r, z in profile])
    F = [f for i in range(len(profile) - 1) for k in range(segments)
         for f in ((i * segments + k, i * segments + (k + 1) % segments,
                    (i + 1) * segments + k),
                   (i * segments + (k + 1) % segments, (i + 1) * segments + (k + 1) % segments,
                    (i + 1) * segments + k))]
    return V, np.asarray(F, int)


SMOOTHING_M = 0.02  # [m] of the smoothed |.| and max of the inside term (boxes, cylinders)
OVERSHOOT_M = 1.5e-3  # [m] the box and cylinder constraints' offset: their promise above c


def _finite(label: str, values, n: int | None = None) -> tuple:
    values = tuple(float(v) for v in values)
    if (n is not None and len(values) != n) or not all(math.isfinite(v) for v in values):
        how_many = "" if n is None else f"{n} "
        raise InputError(f"{label} needs {how_many}finite numbers, got "
                         + " ".join(f"{v:g}" for v in values))
    return values


@dataclass(frozen=True)
class Sphere(Shape):
    """A ball (planar model: a disc) at ``centre`` [m] with ``radius`` [m]."""

    centre: tuple
    radius: float
    name = "sphere"
    usage = {3: "X Y Z R", 2: "X Z R"}
    table_keys = ("centre", "radius")

    def __post_init__(self):
        object.__setattr__(self, "centre", _finite("a sphere's centre", self.centre))
        if not self.radius > 0:
            raise InputError(f"a sphere's radius must be > 0 m, got {self.radius}")

    def distance(self, P: np.ndarray) -> np.ndarray:
        """Signed distance [m] of points P (M, dim) to the surface (negative inside)."""
        return np.linalg.norm(P - np.asarray(self.centre), axis=1) - self.radius

    def nearest(self, P: np.ndarray) -> np.ndarray:
        """The points of the surface nearest to points P (M, dim) outside it [m]."""
        c = np.asarray(self.centre, float)
        v = P - c
        n = np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-12)
        return c + self.radius * v / n

    def constraint(self, p, c: float):
        """An expression >= 0 where point ``p`` keeps clearance ``c`` (smooth)."""
        d = [p[i] - self.centre[i] for i in range(len(p))]
        return sum(x * x for x in d) - (self.radius + c) ** 2

    def label(self) -> str:
        return f"sphere at {_fmt(self.centre)} r {_mm(self.radius)}"

    @classmethod
    def from_numbers(cls, v, dim):
        return cls(tuple(v[:dim]), v[dim])

    @classmethod
    def from_table(cls, number, vector):
        return cls(vector("centre", 3), number("radius", low=0))

    def moved(self, centre):
        return Sphere(tuple(centre), self.radius)

    @property
    def extent(self) -> float:
        return float(self.radius)

    @property
    def enclosing_radius(self) -> float:
        return float(self.radius)

    def scaled(self, extent):
        return Sphere(self.centre, extent)

    def mesh(self):
        if self.dimension == 2:
            return super().mesh()
        v = np.linspace(0, np.pi, 13)
        return _revolved(np.column_stack([self.radius * np.sin(v), -self.radius * np.cos(v)]),
                         self.centre)

    def outline(self, axes=(0, 1)):
        a = np.linspace(0, 2 * np.pi, 48, endpoint=False)
        c = np.asarray(self.centre)[list(axes) if self.dimension == 3 else [0, 1]]
        return c + self.radius * np.column_stack([np.cos(a), np.sin(a)])

    def drake_geometry(self):
        from pydrake.geometry import Cylinder as DrakeCylinder
        from pydrake.geometry import Sphere as DrakeSphere
        from pydrake.math import RigidTransform, RotationMatrix
        if self.dimension == 2:  # a disc of the plane (x, z): a short cylinder across y
            return (DrakeCylinder(self.radius, PLANAR_DEPTH_M), RigidTransform(
                RotationMatrix.MakeXRotation(np.pi / 2), _in_world(self.centre)))
        return DrakeSphere(self.radius), RigidTransform(_in_world(self.centre))


@dataclass(frozen=True)
class Box(Shape):
    """A box centred at ``centre`` [m] with full side lengths ``size`` [m], turned by
    ``yaw`` [rad] about z (3D); the planar model's box is (x, z) with no yaw."""

    centre: tuple
    size: tuple
    yaw: float = 0.0
    name = "box"
    usage = {3: "CX CY CZ SX SY SZ [YAW]", 2: "CX CZ SX SZ"}
    table_keys = ("centre", "size", "yaw")

    def __post_init__(self):
        object.__setattr__(self, "centre", _finite("a box's centre", self.centre))
        object.__setattr__(self, "size", _finite("a box's size", self.size,
                                                 len(self.centre)))
        if not all(s > 0 for s in self.size):
            raise InputError(f"a box's sides must be > 0 m, got {self.size}")
        if not math.isfinite(self.yaw):
            raise InputError(f"a box's yaw must be a finite angle [rad], got {self.yaw}")
        if len(self.centre) == 2 and self.yaw:
            raise InputError("a planar box has no yaw")

    def _local(self, P: np.ndarray) -> np.ndarray:
        Q = np.asarray(P, float) - np.asarray(self.centre)
        if len(self.centre) == 3 and self.yaw:
            Q = np.column_stack([*_turn(Q[:, 0], Q[:, 1], -self.yaw), Q[:, 2]])
        return Q

    def nearest(self, P: np.ndarray) -> np.ndarray:
        """The points of the box nearest to points P (M, dim) outside it [m]."""
        half = np.asarray(self.size) / 2
        q = np.clip(self._local(P), -half, half)
        if len(self.centre) == 3 and self.yaw:
            q = np.column_stack([*_turn(q[:, 0], q[:, 1], self.yaw), q[:, 2]])
        return q + np.asarray(self.centre)

    def distance(self, P: np.ndarray) -> np.ndarray:
        excess = np.abs(self._local(P)) - np.asarray(self.size) / 2
        outside = np.linalg.norm(np.maximum(excess, 0.0), axis=1)
        return np.where(np.all(excess <= 0, axis=1), excess.max(axis=1), outside)

    def constraint(self, p, c: float):
        """An expression >= 0 where point ``p`` keeps clearance ``c``: the smoothed exact
        distance (:func:`_outside_distance` over the 2n faces' excesses) less
        ``c + delta``, plus the inside term (smooth, < 0; the largest face excess inside)."""
        q = [p[i] - self.centre[i] for i in range(len(p))]
        if len(q) == 3 and self.yaw:
            q = [*_turn(q[0], q[1], -self.yaw), q[2]]
        n = len(q)
        eps, delta = _sharpness(c, 2 * n)
        excess = [e for qi, s in zip(q, self.size) for e in (qi - s / 2, -qi - s / 2)]
        deepest = _smooth_abs(q[0]) - self.size[0] / 2
        for qi, s in zip(q[1:], self.size[1:]):
            deepest = _smooth_max(deepest, _smooth_abs(qi) - s / 2)
        return (_outside_distance(excess, eps) + _smooth_neg(deepest, eps) - c - delta)

    def label(self) -> str:
        yaw = f" yaw {_mm(self.yaw)}" if self.yaw else ""
        return f"box at {_fmt(self.centre)} size {_fmt(self.size)}{yaw}"

    @classmethod
    def from_numbers(cls, v, dim):
        return cls(tuple(v[:dim]), tuple(v[dim:2 * dim]), v[2 * dim] if len(v) > 2 * dim
                   else 0.0)

    @classmethod
    def from_table(cls, number, vector):
        return cls(vector("centre", 3), vector("size", 3),
                   number("yaw", unit="rad", default=0.0))

    def moved(self, centre):
        return Box(tuple(centre), self.size, self.yaw)

    @property
    def extent(self) -> float:
        return float(max(self.size) / 2)

    @property
    def enclosing_radius(self) -> float:
        return float(np.linalg.norm(self.size) / 2)

    def scaled(self, extent):
        k = extent / self.extent
        return Box(self.centre, tuple(k * s for s in self.size), self.yaw)

    def _corners(self) -> np.ndarray:
        """The corners (2^dim, dim) [m]; a 3D box's bottom four, then its top four."""
        half = np.asarray(self.size) / 2
        if self.dimension == 2:
            return self.centre + np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        xy = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half[:2]
        xy = np.column_stack(_turn(xy[:, 0], xy[:, 1], self.yaw)) + self.centre[:2]
        return np.vstack([np.column_stack([xy, np.full(4, self.centre[2] + dz)])
                          for dz in (-half[2], half[2])])

    def mesh(self):
        if self.dimension == 2:
            return super().mesh()
        quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                 [3, 0, 4, 7]]
        return self._corners(), np.asarray([t for a, b, c, d in quads
                                            for t in ((a, b, c), (a, c, d))], int)

    def outline(self, axes=(0, 1)):
        return self._corners() if self.dimension == 2 else super().outline(axes)

    def drake_geometry(self):
        from pydrake.geometry import Box as DrakeBox
        from pydrake.math import RigidTransform, RotationMatrix
        size = self.size if self.dimension == 3 else (self.size[0], PLANAR_DEPTH_M,
                                                      self.size[1])
        return DrakeBox(*size), RigidTransform(RotationMatrix.MakeZRotation(self.yaw),
                                               _in_world(self.centre))


@dataclass(frozen=True)
class Cylinder(Shape):
    """A vertical cylinder (a pole, a tree, a mast) about (x, y) [m] with ``radius`` [m] from
    ``zmin`` to ``zmax`` [m] (3D only)."""

    x: float
    y: float
    radius: float
    zmin: float
    zmax: float
    name = "cylinder"
    dimensions = (3,)
    usage = {3: "X Y R ZMIN ZMAX"}
    table_keys = ("x", "y", "radius", "zmin", "zmax")

    def __post_init__(self):
        _finite("a cylinder", (self.x, self.y, self.radius, self.zmin, self.zmax))
        if not self.radius > 0 or not self.zmax > self.zmin:
            raise InputError("a cylinder needs radius > 0 and zmax > zmin, got "
                             f"r {self.radius}, z {self.zmin}..{self.zmax}")

    @property
    def centre(self) -> tuple:
        return (self.x, self.y, (self.zmin + self.zmax) / 2)

    def nearest(self, P: np.ndarray) -> np.ndarray:
        """The points of the cylinder nearest to points P (M, 3) outside it [m]."""
        v = P[:, :2] - [self.x, self.y]
        rho = np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-12)
        xy = np.where(rho > self.radius, [self.x, self.y] + self.radius * v / rho, P[:, :2])
        return np.column_stack([xy, np.clip(P[:, 2], self.zmin, self.zmax)])

    def distance(self, P: np.ndarray) -> np.ndarray:
        radial = np.hypot(P[:, 0] - self.x, P[:, 1] - self.y) - self.radius
        axial = np.abs(P[:, 2] - self.centre[2]) - (self.zmax - self.zmin) / 2
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return np.where((radial <= 0) & (axial <= 0), np.maximum(radial, axial), outside)

    def constraint(self, p, c: float):
        """As the box's (:meth:`Box.constraint`) over the radial excess and the two caps'
        (the radius smoothed on the axis by ``eta``, which overstates it by at most
        eta^2 / r where it counts, rho >= r / 2: ``delta`` grows by 1.5 times that, an
        eighth of :data:`OVERSHOOT_M`)."""
        eps, delta = _sharpness(c, 3)
        eta = min(eps, self.radius / 4, math.sqrt(self.radius * OVERSHOOT_M / 12))
        dx, dy = p[0] - self.x, p[1] - self.y
        rho = (dx * dx + dy * dy + eta**2) ** 0.5
        delta += 3 * eta**2 / (2 * self.radius)
        excess = [rho - self.radius, p[2] - self.zmax, self.zmin - p[2]]
        axial = _smooth_abs(p[2] - self.centre[2]) - (self.zmax - self.zmin) / 2
        inside = _smooth_max((dx * dx + dy * dy + SMOOTHING_M**2) ** 0.5 - SMOOTHING_M
                             - self.radius, axial)
        return _outside_distance(excess, eps) + _smooth_neg(inside, eps) - c - delta

    def label(self) -> str:
        return (f"cylinder at ({_mm(self.x)}, {_mm(self.y)}) r {_mm(self.radius)} z "
                f"{_mm(self.zmin)}..{_mm(self.zmax)}")

    @classmethod
    def from_table(cls, number, vector):
        return cls(*(number(k) for k in cls.table_keys))

    def moved(self, centre):
        h = self.zmax - self.zmin
        return Cylinder(centre[0], centre[1], self.radius, centre[2] - h / 2, centre[2] + h / 2)

    @property
    def extent(self) -> float:
        return float(self.radius)

    @property
    def enclosing_radius(self) -> float:
        return float(np.hypot(self.radius, (self.zmax - self.zmin) / 2))

    def scaled(self, extent):
        return Cylinder(self.x, self.y, extent, self.zmin, self.zmax)

    def mesh(self):
        r, h = self.radius, (self.zmax - self.zmin) / 2
        return _revolved(np.array([[0.0, -h], [r, -h], [r, h], [0.0, h]]), self.centre)

    def drake_geometry(self):
        from pydrake.geometry import Cylinder as DrakeCylinder
        from pydrake.math import RigidTransform
        return (DrakeCylinder(self.radius, self.zmax - self.zmin),
                RigidTransform(list(self.centre)))


def _turn(x, y, angle: float) -> tuple:
    """(x, y) turned by ``angle`` [rad] about z (arrays or Expressions)."""
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


def _sharpness(c: float, faces: int) -> tuple[float, float]:
    """The smoothing ``eps`` [m] of the positive parts and the offset ``delta`` [m] for a
    clearance ``c`` [m] and ``faces`` excesses.  Each smoothed positive part exceeds the
    exact one by r <= min(eps / 2, eps^2 / (4 |e|)), so its square by r (2 max(e, 0) + r)
    <= 3 eps^2 / 4, and the smoothed distance D exceeds the exact d by at most
    (D^2 - d^2) / (D + d) <= 3 faces eps^2 / (4 (c + delta)) wherever D >= c + delta
    (also by at most sqrt(faces) eps / 2 anywhere).  So D >= c + delta keeps d >= c once
    delta >= min(3 faces eps^2 / (4 c), sqrt(faces) eps / 2); eps is the largest that
    makes that delta :data:`OVERSHOOT_M`."""
    delta = OVERSHOOT_M
    eps = max(math.sqrt(4 * c * delta / (3 * faces)), 2 * delta / math.sqrt(faces))
    return eps, delta


def _outside_distance(excess: list, eps: float):
    """sqrt(sum pos(e)^2) with pos(e) = (e + sqrt(e^2 + eps^2)) / 2 > max(e, 0): the exact
    distance outside a convex shape when ``excess`` are its faces' (at most one of each
    opposite pair positive), smooth, never below it."""
    total = 0.0
    for e in excess:
        pos = (e + (e * e + eps**2) ** 0.5) / 2
        total = total + pos * pos
    return total ** 0.5


def _smooth_neg(x, eps: float):
    """(x - sqrt(x^2 + eps^2)) / 2 < min(x, 0): ~x deep inside (the constraint's gradient
    there), above -eps^2 / (4 x) outside (x > 0)."""
    return (x - (x * x + eps**2) ** 0.5) / 2


def _smooth_abs(x):
    """sqrt(x^2 + e^2) - e <= |x| (e = SMOOTHING_M)."""
    return (x * x + SMOOTHING_M**2) ** 0.5 - SMOOTHING_M


def _smooth_max(a, b):
    """(a + b + sqrt((a - b)^2 + e^2)) / 2, within e / 2 above max(a, b)."""
    return (a + b + ((a - b) * (a - b) + SMOOTHING_M**2) ** 0.5) / 2


def _mm(c: float) -> str:
    """A length [m] (or an angle [rad]) in a label: to the millimetre (a slider's or a
    fit's 2.345678 reads 2.346), no trailing zeros, no "-0"."""
    return f"{round(float(c), 3) + 0.0:g}"


def _fmt(v) -> str:
    return "(" + ", ".join(_mm(c) for c in v) + ")"


def _in_world(c) -> list:
    """A position [m] in the world's (x, y, z): a planar (x, z) at y = 0."""
    return [c[0], 0.0, c[1]] if len(c) == 2 else list(c)
