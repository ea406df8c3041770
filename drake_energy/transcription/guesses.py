"""Starting guesses: waypoint meshes and their junction knots, the flatness guess through
waypoints, and a result resampled to warm-start another mesh."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydrake.planning import DirectTranscription
from pydrake.trajectories import PiecewisePolynomial

from ..core.errors import InputError
from ..models import dynamics as dyn
from ..problems import FixedTime, Waypoint
from ..problems.routing import route
from ..outputs.results import Result
from .placement import guess_interior


def segment_durations(problem, tf: float) -> np.ndarray:
    """Guess durations [s] of the segments between start, waypoints and goal: the given
    passing times, the rest of ``tf`` shared by segment length."""
    points = np.array(problem.waypoint_positions, float)
    lengths = np.maximum(np.linalg.norm(np.diff(points, axis=0), axis=1), 1e-3)
    times = [0.0] + [w.time for w in problem.via] + [tf]
    out = np.zeros(len(lengths))
    s = 0
    while s < len(lengths):  # runs of segments between two known times
        e = s + 1
        while times[e] is None:
            e += 1
        span = times[e] - times[s]
        out[s:e] = span * lengths[s:e] / lengths[s:e].sum()
        s = e
    return out


def waypoint_mesh(problem, knots: int, tf: float | None = None) -> tuple:
    """(mesh, junctions) for a flight through waypoints: the intervals shared out by the
    segments' guess durations (at least two each), even within a segment."""
    d = segment_durations(problem, problem.tf_guess() if tf is None else tf)
    S = len(d)
    if knots - 1 < 2 * S:
        raise InputError(f"{knots} knots (--knots) are too few for {S} segments (at least "
                         f"{2 * S + 1})")
    n = np.maximum(2, np.round((knots - 1) * d / d.sum()).astype(int))
    while n.sum() != knots - 1:  # fix the rounding on the longest / shortest segment
        i = int(np.argmax(n)) if n.sum() > knots - 1 else int(np.argmin(n))
        n[i] += -1 if n.sum() > knots - 1 else 1
    mesh = np.concatenate([np.full(k, di / d.sum() / k) for k, di in zip(n, d)])
    return tuple(mesh), tuple(int(j) for j in np.cumsum(n)[:-1])


def junction_knots(problem, fractions) -> tuple:
    """The knots of a mesh (interval ``fractions`` of tf) where the waypoints are: where the
    mesh reaches the end of each segment of :func:`waypoint_mesh` (refining the mesh splits
    intervals and keeps these knots)."""
    d = segment_durations(problem, problem.tf_guess())
    breaks = np.cumsum(d)[:-1] / d.sum()
    reached = np.cumsum(fractions)
    knots = []
    for b in breaks:
        k = int(np.argmin(np.abs(reached - b)))
        if abs(reached[k] - b) > 1e-9:
            raise InputError("a flight with waypoints needs a mesh with a knot at each "
                             "waypoint: use waypoint_mesh(problem, knots) (drake_energy.solve "
                             "does)")
        knots.append(k + 1)
    return tuple(knots)


def waypoint_guess(problem, tf: float, samples: int = 401):
    """The flatness guess through the waypoints: rest to rest on each segment (a stop at
    every waypoint), the yaw shared out by length; durations by :func:`segment_durations`."""
    points = problem.waypoint_positions
    d = segment_durations(problem, tf)
    yaw = {}
    if hasattr(problem, "goal_yaw"):
        frac = np.concatenate([[0.0], np.cumsum(d) / d.sum()])
        yaw = [problem.start_yaw + f * (problem.goal_yaw - problem.start_yaw) for f in frac]
    ts, xs, us, t0 = [], [], [], 0.0
    for s in range(len(d)):
        kw = dict(start_yaw=yaw[s], goal_yaw=yaw[s + 1]) if yaw else {}
        sub = replace(problem, start=points[s], goal=points[s + 1], via=(),
                      time=FixedTime(float(d[s])), **kw)
        m = max(20, int(samples * d[s] / d.sum()))
        t, x, u = problem.model.flat_guess(sub, float(d[s]), m)
        keep = slice(1, None) if s else slice(None)
        ts.append(t[keep] + t0)
        xs.append(x[keep])
        us.append(u[keep])
        t0 += d[s]
    return np.concatenate(ts), np.concatenate(xs), np.concatenate(us)


def interpolate_result(result: Result, samples: int = 401):
    """Resample a result on a uniform grid from its own interpolants (cubic Hermite states
    for collocation, the input's hold): ``t``, ``x`` (energy dropped), ``u``, SI."""
    t = np.linspace(result.t[0], result.t[-1], samples)
    x, u = result.sample(t)
    return t, x[:, :len(result.state_names) - 1], u


def routed_guess(problem, tf: float, samples: int = 401, corners=None):
    """The flatness guess around the obstacles: rest to rest through ``corners`` [m] (None:
    those of :func:`~drake_energy.problems.routing.route`; the straight flatness guess
    when there are none).  Returns ``t``, ``x``, ``u`` (SI) and the corners [m]."""
    corners = route(problem) if corners is None else [np.asarray(c, float) for c in corners]
    if not corners:
        return (*problem.model.flat_guess(problem, tf, samples), [])
    via = tuple(Waypoint(tuple(float(c) for c in p)) for p in corners)
    # the time mode's pace on each leg of the route (the straight line's is too fast for it)
    legs = np.diff(np.array([problem.start, *corners, problem.goal], float), axis=0)
    tf = problem.time.route_tf(legs, tf)
    sub = replace(problem, time=FixedTime(tf), via=via)
    return (*waypoint_guess(sub, tf, samples), [list(map(float, p)) for p in corners])


# The cruise guess's ramps: a peak acceleration of RAMP_ACCEL_G g (a septic ramp peaks at
# 35/16 of its mean acceleration), at least RAMP_MIN_S long.
RAMP_ACCEL_G = 0.5
RAMP_MIN_S = 1.0


def cruise_ramp(problem, tf: float) -> tuple[float, float]:
    """(ramp time [s], cruise speed [m/s]) of the cruise guess of a flight to ``problem``'s
    goal in ``tf`` [s]: speed up, cruise, slow down, the ramps each ``ramp`` long."""
    D = float(np.linalg.norm(np.subtract(problem.goal, problem.start)))
    g = problem.vehicle.g
    ramp = RAMP_MIN_S
    for _ in range(50):  # the ramp for the cruise speed D / (tf - ramp), a fixed point
        V = D / max(tf - ramp, 1e-9)
        new = float(np.clip(35.0 / 16.0 * V / (RAMP_ACCEL_G * g), RAMP_MIN_S, 0.4 * tf))
        if abs(new - ramp) < 1e-9:
            break
        ramp = new
    return ramp, D / (tf - ramp)


def cruise_guess(problem, tf: float, samples: int = 2001):
    """A flight that speeds up on a septic ramp, cruises at constant speed and slows down
    on another (the shape of a long flight: the maximum range), its rigid body by flatness
    with the vehicle's drag held by the thrust, its rotors by eq. (2); ``t``, ``x``, ``u``
    (SI).  Models without steady level flight get the flatness guess."""
    if "steady-flight" not in problem.model.supports:
        return problem.model.flat_guess(problem, tf, samples)
    from ..models.base import smoothstep7
    from ..models.quadrotor3d import body_along, rotors_of
    ramp, V = cruise_ramp(problem, tf)
    t = np.linspace(0.0, tf, samples)
    up = np.clip(t / ramp, 0.0, 1.0)
    down = np.clip((tf - t) / ramp, 0.0, 1.0)
    def ramp_distance(s):  # the ramp times int_0^s smoothstep7 (s in [0, 1])
        return ramp * s**5 * (7.0 - 14.0 * s + 10.0 * s**2 - 2.5 * s**3)

    # distance: V times the speed profile's integral (the ramps' half, V t in between)
    half = ramp_distance(1.0)
    dist = np.where(t <= ramp, V * ramp_distance(up),
                    np.where(t >= tf - ramp, V * (tf - 2 * ramp + 2 * half - ramp_distance(down)),
                             V * (half + t - ramp)))
    direction = np.subtract(problem.goal, problem.start)
    direction = direction / np.linalg.norm(direction)
    pos = np.asarray(problem.start)[None, :] + np.outer(dist, direction)
    yaw = problem.start_yaw + smoothstep7(t / tf) * (problem.goal_yaw - problem.start_yaw)
    z, wrench = body_along(problem.vehicle, t, pos, yaw, drag=True)
    return rotors_of(problem.vehicle, t, z, wrench)


RAMP_SHARE = 0.3  # the share of the cruise mesh's intervals on each ramp


def cruise_mesh(problem, knots: int, tf: float | None = None) -> tuple:
    """Interval fractions of tf for a flight that speeds up, cruises and stops:
    ``RAMP_SHARE`` of the intervals on each ramp of :func:`cruise_ramp` (even there), the
    rest even on the cruise.  (A mesh clustered smoothly towards both ends, lengths as 1 -
    0.9 cos(2 pi s), started the full-pack Phantom 2 flight 160 m/s of defects from its
    cruise guess and did not converge in 400 iterations at 61 knots, nor at 101.)"""
    tf = problem.tf_guess() if tf is None else tf
    ramp, _ = cruise_ramp(problem, tf)
    n = knots - 1
    n_ramp = max(1, int(round(RAMP_SHARE * n)))
    n_cruise = n - 2 * n_ramp
    if n_cruise < 1:
        return tuple(np.full(n, 1.0 / n))
    r = ramp / tf
    mesh = np.concatenate([np.full(n_ramp, r / n_ramp), np.full(n_cruise, (1 - 2 * r) / n_cruise),
                           np.full(n_ramp, r / n_ramp)])
    return tuple(mesh / mesh.sum())


def set_guess(tr, t, x, u) -> None:
    """A transcription's initial guess from SI samples ``t`` (M), states ``x`` (M, n),
    inputs ``u`` (M, m): the knots' states (the energy its cumulative integral), the drawn
    energy per interval, the time steps, the interior points and a term's extensions."""
    z, v = tr.scale(x, u)
    energy = dyn.cumulative_trapezoid(tr._guess_power(x, u), t)
    Z = np.column_stack([z, energy / tr.energy_unit]).T
    V = np.asarray(v, float).T
    x_traj = PiecewisePolynomial.FirstOrderHold(t, Z)
    u_traj = PiecewisePolynomial.FirstOrderHold(t, V)
    tr.mt.SetInitialTrajectory(u_traj, x_traj)
    N = tr.options.knots
    h = (t[-1] - t[0]) * tr.fractions
    if (tr.problem.time.cruise_guess and not isinstance(tr.mt, DirectTranscription)
            and np.ptp(tr.fractions) > 0):
        # Drake's SetInitialTrajectory samples the knots at even times; on the cruise's
        # uneven mesh (and its refinements) each knot takes the guess at its own time, or
        # the guess's states and time steps disagree (the full-pack Phantom 2's cruise
        # guess started 90 m of position defects from it).  Other uneven meshes (the
        # waypoints', a refined one) keep Drake's sampling for now: placed at their own
        # times, the Phantom 2's --via 2 2 3 --via-time 5 --via-stop found an optimum that
        # pulses the rotors between 0 and w_max (26178.53 J, verified, against 26243.52 J
        # with rotors in 880-975 rad/s), cheaper than flying straight (DESIGN.md).
        times = t[0] + np.concatenate([[0.0], np.cumsum(h)])
        for k in range(N):
            tr.prog.SetInitialGuess(tr.mt.state(k), x_traj.value(times[k])[:, 0])
            tr.prog.SetInitialGuess(tr.mt.input(k), u_traj.value(times[k])[:, 0])
    if tr.drawn is not None:  # the guess's drawn energy per interval
        drawn = dyn.cumulative_trapezoid(dyn.drawn_power(
            x[:, tr.model.rotors].T, np.asarray(u, float).T, tr.problem.vehicle.energy), t)
        knots = t[0] + np.concatenate([[0.0], np.cumsum(h)])
        tr.prog.SetInitialGuess(tr.drawn, np.diff(np.interp(knots, t, drawn)) / tr.objective_unit)
    for ext in tr.extensions.values():  # a term's own variables along this guess
        if hasattr(ext, "guess"):
            ext.guess(t, x, u)
    if isinstance(tr.mt, DirectTranscription):
        return
    for k in range(N - 1):
        tr.prog.SetInitialGuess(tr.mt.time_step(k)[0], h[k])
    guess_interior(tr)
