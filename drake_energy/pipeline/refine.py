"""Mesh refinement to the verification's accuracy, and mesh studies."""

from __future__ import annotations

import numpy as np

from ..core.progress import stage
from ..outputs.results import Result
from .rotor_bounds import _solve_with_rotor_bounds
from .steps import on_mesh, verify_with_certificate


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


def _refine(planner, problem, options, result: Result, tol) -> Result:
    """Mesh refinement driven by the verification: while the intervals' defects exceed the
    tolerance, split those intervals and solve again in ``planner``'s session, warm from the
    last solution."""
    history = [_mesh_row(result)]
    while (not result.success and result.solver_converged and not planner.halted
           and _mesh_can_mend(result.verification)
           and result.input_interpolation.linear):
        ratios = result.verification["interval_refine_ratio"]
        mesh = refined_mesh(options.fractions(), ratios)
        if len(mesh) + 1 > options.max_knots:
            result.extra["refinement_stopped"] = (
                f"the next mesh ({len(mesh) + 1} knots) exceeds --max-knots "
                f"{options.max_knots}")
            break
        options = on_mesh(options, len(mesh) + 1, tuple(mesh))
        previous = result
        with stage(f"refining the mesh where it is too coarse: {options.knots} knots"):
            result = _solve_with_rotor_bounds(planner, problem, options, previous, {})
        result.solve_time_s += previous.solve_time_s
        if planner.cancelled:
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
