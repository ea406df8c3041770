"""Rotor-speed bounds between knots: solve, and while the optimum overshoots a bound inside
an interval, bound the intervals near it there too and solve again.

A fixed-time 3D flight that rides the rotor-speed limit is solved with its objective scaled
by :func:`limit_objective_scale` (see :func:`rides_rotor_limit`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..problems import Problem
from ..problems.terms import interval_extrema
from ..core.progress import note, stage
from ..outputs.results import Result
from .steps import _solve_once, _summary, capped

BETWEEN_KNOTS_MARGIN = 0.02  # of w_max: intervals this close to a rotor bound get bounded


def limit_objective_scale(knots: int) -> float:
    """How many times its unit the objective of a flight riding the rotor limit weighs on
    ``knots`` knots: the intervals, N - 1 (the energy then counts in P_h T / (N - 1)^2, the
    hover energy of one interval shared among the intervals).

    Issue 19 item 7.  The energy a fixed-time flight can change is a sliver of its hover
    share, and riding the rotor-speed limit makes the Lagrangian nonconvex near it (thrust
    grows as w^2): IPOPT corrects the inertia every iteration with delta_w far above the
    reduced Hessian's curvature and crawls (at 101 knots, the energy in one interval's hover
    energy, the yawing flight of tests/test_limits.py took 295 iterations, 600+ unscaled
    with the middle between-knot row).  The objective weighed more converges; measured on
    the three flights of tests/test_limits.py (DESIGN.md, "Measurements behind the design"),
    any weight from 10 to 3000 at 101 knots (9-16 iterations) and from 1 to 1000 at 31 knots
    (8-18): the weight needed grows with the mesh, and N - 1 sits inside both ranges, with
    no figure of one vehicle in it.  Only these flights are weighed so: it moved planar
    flights at their minimum time (morbidi2021 case 2 to a worse local optimum) and changes
    the last digits of flights that converge anyway.  Their between-knot passes also leave
    out the redundant middle Bernstein row (RotorBoundsBetweenKnots.control_points: 416 ->
    32 iterations on a flight at 1.1x its minimum time)."""
    return float(max(int(knots) - 1, 1))


LIMIT_GUESS_FRACTION = 0.95  # a guess whose rotor speeds reach this fraction of w_max rides it
# Such flights at more than 45 knots start from their optimum on this many knots (unless the
# options ask for a coarse start): near their minimum time a fine solve from the flatness
# guess crawls with IPOPT's barrier at its floor, and the coarse optimum is close to the
# fine one (DESIGN.md, "Measurements behind the design").
LIMIT_COARSE_KNOTS = 31
# A 3D fastest flight first gets this many iterations unscaled, then (not converged) the
# objective scaled (limit_objective_scale): scaling helps the heavy climbs that stall
# unscaled and slows the flights that converge unscaled, so only a stalled solve is scaled.
MIN_TIME_FIRST = 200


def rides_rotor_limit(problem, guess, route=None) -> bool:
    """Whether ``problem`` is a flight whose time mode and model scale the objective at the
    rotor limit (a fixed end time; every model but the planar one) and whose starting guess
    (``guess``, a Result, or the flatness guess the solve starts from through ``route``'s
    corners, clipped at w_max) brings a rotor
    within :data:`LIMIT_GUESS_FRACTION` of its upper speed bound."""
    if not (problem.time.scale_at_rotor_limit and problem.model.rotor_limit_scaling):
        return False
    r = problem.model.rotors
    if guess is not None:
        w = np.asarray(guess.x)[:, r]
    else:
        from ..transcription.guesses import routed_guess, waypoint_guess
        tf = problem.tf_guess()
        samples = (waypoint_guess(problem, tf) if problem.via
                   else routed_guess(problem, tf, corners=route))
        w = np.asarray(samples[1])[:, r]
    hi = problem.state_lower_upper()[1][r]
    return bool(np.all(np.isfinite(hi)) and np.any(w >= LIMIT_GUESS_FRACTION * hi))


def _scaled(options):
    """``options`` with the objective scaled by :func:`limit_objective_scale` (IPOPT only,
    unless the caller set a scaling of their own)."""
    names = {k.split(".")[-1] for k, _ in options.solver_options}
    if ("obj_scaling_factor" in names or options.objective_scale != 1.0
            or options.solver != "ipopt"):
        return options
    return replace(options, objective_scale=limit_objective_scale(options.knots))


def _solve_with_rotor_bounds(planner, problem, options, guess, before: dict) -> Result:
    """Solve in ``planner``'s session; while the optimum overshoots a rotor-speed bound
    between knots (and the problem says its bounds hold there), bound the intervals near a
    bound inside too (:class:`~drake_energy.problems.terms.RotorBoundsBetweenKnots`) and
    solve again from the same guess, at most three more times (not from the overshooting
    optimum, which sits on the wrong side of the new rows).  A fixed-time 3D flight riding the rotor
    limit (:func:`rides_rotor_limit`) is solved with the objective scaled
    (:func:`limit_objective_scale`); another fixed-time 3D flight whose solve does not
    converge, or a 3D fastest flight not converged after :data:`MIN_TIME_FIRST`
    iterations, is solved once more so."""
    scaled = rides_rotor_limit(problem, guess, options.route)
    if scaled:
        options = _scaled(options)
    pairs: set = set()
    if problem.time.bounds_every_interval and problem.rotor_bounds_between_knots:
        # The fastest and the farthest flight ride the rotor bounds everywhere; bounded at
        # the knots only, they spin the rotors past w_max between them (0.25 s for scenario
        # 1's fastest flight; the farthest Phantom 2 flight on a full pack, 61 knots, went
        # on to 5.9 km, beyond the 3.6 km any steady flight reaches, unconverged after 400
        # iterations, against 3.42 km in 46 iterations bounded everywhere).
        pairs = {(k, j) for k in range(options.knots - 1) for j in range(problem.model.n_u)}
    carried, mesh_key = planner.between_knots, (options.knots, None if options.mesh is None
                                                else tuple(np.round(options.mesh, 9)))
    if carried is not None:  # the last solve's on this mesh (Planner.between_knots)
        pairs |= carried.get(mesh_key, set())
    alternative = _scaled(options)
    net = (not scaled and alternative is not options and problem.model.rotor_limit_scaling
           and problem.time.rotor_limit_retry)
    first = options
    if net and problem.time.short_first_try:  # see MIN_TIME_FIRST
        first = capped(options, MIN_TIME_FIRST)
    result = _solve_once(planner, problem, first, guess, pairs)
    if (net and not result.solver_converged and not planner.halted
            and "WallTime" not in result.solver_status):  # a safety net: the guess missed it
        note(f"not converged after {result.iterations} iterations ({result.solver_status}): "
             f"solving again with the objective scaled by {alternative.objective_scale:g}")
        with stage(f"solving again with the objective scaled by "
                   f"{alternative.objective_scale:g}"):
            retry = _solve_once(planner, problem, alternative, guess, pairs)
        if retry.solver_converged:
            before["unscaled"] = _summary(result)
            result, options, scaled = retry, alternative, True
        else:  # said beside the result's own line, not lost
            before["scaled_retry"] = dict(_summary(retry), objective_scale=float(
                alternative.objective_scale), status=retry.solver_status)
            if first is not options and not planner.halted:  # neither: the full budget
                result = _solve_once(planner, problem, options, guess, pairs)
    if scaled:
        result.extra["objective_scale"] = options.objective_scale
    margin = BETWEEN_KNOTS_MARGIN * problem.vehicle.w_max
    passes = []
    while (not planner.halted and problem.rotor_bounds_between_knots
           and result.input_interpolation.linear and result.solver_converged
           and len(passes) < 3
           and result.extra["rotor_speed_overshoot_between_knots_rad_s"] > 0.1):
        pairs |= intervals_near_rotor_bounds(result, problem, margin)
        passes.append(dict(_summary(result), between_knot_bounds=result.extra[
            "between_knot_bounds"], overshoot_rad_s=result.extra[
            "rotor_speed_overshoot_between_knots_rad_s"]))
        with stage(f"rotor speeds bounded between knots too, pass {len(passes)}"):
            result = _solve_once(planner, problem, options, guess, pairs)
        if scaled:
            result.extra["objective_scale"] = options.objective_scale
    if passes:
        before["passes"] = passes
    if carried is not None:
        carried.clear()
        carried[mesh_key] = set(pairs)
    return result


def intervals_near_rotor_bounds(result: Result, problem: Problem, margin: float) -> set:
    """(interval, rotor) pairs whose rotor speed comes within ``margin`` [rad/s] of its
    bounds inside the interval, with their neighbouring intervals."""
    lo, hi = problem.state_lower_upper()
    r = problem.model.rotors
    top, bottom = interval_extrema(result, problem.model.rotors)
    near = (top > hi[r] - margin) | (bottom < lo[r] + margin)
    ks, js = np.nonzero(near)
    K = len(result.t) - 1
    return {(int(k + d), int(j)) for k, j in zip(ks, js) for d in (-1, 0, 1) if 0 <= k + d < K}
