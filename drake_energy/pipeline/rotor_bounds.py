"""Rotor-speed bounds between knots: solve, and while the optimum overshoots a bound inside
an interval, bound the intervals near it there too and solve again."""

from __future__ import annotations

import numpy as np

from ..problems import Problem
from ..problems.terms import interval_extrema
from ..progress import stage
from ..results import Result
from ..solvers import STOP
from .steps import _solve_once, _summary

BETWEEN_KNOTS_MARGIN = 0.02  # of w_max: intervals this close to a rotor bound get bounded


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
        with stage(f"rotor speeds bounded between knots too, pass {len(passes)}"):
            result = _solve_once(problem, options, guess, pairs)
    if passes:
        before["passes"] = passes
    return result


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
