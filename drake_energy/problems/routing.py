"""A collision-free route through the world, for the starting guess.

A straight line from start to goal through an obstacle leaves IPOPT in a bad local minimum
or stuck.  :func:`route` returns the corners of a short polyline that keeps the clearance
(and a margin) from every obstacle and geofence wall and stays above the floor: the
shortest path on a grid of free cells (26-connected in 3D, 8 in the plane; scipy's
Dijkstra), then shortened by cutting every corner the straight line between its neighbours
can skip.  The guess then flies rest to rest through the corners, timed by the flatness
guess (:func:`drake_energy.transcription.guesses.routed_guess`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..core.errors import InputError
from ..core.lru import LRU

ROUTE_MARGIN = 0.3  # extra distance [m] the route keeps beyond the clearance
MAX_CELLS = 30_000  # grid size the route searches at most


def _margin(terms, P: np.ndarray, margin: float) -> np.ndarray:
    """The least margin [m] of points P (M, dim) to every world term, less ``margin`` for
    obstacles (>= 0: clear; the floor and the geofence get no extra margin, so the route
    may start and end on the floor)."""
    return np.min([t.margins(P).min(axis=1) - (margin if t.name == "obstacles" else 0.0)
                   for t in terms], axis=0)


SIDES = ("left", "right", "over", "under")


@dataclass(frozen=True, eq=False)
class _Query:
    """What a route needs of a problem, read once at the module's doors (:func:`route`,
    :func:`route_sides`, :func:`candidate_routes`): the world, the ends [m], the clearance
    [m] and the model (the world's terms are built from them when a search needs them);
    the search below sees only this."""

    world: object
    start: np.ndarray
    goal: np.ndarray
    clearance: float
    model: object

    @classmethod
    def of(cls, problem) -> _Query:
        from .world import clearance_of
        return cls(problem.world, np.asarray(problem.start, float),
                   np.asarray(problem.goal, float), clearance_of(problem), problem.model)

    @cached_property
    def terms(self) -> list:
        return self.world.terms_for(self.model, self.clearance)

    @property
    def key(self) -> tuple:
        return (id(self.world), tuple(map(float, self.start)), tuple(map(float, self.goal)),
                self.clearance, self.model.name)


class _Sided:
    """A wall of the route's own (no term of the problem): for each forced obstacle, the
    plane through its centre across the flight (start to goal), :data:`WALL_M` thick, is
    closed everywhere but on the forced side (the direction from the obstacle's nearest
    point, across the flight: left / right / over / under as :func:`passing_sides` names
    them), so every route that crosses the plane passes that obstacle on that side."""

    name = "sides"

    def __init__(self, q: _Query, force: dict, thick: float):
        self.d = (q.goal - q.start) / max(np.linalg.norm(q.goal - q.start), 1e-9)
        self.walls = [(q.world.obstacles[j], side) for j, side in sorted(force.items())]
        self.thick = thick

    def margins(self, P: np.ndarray) -> np.ndarray:
        cols = []
        for o, side in self.walls:
            along = (P - np.asarray(o.centre, float)) @ self.d
            names = _side_names(P - o.nearest(P), self.d)
            blocked = (np.abs(along) <= self.thick / 2) & (names != side)
            cols.append(np.where(blocked, -1.0, np.inf))
        return np.column_stack(cols)


def _side_names(sep: np.ndarray, d: np.ndarray) -> np.ndarray:
    """left / right / over / under of directions ``sep`` (M, dim) across the flight ``d``
    (planar: over / under), by their largest component across it."""
    across = sep - np.outer(sep @ d, d)
    if sep.shape[1] == 2:
        return np.where(across[:, 1] >= 0, "over", "under")
    up = np.array([0.0, 0.0, 1.0])
    left = np.cross(up, d)
    left = left / np.linalg.norm(left) if np.linalg.norm(left) > 1e-9 else np.array([0, 1.0, 0])
    a, b = across @ left, across @ up
    return np.where(np.abs(a) >= np.abs(b), np.where(a > 0, "left", "right"),
                    np.where(b > 0, "over", "under"))


def _sided(q: _Query, force: dict) -> _Sided:
    return _Sided(q, force, WALL_CELLS * _cell(*_extent(q)))


WALL_CELLS = 2.5  # a forced side's wall is this many grid cells thick (none slips through)


def segment_clear(terms, a, b, margin: float, step: float = 0.05) -> bool:
    """Whether the straight segment a -> b keeps ``margin`` [m] beyond the clearance from the
    obstacles (and is inside the geofence, above the floor)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
    P = a[None, :] + np.linspace(0.0, 1.0, n)[:, None] * (b - a)[None, :]
    return bool(np.all(_margin(terms, P, margin) >= 0.0))


def world_terms(problem) -> list:
    """The problem's world terms (floor, geofence, obstacles)."""
    return problem.world.terms(problem)


# route()'s answers by world (its identity: frozen, and held in the entry, so that its id is
# not reused while the entry lives), ends, clearance and margin: one solve asks for the same
# route for its guess, for the rotor-limit test of that guess and again for each
# between-knot pass, and a search is costly in a dense scene
_ROUTES = LRU(16)


def route(problem, margin: float = ROUTE_MARGIN) -> list:
    """Corners [m] of a collision-free polyline from the problem's start to its goal (none
    when the straight line is clear); InputError when no route exists on the grid."""
    return _route(_Query.of(problem), margin)


def _route(q: _Query, margin: float) -> list:
    (_, corners), _ = _ROUTES.get((*q.key, float(margin)),
                                  lambda: (q.world, _search(q, margin)))
    return [np.array(c) for c in corners]


def _search(q: _Query, margin: float, force: dict | None = None) -> list:
    """:func:`route` without its memory: the grid search (``force``: {obstacle index:
    side}, the sides the route must pass those obstacles on; see :func:`_sided`)."""
    terms, start, goal = q.terms, q.start, q.goal
    if not q.world.obstacles or (not force and segment_clear(terms, start, goal, margin)):
        return []
    if force:
        terms = terms + [_sided(q, force)]
    best, score = None, np.inf
    for i, m in enumerate((margin, margin / 3, 0.0)):  # a narrow gap needs a smaller margin
        path = _grid_path(q, terms, m)
        if path is not None:
            path = _shorten(terms, path, m)
            length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
            if length * (1 + 0.1 * i) < score:  # a smaller margin must save 10 % of length
                best, score = path, length * (1 + 0.1 * i)
    if best is not None:
        return best[1:-1]
    raise InputError("no collision-free route from the start to the goal keeps the "
                     f"clearance ({q.clearance:g} m) from the obstacles: the goal is "
                     "walled off (move an obstacle, lower --clearance or widen --geofence)")


def _extent(q: _Query) -> tuple[np.ndarray, np.ndarray]:
    """The box the grid covers [m]: start, goal and every obstacle with room around it,
    inside the geofence and above the floor."""
    c = q.clearance + 1.0
    pts = [q.start, q.goal]
    for o in q.world.obstacles:
        r = o.enclosing_radius
        pts += [np.asarray(o.centre) - r - c, np.asarray(o.centre) + r + c]
    lo, hi = np.min(pts, axis=0) - c, np.max(pts, axis=0) + c
    w = q.world
    if w.geofence is not None:
        g = np.asarray(w.geofence).reshape(-1, 2)
        lo, hi = np.maximum(lo, g[:, 0]), np.minimum(hi, g[:, 1])
    if w.floor is not None:
        lo[-1] = max(lo[-1], w.floor)
    return lo, hi


def _cell(lo, hi) -> float:
    """The grid's cell size [m]: :data:`MAX_CELLS` cells over the box lo..hi."""
    return float(np.prod(hi - lo) / MAX_CELLS) ** (1.0 / len(lo))


# the grid's cells and their margins by world (its identity, the world held in the entry),
# ends, clearance and model: the same for every margin, forced side and candidate of one
# problem
_GRIDS = LRU(4)


def _grid(q: _Query):
    """The grid: its shape, cells (M, dim) [m], cell size [m], and each cell's least margin
    to the obstacles (their clearance kept) and to the other world terms [m]."""
    (_, grid), _ = _GRIDS.get(q.key, lambda: (q.world, _make_grid(q)))
    return grid


def _make_grid(q: _Query):
    lo, hi = _extent(q)
    dim = len(q.start)
    h = _cell(lo, hi)
    shape = tuple(int(np.ceil((hi[i] - lo[i]) / h)) + 1 for i in range(dim))
    axes = [lo[i] + h * np.arange(shape[i]) for i in range(dim)]
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    inf = np.full(len(cells), np.inf)
    world = q.terms
    obstacles = np.min([t.margins(cells).min(axis=1) for t in world if t.name == "obstacles"]
                       or [inf], axis=0)
    others = np.min([t.margins(cells).min(axis=1) for t in world if t.name != "obstacles"]
                    or [inf], axis=0)
    return shape, cells, h, obstacles, others


def _grid_path(q: _Query, terms, margin: float):
    """The shortest path (points [m]) over free grid cells, or None (``terms``: the world's
    and the forced sides' walls)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    start, goal = q.start, q.goal
    dim = len(start)
    shape, cells, h, obstacles, others = _grid(q)
    free = (obstacles - margin >= 0.0) & (others >= 0.0)
    for t in terms:
        if t.name == "sides":  # a forced side's wall (the same for every margin)
            if getattr(t, "_cells", None) is not cells:
                t._cells, t._free = cells, t.margins(cells).min(axis=1) >= 0.0
            free &= t._free
    index = np.arange(len(cells)).reshape(shape)
    rows, cols, lengths = [], [], []
    for step in itertools.product((-1, 0, 1), repeat=dim):
        if not any(step) or step < tuple([0] * dim):
            continue  # each neighbour pair once
        src = tuple(slice(max(0, -s), n - max(0, s)) for s, n in zip(step, shape))
        dst = tuple(slice(max(0, s), n + min(0, s)) for s, n in zip(step, shape))
        a, b = index[src].ravel(), index[dst].ravel()
        ok = free[a] & free[b]
        rows.append(a[ok])
        cols.append(b[ok])
        lengths.append(np.full(ok.sum(), h * np.linalg.norm(step)))
    graph = coo_matrix((np.concatenate(lengths), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(len(cells), len(cells))).tocsr()
    ends = []
    for p in (start, goal):  # the nearest free cell the point sees
        d = np.linalg.norm(cells - p, axis=1)
        order = [k for k in np.argsort(d)[:64] if free[k]]
        seen = next((k for k in order if segment_clear(terms, p, cells[k], margin)), None)
        if seen is None:
            return None
        ends.append(seen)
    dist, pred = dijkstra(graph, directed=False, indices=ends[0], return_predecessors=True)
    if not np.isfinite(dist[ends[1]]):
        return None
    path, k = [], ends[1]
    while k != ends[0] and k >= 0:
        path.append(cells[k])
        k = pred[k]
    path.append(cells[ends[0]])
    return [start] + path[::-1] + [goal]


def _shorten(terms, path: list, margin: float, step: float = 0.05) -> list:
    """Greedy string pulling: from each kept point, jump to the farthest point it sees (the
    segments from one point to all later ones checked in one pass)."""
    path = [np.asarray(p, float) for p in path]
    out, i = [path[0]], 0
    while i < len(path) - 1:
        a = path[i]
        ends = np.array(path[i + 1:])
        counts = [max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1) for b in ends]
        P = np.concatenate([a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
                            for b, n in zip(ends, counts)])
        ok = _margin(terms, P, margin) >= 0.0
        clear = [bool(np.all(chunk)) for chunk in np.split(ok, np.cumsum(counts)[:-1])]
        j = max([k for k, c in enumerate(clear) if c], default=0)  # the next point: always
        out.append(path[i + 1 + j])
        i += 1 + j
    return out

NEAR_M = 1.0  # an obstacle the route passes within this of its clearance [m] is "passed"


def route_sides(problem, corners) -> list:
    """Which way round each obstacle the polyline start -> corners -> goal goes
    (:func:`~drake_energy.problems.world.passing_sides`)."""
    return _route_sides(_Query.of(problem), corners)


def _route_sides(q: _Query, corners) -> list:
    from .world import passing_sides
    return passing_sides(_polyline(q, corners), q.world.obstacles, q.start, q.goal)


def _polyline(q: _Query, corners, step: float = 0.05) -> np.ndarray:
    """The route's points [m] every ``step`` [m] or less."""
    pts = np.array([q.start, *corners, q.goal], float)
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
        out.append(a + np.linspace(0.0, 1.0, n)[1:, None] * (b - a))
    return np.concatenate(out)


def _length(q: _Query, corners) -> float:
    pts = np.array([q.start, *corners, q.goal], float)
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def candidate_routes(problem, n: int, margin: float = ROUTE_MARGIN) -> list[dict]:
    """Up to ``n`` collision-free routes that pass the obstacles on different sides
    (distinct homotopy classes), each ``dict(corners, sides, length_m, forced)``.

    The first is :func:`route` (the shortest; ``n = 1``: only it).  The others: for each
    obstacle the shortest route passes within :data:`NEAR_M` of its clearance, and each
    other side of it (left, right, over, under; planar: over, under), the shortest grid
    route forced round that side (:class:`_Sided`), kept when it does pass there and its
    sides differ from every route kept; the shortest of them first (ties: by the sides'
    names), but a mirror image of a route before it (:func:`_mirrors`, ``mirror_of``) after
    the others, so the same world gives the same list."""
    q = _Query.of(problem)
    first = _route(q, margin)
    sides = _route_sides(q, first)
    out = [dict(corners=[list(map(float, c)) for c in first], sides=sides,
                length_m=_length(q, first), forced=None, mirror_of=None)]
    obstacles = q.world.obstacles
    if n <= 1 or not obstacles:
        return out
    P = _polyline(q, first)
    near = [j for j, o in enumerate(obstacles) if o.distance(P).min() - q.clearance <= NEAR_M]
    choices = ("over", "under") if len(q.start) == 2 else SIDES
    seen, alternatives = {tuple(sides)}, []
    for j in near:
        for side in choices:
            if side == sides[j]:
                continue
            try:
                corners = _search(q, margin, {j: side})
            except InputError:  # no route round that side (under a pole in the floor)
                continue
            got = _route_sides(q, corners)
            if got[j] != side or tuple(got) in seen:
                continue
            seen.add(tuple(got))
            alternatives.append(dict(corners=[list(map(float, c)) for c in corners],
                                     sides=got, length_m=_length(q, corners),
                                     forced=f"{side} of obstacle {j + 1}"))
    kept = [out[0]]
    for a in sorted(alternatives, key=lambda a: (round(a["length_m"], 9), " ".join(a["sides"]))):
        a["mirror_of"] = next((k + 1 for k, b in enumerate(kept)
                               if _mirrors(q, a["corners"], b["corners"])), None)
        kept.append(a)
    rest = sorted(kept[1:], key=lambda a: a["mirror_of"] is not None)  # stable: by length
    return out + rest[:n - 1]


def _mirrors(q: _Query, a, b) -> bool:
    """Whether route ``a`` is route ``b`` reflected in the vertical plane through the start
    and the goal (to within two grid cells): in a world symmetric about that plane the two
    cost the same but for the rotors' spins (the poles: 0.09 %), so a mirror is solved
    last.  Planar routes have no mirror."""
    if len(q.start) != 3:
        return False
    s, g = q.start, q.goal
    d = (g - s) / max(np.linalg.norm(g - s), 1e-9)
    left = np.cross([0.0, 0.0, 1.0], d)
    if np.linalg.norm(left) < 1e-9:
        return False
    left /= np.linalg.norm(left)
    A, B = _polyline(q, a), _polyline(q, b)
    A = A - 2 * np.outer((A - s) @ left, left)
    tol = 2 * _cell(*_extent(q))

    def one_way(P, Q):
        return max(np.linalg.norm(Q - p, axis=1).min() for p in P[::4])
    return max(one_way(A, B), one_way(B, A)) <= tol


def describe_sides(sides) -> str:
    """'left of 1, 2; right of 3; over 4' for a list of sides (obstacles numbered from 1);
    the obstacles the route does not pass (ahead, behind) are left out."""
    parts = []
    for side in SIDES:
        idx = [str(i + 1) for i, s in enumerate(sides) if s == side]
        if idx:
            parts.append(f"{side}{' of' if side in ('left', 'right') else ''} "
                         f"{', '.join(idx)}")
    return "; ".join(parts) or "clear of all"
