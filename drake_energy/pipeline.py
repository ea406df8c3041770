"""Solve orchestration: guesses and continuations, the rotor bounds between knots, the
energy-budget check, verification and mesh studies.

The layers below (models and parameters, problems, transcription and solvers, verification)
know nothing of this module; it is what ``drake_energy.solve`` is.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .errors import InputError
from .indirect import certifiable, certificate
from .problems import FixedTime, FreeTime, MinimumTime, Problem
from .problems.terms import interval_extrema, rotor_speed_overshoot
from .results import Result
from .solvers import STOP
from .transcription import (SolveOptions, Transcription, interpolate_result, routed_guess,
                            waypoint_guess, waypoint_mesh)
from .verify import Tolerances, verify_result


def _solve_once(problem, options, guess, between_knots) -> Result:
    """One transcription and solve, from ``guess`` (a Result) or the flatness guess."""
    start = time.perf_counter()
    tr = Transcription(problem, options, between_knots=sorted(between_knots))
    corners = None
    if guess is not None:
        tr.set_initial_guess(*interpolate_result(guess))
    elif problem.via:
        tr.set_initial_guess(*waypoint_guess(problem, problem.tf_guess()))
    else:  # round the obstacles (straight where the line is clear)
        *samples, corners = routed_guess(problem, problem.tf_guess())
        tr.set_initial_guess(*samples)
    build_time = time.perf_counter() - start
    result = tr.extract(tr.solve())
    if corners:
        result.extra["guess_route_m"] = corners
    result.extra["build_and_guess_time_s"] = build_time
    result.extra["between_knot_bounds"] = len(between_knots)
    result.extra["rotor_speed_overshoot_between_knots_rad_s"] = rotor_speed_overshoot(
        result, problem)
    return result


BETWEEN_KNOTS_MARGIN = 0.02  # of w_max: intervals this close to a rotor bound get bounded


def solve(problem: Problem, options: SolveOptions | None = None, *, guess: Result | None = None,
          verify: bool = True, tolerances: Tolerances | None = None) -> Result:
    """Transcribe, solve and (by default) verify ``problem``; never raises on solver failure
    (an impossible energy budget is bad input: InputError, before any budget solve).

    Steps: refuse a budget below the flight's least energy (or an end time below the
    fastest flight's); find a starting guess (the flatness guess, a coarse mesh if asked,
    the fixed-T optimum for a free-T problem with a terminal penalty); solve, holding the
    rotor-speed bounds between the knots when the problem declares them; verify to
    ``tolerances`` and, while intervals are too coarse for them, split those and solve
    again from the last solution (up to ``options.max_knots``).  ``result.success`` is true
    only if the solver converged and the verification agrees.
    """
    options = options or SolveOptions()
    if problem.via and options.mesh is None:
        options = replace(options, mesh=waypoint_mesh(problem, options.knots)[0])
    if problem.kind == "fixed_energy":
        _check_budget(problem, options)
    if problem.time.fixed_tf is not None and isinstance(problem, Problem):
        _check_end_time(problem, options)
    before: dict = {}
    if guess is None:
        guess = _starting_guess(problem, options, before)
    first = options
    if not problem.regeneration:  # a failing 0.5 W solve falls back on the eps steps below
        first = replace(options, max_iterations=min(options.max_iterations, NO_REGEN_FIRST))
    result = _solve_with_rotor_bounds(problem, first, guess, before)
    result.solve_time_s += sum(step["solve_time_s"] for step in _steps(before))
    result.extra.update(before)
    if STOP.is_set():  # Ctrl-C: the last iterate, unverified
        result.extra["interrupted"] = True
        result.success = False
        return result
    if verify:
        tol = tolerances or Tolerances()
        verify_with_certificate(result, problem, tol)
        if not problem.regeneration and not result.success and not STOP.is_set():
            result, options = _drawn_power_continuation(problem, options, guess, result, tol)
        result = _refine(problem, options, result, tol)
    return result


DRAWN_EPS_STEPS = (20.0, 5.0, 2.0, 1.0, 0.5)  # [W], see _drawn_power_continuation
NO_REGEN_FIRST = 300  # iterations allowed to the first 0.5 W solve and to each eps step


def _drawn_power_continuation(problem, options, guess, failed: Result, tol):
    """Without regeneration, when the solve at the smoothing eps = 0.5 W fails: solve with a
    smooth max(0, e*i) (eps = 20 W) and lower eps in steps, each solve warm from the last,
    down to 0.5 W, and keep the smallest eps whose result the verification (the exact
    max(0, e*i)) accepts.  Near-zero motor powers make
    the 0.5 W kink too sharp to reach from the flatness guess (morbidi2021 Case 3, T = 2.5
    s: 3000 iterations; with the steps 28 + 24 + 15 + 20 iterations, verified at 1 W).
    Returns the result and the options it was solved with (the failed ones if no step
    helps)."""
    steps, start, best = [], guess, None
    for eps in DRAWN_EPS_STEPS:
        step_options = replace(options, drawn_eps=eps,
                               max_iterations=min(options.max_iterations, NO_REGEN_FIRST))
        r = _solve_with_rotor_bounds(problem, step_options, start, {})
        steps.append(dict(_summary(r), drawn_power_eps_W=eps, converged=r.solver_converged))
        if not r.solver_converged or STOP.is_set():
            break
        verify_with_certificate(r, problem, tol)
        start = r
        if r.success:  # keep the smallest eps that verifies
            best = (r, step_options)
    spent = failed.solve_time_s + sum(s["solve_time_s"] for s in steps)
    r, used = best or (failed, options)
    r.solve_time_s = spent
    r.extra["drawn_power_continuation"] = steps
    return r, used


def _mesh_row(result: Result) -> dict:
    v = result.verification
    d = v.get("max_interval_defect", {})
    return dict(knots=result.knots, worst_defect_m=d.get("position_m"),
                worst_defect_rad=d.get("attitude_rad"),
                terminal_error_m=v.get("knot_terminal_position_error_m"),
                open_loop_error_m=v.get("terminal_position_error_m"),
                energy_J=result.energy_J, tf_s=result.tf_s, passed=bool(v.get("passed")),
                iterations=result.iterations, solve_time_s=result.solve_time_s)


def refined_mesh(fractions: np.ndarray, ratios) -> np.ndarray:
    """Split each interval whose defect ratio (defect / tolerance) exceeds 1 into
    ceil(ratio^(1/4)) pieces, at most 4 (the collocation's local error falls as h^4 or
    faster)."""
    pieces = np.where(np.asarray(ratios) > 1.0,
                      np.minimum(np.ceil(np.asarray(ratios) ** 0.25), 4), 1).astype(int)
    pieces = np.maximum(pieces, np.where(np.asarray(ratios) > 1.0, 2, 1))
    return np.concatenate([np.full(p, f / p) for f, p in zip(fractions, pieces)])


def _refine(problem, options, result: Result, tol) -> Result:
    """Mesh refinement driven by the verification: while the intervals' defects exceed the
    tolerance, split those intervals and solve again, warm from the last solution."""
    history = [_mesh_row(result)]
    while (not result.success and result.solver_converged and not STOP.is_set()
           and _mesh_can_mend(result.verification)
           and result.input_interpolation == "first_order_hold"):
        ratios = result.verification["interval_refine_ratio"]
        mesh = refined_mesh(options.fractions(), ratios)
        if len(mesh) + 1 > options.max_knots:
            result.extra["refinement_stopped"] = (
                f"the next mesh ({len(mesh) + 1} knots) exceeds --max-knots "
                f"{options.max_knots}")
            break
        options = replace(options, knots=len(mesh) + 1, mesh=tuple(mesh))
        previous = result
        result = _solve_with_rotor_bounds(problem, options, previous, {})
        result.solve_time_s += previous.solve_time_s
        if STOP.is_set():
            result.extra["interrupted"] = True
            result.success = False
            break
        verify_with_certificate(result, problem, tol)
        history.append(_mesh_row(result))
    if len(history) > 1 or "refinement_stopped" in result.extra:
        result.extra["mesh_history"] = history
    return result


def _mesh_can_mend(report: dict) -> bool:
    """Whether a check that a finer mesh can mend failed (the interval defects, or a term's
    check between knots, e.g. an obstacle's clearance on the interpolant)."""
    checks = report.get("checks", {})
    return any(not checks.get(name, True) for name in report.get("refined_by", ["defects"]))


def _steps(before: dict) -> list:
    return [step for key, step in before.items() if key != "passes"] + before.get("passes", [])


def _summary(result: Result) -> dict:
    return dict(knots=result.knots, tf_s=result.tf_s, iterations=result.iterations,
                energy_J=result.energy_J, solve_time_s=result.solve_time_s)


def _starting_guess(problem, options, before: dict) -> Result | None:
    """A solution to start from, or None for the flatness guess; what was solved for it is
    recorded in ``before``."""
    if 2 < options.coarse_knots < options.knots:
        coarse = _solve_once(problem, replace(options, knots=options.coarse_knots), None, ())
        before["coarse"] = _summary(coarse)
        if coarse.solver_converged:
            return coarse
    if problem.kind == "free_time" and problem.terminal_weight:
        # Continuation for a soft end (terminal penalty): the fixed-end-time optimum at the
        # guess time starts the free-time solve.  With the penalty the objective is very
        # stiff in T, and from the flatness guess alone IPOPT found poor local minima
        # (morbidi2021 Case 3: 1273.9 J at 4.42 s instead of 267.4 J at 1.95 s).  Hard ends
        # (3D hover) do not need it: there it only cost time (Q1 M3 18 s instead of 1.5 s).
        start = _solve_once(replace(problem, time=FixedTime(problem.tf_guess())), options,
                            None, ())
        before["fixed_time_start"] = _summary(start)
        if start.solver_converged:
            return start
    return None


def _solve_with_rotor_bounds(problem, options, guess, before: dict) -> Result:
    """Solve; while the optimum overshoots a rotor-speed bound between knots (and the problem
    says its bounds hold there), bound the intervals near a bound inside too
    (:class:`~drake_energy.problems.terms.RotorBoundsBetweenKnots`) and solve again from the same
    guess, at most three more times (warm starts from the overshooting optimum took more
    iterations)."""
    pairs: set = set()
    if problem.kind == "minimum_time" and problem.rotor_bounds_between_knots:
        # The fastest flight rides the rotor bounds everywhere; bounded at the knots only,
        # it spins the rotors past w_max between them (0.25 s for scenario 1's flight).
        pairs = {(k, j) for k in range(options.knots - 1) for j in range(problem.model.n_u)}
    result = _solve_once(problem, options, guess, pairs)
    margin = BETWEEN_KNOTS_MARGIN * problem.vehicle.w_max
    passes = []
    while (not STOP.is_set() and problem.rotor_bounds_between_knots
           and result.input_interpolation ==
           "first_order_hold" and result.solver_converged and len(passes) < 3
           and result.extra["rotor_speed_overshoot_between_knots_rad_s"] > 0.1):
        pairs |= intervals_near_rotor_bounds(result, problem, margin)
        passes.append(dict(_summary(result), between_knot_bounds=result.extra[
            "between_knot_bounds"], overshoot_rad_s=result.extra[
            "rotor_speed_overshoot_between_knots_rad_s"]))
        result = _solve_once(problem, options, guess, pairs)
    if passes:
        before["passes"] = passes
    return result


def minimum_energy(problem: Problem, options: SolveOptions | None = None) -> Result:
    """The least-energy flight of ``problem``'s mission with its end time free in the budget
    problem's [tf_min, tf_max] (not verified)."""
    t = problem.time
    free = replace(problem, time=FreeTime(t.tf_min, t.tf_max))
    return solve(free, options, verify=False)


def minimum_time(problem: Problem, options: SolveOptions | None = None) -> Result:
    """The fastest flight of ``problem``'s mission within its rotor and state limits (not
    verified)."""
    tf_max = problem.tf_guess() * 10 + 10.0
    fastest = replace(problem, time=MinimumTime(0.05, tf_max))
    return solve(fastest, options, verify=False)


def _diagnosis(options: SolveOptions) -> SolveOptions:
    """Options for a quick feasibility diagnosis (at most 500 iterations)."""
    return replace(options or SolveOptions(), max_iterations=min(
        (options or SolveOptions()).max_iterations, 500))


def _within_limits(problem, tf: float) -> bool:
    """Whether the flatness guess at ``tf`` (a trajectory of the model) keeps every state
    bound, the rotor speeds inside (0, w_max) and the accelerations inside their bound:
    then the end time is certainly feasible."""
    t, x, u = problem.model.flat_guess(problem, tf)
    lo, hi = problem.state_lower_upper()
    w = x[:, problem.model.rotors]
    inside = (np.all(x >= lo - 1e-9) and np.all(x <= hi + 1e-9) and np.all(w > 0.0)
              and np.all(w < problem.vehicle.w_max * (1 - 1e-9)))  # the guess clips w
    if problem.accel_bound is not None:
        inside = inside and np.all(np.abs(u) <= problem.accel_bound)
    return bool(inside)


def _check_end_time(problem: Problem, options: SolveOptions):
    """Refuse a fixed end time shorter than the fastest flight the limits allow, before the
    solve, naming that time (checked only where the flatness guess breaks a limit)."""
    tf = problem.time.tf
    if _within_limits(problem, tf):
        return
    # A rigorous bound first: rest to rest over a distance d with |acceleration| <= A, the
    # rotors' full thrust over the mass plus gravity, takes at least 2 sqrt(d / A).
    v = problem.vehicle
    d = float(np.linalg.norm(np.subtract(problem.goal, problem.start)))
    A = v.n_rotors * v.kappa_b * v.w_max**2 / v.m + v.g
    bound = 2.0 * np.sqrt(d / A)
    if tf < bound:
        raise InputError(
            f"this flight needs more than {bound:.2f} s: {d:.3g} m from rest to rest at the "
            f"{A:.3g} m/s^2 the rotors' full thrust can give; --tf is {tf:g} s")
    fastest = minimum_time(problem, _diagnosis(options))
    if fastest.solver_converged and fastest.tf_s > tf * (1 + 1e-6):
        a = problem.accel_bound
        raise InputError(
            f"this flight needs at least {fastest.tf_s:.2f} s within the rotor limits "
            f"(w_max {problem.vehicle.w_max:g} rad/s"
            + (f", |rotor acceleration| <= {a:g} rad/s^2" if a is not None else "")
            + f") and the state bounds; --tf is {tf:g} s")


def _check_budget(problem: Problem, options: SolveOptions):
    """Refuse an energy budget below the flight's least energy, before the budget solve
    (an infeasible budget otherwise runs IPOPT to its iteration limit)."""
    least = minimum_energy(problem, options)
    budget = problem.time.energy_J
    if least.solver_converged and budget < least.energy_J * (1 - 1e-6):
        raise InputError(
            f"this flight needs at least {least.energy_J:.0f} J (its least energy, with "
            f"tf = {least.tf_s:.2f} s); the energy budget is {budget:g} J")


def intervals_near_rotor_bounds(result: Result, problem: Problem, margin: float) -> set:
    """(interval, rotor) pairs whose rotor speed comes within ``margin`` [rad/s] of its
    bounds inside the interval, with their neighbouring intervals."""
    lo, hi = problem.state_lower_upper()
    r = problem.model.rotors
    top, bottom = interval_extrema(result, problem)
    near = (top > hi[r] - margin) | (bottom < lo[r] + margin)
    ks, js = np.nonzero(near)
    K = len(result.t) - 1
    return {(int(k + d), int(j)) for k, j in zip(ks, js) for d in (-1, 0, 1) if 0 <= k + d < K}


def verify_with_certificate(result: Result, problem, tol: Tolerances | None = None) -> dict:
    """:func:`~drake_energy.verify.verify_result`, plus the first-order optimality
    certificate of morbidi2021's planar problems with a terminal penalty."""
    report = verify_result(result, problem, tol or Tolerances())
    if certifiable(problem):
        report["optimality"] = _optimality(result, problem)
    return report


def _optimality(result: Result, problem) -> dict:
    """First-order optimality of a planar result (morbidi2021 eq. 18): the projected gradient
    from the RK4 adjoint, and for a direct result the collocation costates against it."""
    if result.input_interpolation == "first_order_hold":
        return certificate(result, problem)
    return dict(projected_gradient=result.extra.get("projected_gradient"))


def mesh_study(problem: Problem, knots=(26, 51, 101), options=None,
               known: dict | None = None) -> list[dict]:
    """Solve on each mesh; energy (optimizer and re-simulated) as the mesh is refined.

    ``known`` maps a knot count to a verified Result already at hand (not solved again).
    """
    options = options or SolveOptions()
    known = known or {}
    rows = []
    for n in knots:
        # each mesh as it is: no refinement
        r = known.get(int(n)) or solve(problem, replace(options, knots=int(n), max_knots=int(n)))
        rows.append(dict(knots=int(n), energy_J=r.energy_J, tf_s=r.tf_s,
                         energy_resimulated_J=r.verification.get("energy_resimulated_J"),
                         success=r.success, iterations=r.iterations,
                         solve_time_s=r.solve_time_s))
    return rows
