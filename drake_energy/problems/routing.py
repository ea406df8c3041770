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

import numpy as np

from ..errors import InputError

ROUTE_MARGIN = 0.3  # extra distance [m] the route keeps beyond the clearance
MAX_CELLS = 30_000  # grid size the route searches at most


def _margin(terms, P: np.ndarray, margin: float) -> np.ndarray:
    """The least margin [m] of points P (M, dim) to every world term, less ``margin`` for
    obstacles (>= 0: clear; the floor and the geofence get no extra margin, so the route
    may start and end on the floor)."""
    return np.min([t.margins(P).min(axis=1) - (margin if t.name == "obstacles" else 0.0)
                   for t in terms], axis=0)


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


# route()'s answers by world (its identity: frozen, and held here), ends, clearance and
# margin: one solve asks for the same route for its guess, for the rotor-limit test of that
# guess and again for each between-knot pass (the poles scene: 141 ms a search)
_ROUTES: dict = {}


def route(problem, margin: float = ROUTE_MARGIN) -> list:
    """Corners [m] of a collision-free polyline from the problem's start to its goal (none
    when the straight line is clear); InputError when no route exists on the grid."""
    key = (id(problem.world), tuple(map(float, problem.start)),
           tuple(map(float, problem.goal)), _clearance(problem), float(margin),
           problem.model.name)
    hit = _ROUTES.get(key)
    if hit is not None and hit[0] is problem.world:
        return [np.array(c) for c in hit[1]]
    corners = _search(problem, margin)
    if len(_ROUTES) >= 16:
        _ROUTES.pop(next(iter(_ROUTES)))
    _ROUTES[key] = (problem.world, [np.array(c) for c in corners])
    return corners


def _search(problem, margin: float) -> list:
    """:func:`route` without its memory: the grid search."""
    terms = world_terms(problem)
    start, goal = np.asarray(problem.start, float), np.asarray(problem.goal, float)
    if not problem.world.obstacles or segment_clear(terms, start, goal, margin):
        return []
    best, score = None, np.inf
    for i, m in enumerate((margin, margin / 3, 0.0)):  # a narrow gap needs a smaller margin
        path = _grid_path(problem, terms, start, goal, m)
        if path is not None:
            path = _shorten(terms, path, m)
            length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
            if length * (1 + 0.1 * i) < score:  # a smaller margin must save 10 % of length
                best, score = path, length * (1 + 0.1 * i)
    if best is not None:
        return best[1:-1]
    raise InputError("no collision-free route from the start to the goal keeps the "
                     f"clearance ({_clearance(problem):g} m) from the obstacles: the goal is "
                     "walled off (move an obstacle, lower --clearance or widen --geofence)")


def _clearance(problem) -> float:
    from .world import clearance_of
    return clearance_of(problem)


def _extent(problem, start, goal) -> tuple[np.ndarray, np.ndarray]:
    """The box the grid covers [m]: start, goal and every obstacle with room around it,
    inside the geofence and above the floor."""
    c = _clearance(problem) + 1.0
    pts = [start, goal]
    for o in problem.world.obstacles:
        r = _radius_of(o)
        pts += [np.asarray(o.centre) - r - c, np.asarray(o.centre) + r + c]
    lo, hi = np.min(pts, axis=0) - c, np.max(pts, axis=0) + c
    w = problem.world
    if w.geofence is not None:
        g = np.asarray(w.geofence).reshape(-1, 2)
        lo, hi = np.maximum(lo, g[:, 0]), np.minimum(hi, g[:, 1])
    if w.floor is not None:
        lo[-1] = max(lo[-1], w.floor)
    return lo, hi


def _radius_of(o) -> float:
    """A radius [m] that encloses the obstacle about its centre."""
    if hasattr(o, "size"):
        return float(np.linalg.norm(o.size) / 2)
    if hasattr(o, "zmax"):
        return float(np.hypot(o.radius, (o.zmax - o.zmin) / 2))
    return float(o.radius)


def _grid_path(problem, terms, start, goal, margin: float):
    """The shortest path (points [m]) over free grid cells, or None."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    lo, hi = _extent(problem, start, goal)
    dim = len(start)
    h = float(np.prod(hi - lo) / MAX_CELLS) ** (1.0 / dim)
    shape = tuple(int(np.ceil((hi[i] - lo[i]) / h)) + 1 for i in range(dim))
    axes = [lo[i] + h * np.arange(shape[i]) for i in range(dim)]
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    free = _margin(terms, cells, margin) >= 0.0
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
        seen = [k for k in order if segment_clear(terms, p, cells[k], margin)]
        if not seen:
            return None
        ends.append(seen[0])
    dist, pred = dijkstra(graph, directed=False, indices=ends[0], return_predecessors=True)
    if not np.isfinite(dist[ends[1]]):
        return None
    path, k = [], ends[1]
    while k != ends[0] and k >= 0:
        path.append(cells[k])
        k = pred[k]
    path.append(cells[ends[0]])
    return [start] + path[::-1] + [goal]


def _shorten(terms, path: list, margin: float) -> list:
    """Greedy string pulling: from each kept point, jump to the farthest point it sees."""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not segment_clear(terms, path[i], path[j], margin):
            j -= 1
        out.append(path[j])
        i = j
    return [np.asarray(p, float) for p in out]
