"""Initial guesses for the benchmark's RK4 program (:mod:`.rk4`): the package's default
and the benchmark's own noisy ones (its ``calc_initial_guess`` in
``scripts/optimization/opt_utils.py``, restated: Rehberg et al. 2023, arXiv 2304.14062)."""

from __future__ import annotations

import numpy as np

from ..models.quaternion import from_euler
from ..problems.benchmark import POSITION, QUATERNION, STATE_NAMES, BenchmarkProblem

_P, _Q, _W = slice(0, 3), slice(6, 10), slice(10, 13)


def slerp(q0, q1, s):
    """Spherical interpolation from ``q0`` to ``q1`` (raw signs kept: the arc from q0 to
    q1 itself, even where -q1 is nearer), ``s`` in [0, 1]."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    d = float(np.clip(q0 @ q1, -1.0, 1.0))
    th = np.arccos(d)
    s = np.asarray(s, float)[..., None]
    if th < 1e-9:
        return np.broadcast_to(q0, s.shape[:-1] + (4,)).copy()
    return (np.sin((1 - s) * th) * q0 + np.sin(s * th) * q1) / np.sin(th)


def _vias(problem: BenchmarkProblem, states: tuple):
    """The steps and values of the vias that fix exactly ``states``, with start and goal."""
    sl = _P if states == POSITION else _Q
    ks, vs = [0], [np.asarray(problem.x0)[sl]]
    for v in sorted(problem.vias, key=lambda v: v.knot):
        if tuple(v.states) == states:
            ks.append(v.knot)
            vs.append(np.asarray(v.values))
    return ks + [problem.steps - 1], vs + [np.asarray(problem.xf)[sl]]


def body_rates(q: np.ndarray, dt: float) -> np.ndarray:
    """The body rates [rad/s] that turn the attitudes ``q`` (steps, 4; w, x, y, z) along
    their path: w = 2 vec(q* (x) dq/dt), dq/dt by central differences (one-sided at the
    ends), the inverse of the benchmark's qdot = q (x) (0, w) / 2."""
    q = np.asarray(q, float)
    dq = np.gradient(q, dt, axis=0)
    return np.array([2 * qmul(qk * [1, -1, -1, -1], dk)[1:] for qk, dk in zip(q, dq)])


def default_guess(problem: BenchmarkProblem, perturb: bool = True):
    """The package's guess: positions piecewise linear (in step) through the position vias,
    velocities their central differences, attitudes slerped through the quaternion vias
    (raw signs), every rotor at hover; plus, for a via attitude more than 90 degrees from
    its neighbours, a small deterministic perturbation of the attitudes (seed 0, 0.01 of
    the benchmark's ranges) that breaks the yaw symmetry IPOPT otherwise spends ~2000
    iterations on (not with ``perturb`` False); the interior body rates are those of the
    attitude path itself (:func:`body_rates`: zero where the attitude does not turn), so
    the guess's kinematics agree with its attitudes."""
    N, dt = problem.steps, problem.dt
    k = np.arange(N)
    x = np.zeros((N, len(STATE_NAMES)))
    ks, vs = _vias(problem, POSITION)
    for i in range(3):
        x[:, i] = np.interp(k, ks, [v[i] for v in vs])
    x[1:-1, 3:6] = (x[2:, :3] - x[:-2, :3]) / (2 * dt)
    ks, vs = _vias(problem, QUATERNION)
    for a, b, qa, qb in zip(ks[:-1], ks[1:], vs[:-1], vs[1:]):
        x[a:b + 1, _Q] = slerp(qa, qb, (k[a:b + 1] - a) / (b - a))
    turns = any(abs(float(qa @ qb)) < np.sqrt(0.5) for qa, qb in zip(vs[:-1], vs[1:]))
    if turns and perturb:
        rng = np.random.default_rng(0)
        x[1:-1, _Q] += 0.01 * rng.standard_normal((N - 2, 4))
        x[1:-1, _Q] /= np.linalg.norm(x[1:-1, _Q], axis=1, keepdims=True)
    x[1:-1, _W] = body_rates(x[:, _Q], dt)[1:-1]
    x[0], x[-1] = problem.x0, problem.xf
    u = np.full((N - 1, 4), problem.vehicle.f_hover)
    return x, u


def qmul(a, b) -> np.ndarray:
    """The Hamilton product a b of quaternions (w, x, y, z)."""
    a1, b1, c1, d1 = a
    a2, b2, c2, d2 = b
    return np.array([a1 * a2 - b1 * b2 - c1 * c2 - d1 * d2, a1 * b2 + b1 * a2 + c1 * d2 - d1 * c2,
                     a1 * c2 - b1 * d2 + c1 * a2 + d1 * b2, a1 * d2 + b1 * c2 - c1 * b2 + d1 * a2])


def _turn(axis, angle) -> np.ndarray:
    """The quaternion of a rotation by ``angle`` [rad] about the unit ``axis``."""
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * np.asarray(axis, float)])


def _ramp(k, a, b) -> np.ndarray:
    """0 before step ``a``, 1 after ``b``, a half cosine between (rate zero at both ends)."""
    s = np.clip((np.asarray(k, float) - a) / max(b - a, 1e-12), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * s)


# The flip's half-durations [steps] the default starts use: one, 15 (the flip over 30 of
# the 99 steps).  Which local optimum IPOPT reaches is erratic in it (docs/how-to/
# benchmark.md: with the path's body rates in the guess, 7 of w = 5..20 reach the CasADi
# reference's cost or below, w = 15 among them), so it is a measured choice, not a rule.
FLIP_HALF_STEPS = (15,)


def flip_guesses(problem: BenchmarkProblem, half_steps=FLIP_HALF_STEPS) -> list:
    """Structured guesses for a flip: an attitude via a half turn about a horizontal axis
    from the attitude before it, with the same raw attitude after it (the benchmark's flip:
    1 -> +(0, 1, 0, 0) -> 1).  A flip that goes on through its via ends at -q (a full turn
    is -1 in quaternions), and the goal's raw sign forbids it; so each guess adds the other
    full turn as a yaw, half before the flip and half after: q_k = F(theta_k) Z(psi_k) q_a,
    F a turn about the horizontal axis h with F(pi) Z(pi) q_a = the via, theta 0 -> 2 pi
    over the steps v -/+ w, psi 0 -> pi before, pi -> 2 pi after, each a half cosine.  One
    guess per half-width w in ``half_steps`` (steps, at most the steps on either side of
    the via; default :data:`FLIP_HALF_STEPS`): the flip has many local optima within 0.2 %
    of each other, and which one IPOPT reaches from a guess is erratic in w
    (docs/how-to/benchmark.md).  Positions, velocities and forces as :func:`default_guess`,
    the body rates those of the attitude path (:func:`body_rates`).  [] for any other
    problem."""
    ks, vs = _vias(problem, QUATERNION)
    if len(ks) != 3:
        return []
    (a, v, b), (qa, qv, qb) = ks, [np.asarray(q, float) for q in vs]
    r = qmul(qv, qa * [1, -1, -1, -1])  # the world-frame turn from q_a to the via
    if not (np.allclose(qa, qb, atol=1e-9) and abs(r[0]) < 1e-9 and abs(r[3]) < 1e-9):
        return []
    h = qmul(r, [0.0, 0.0, 0.0, -1.0])[1:]  # F(pi) = r Z(pi)^-1, a half turn about h
    base, u = default_guess(problem, perturb=False)
    k = np.arange(problem.steps)
    out = []
    for w in sorted({min(n, v - a - 1, b - v - 1) for n in half_steps}):
        theta = 2 * np.pi * _ramp(k, v - w, v + w)
        psi = np.pi * (_ramp(k, a, v - w) + _ramp(k, v + w, b))
        x = base.copy()
        x[:, _Q] = [qmul(_turn(h, th), qmul(_turn((0, 0, 1), ps), qa))
                    for th, ps in zip(theta, psi)]
        x[1:-1, _W] = body_rates(x[:, _Q], problem.dt)[1:-1]
        x[0], x[-1] = problem.x0, problem.xf
        out.append((f"flip over steps {v - w}..{v + w}", (x, u.copy())))
    return out


def default_guesses(problem: BenchmarkProblem) -> list:
    """The package's starts for ``problem``, (name, (x, u)) each: :func:`flip_guesses` for
    a flip (one start: :data:`FLIP_HALF_STEPS`), else the one :func:`default_guess`."""
    return flip_guesses(problem) or [("default", default_guess(problem))]


def benchmark_guess(problem: BenchmarkProblem, rng: np.random.Generator, noise=None):
    """One of the benchmark's own noisy guesses (``calc_initial_guess``, restated).

    Type 1 (``problem.guess_type``): every state at the start position, identity attitude;
    type 2: positions piecewise linear through the position vias and attitudes slerped
    through the quaternion vias, each segment ``linspace(a, b, n)`` with both ends (a via
    appears at two steps).  Rates and velocities zero, rotors at hover.  Noise factor s
    (``problem.noise``): interior positions and velocities N(0, s range) (ranges (5, 5, 3)
    m and 6 m/s), interior attitudes plus the quaternion of N(0, 2 pi s) Euler angles
    (added, then normalised), interior body rates N(0, 49 s), every action N(0, f_max s).
    """
    s = problem.noise if noise is None else noise
    v = problem.vehicle
    N = problem.steps
    x = np.zeros((N, len(STATE_NAMES)))
    x[:, 6] = 1.0
    if problem.guess_type == 1:
        x[:, :3] = np.asarray(problem.x0)[:3]
    else:
        for states, sl in ((POSITION, _P), (QUATERNION, _Q)):
            ks, vs = _vias(problem, states)
            ks[-1] = N  # the timing knots [0, vias..., N]: N rows in all
            rows = []
            for a, b, qa, qb in zip(ks[:-1], ks[1:], vs[:-1], vs[1:]):
                c = np.linspace(0.0, 1.0, b - a)
                rows.append(slerp(qa, qb, c) if states == QUATERNION
                            else qa[None, :] + c[:, None] * (qb - qa)[None, :])
            x[:, sl] = np.vstack(rows)
    lo, hi = v.state_box
    inner = slice(1, N - 1)
    x[inner, 0:3] += rng.normal(0.0, (hi[:3] - lo[:3]) * s, (N - 2, 3))
    x[inner, 3:6] += rng.normal(0.0, (hi[3:6] - lo[3:6]) * s, (N - 2, 3))
    e = rng.normal(0.0, 2 * np.pi * s, (N - 2, 3))
    x[inner, _Q] += from_euler(e[:, 0], e[:, 1], e[:, 2])
    x[:, _Q] /= np.linalg.norm(x[:, _Q], axis=1, keepdims=True)
    x[inner, 10:13] += rng.normal(0.0, 2 * v.w_body_max * s, (N - 2, 3))
    x[0] = problem.x0
    u = np.full((N, 4), v.f_hover) + rng.normal(0.0, v.f_max * s, (N, 4))
    return x, u[:-1]
