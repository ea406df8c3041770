"""The steps every solve is made of: one transcription solved from a guess in a planner's
session, and the verification with morbidi2021's optimality certificate; the two ways the
pipeline changes a solve's options (:func:`on_mesh`, :func:`capped`)."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..methods.indirect import certifiable, certificate
from ..problems.terms import rotor_speed_overshoot
from ..core import session
from ..core.errors import Interrupted
from ..core.progress import stage
from ..outputs.results import Result
from ..transcription import (Transcription, cruise_guess, interpolate_result, routed_guess,
                             scaling_for, waypoint_guess)
from ..verification.verify import Tolerances, verify_result


def on_mesh(options, knots: int, mesh: tuple | None = None):
    """``options`` on another mesh: ``knots`` knots, intervals ``mesh`` (None: even, or the
    problem's own, e.g. the waypoints')."""
    return replace(options, knots=int(knots), mesh=mesh)


def capped(options, iterations: int):
    """``options`` with at most ``iterations`` solver iterations."""
    if options.max_iterations <= iterations:
        return options
    return replace(options, max_iterations=iterations)


def small_barrier(options, mu: float | None):
    """``options`` with IPOPT's barrier started at ``mu`` and lowered monotonically (a time
    mode's ``start_barrier``), unless ``mu`` is None, the solver is not the CasADi IPOPT or
    the caller chose a barrier of their own."""
    names = {str(k).split(".")[-1] for k, _ in options.solver_options}
    if (mu is None or options.solver != "ipopt" or options.mu_init is not None
            or options.mu_strategy != "adaptive" or names & {"mu_init", "mu_strategy"}):
        return options
    return replace(options, mu_strategy="monotone", mu_init=float(mu))


def interior_start(options, mu: float | None):
    """``options`` with IPOPT's cold start's bound multipliers at ``mu`` over the guess's
    slack to each bound and its barrier from ``mu`` (a time mode's ``start_multipliers``),
    unless ``mu`` is None, the solver is not the CasADi IPOPT or the caller chose a barrier
    or a start of their own.  A warm start (``solvers.ipopt.WARM_OPTIONS``) keeps its own."""
    names = {str(k).split(".")[-1] for k, _ in options.solver_options}
    if (mu is None or options.solver != "ipopt" or options.mu_init is not None
            or names & {"mu_init", "mu_strategy", "bound_mult_init_method"}):
        return options
    return replace(options, mu_init=float(mu), solver_options=tuple(
        options.solver_options) + (("bound_mult_init_method", "mu-based"),))


def _kept_program(planner, options, pairs: list, units):
    """The program ``planner`` kept (``planner.keep_program``: ``planner.program``) where it
    was made on ``options``' mesh with the rotor bounds between knots at ``pairs``, the
    planner's interior points and margin and the units ``units``, else None; the caller
    restarts it for its problem
    (:meth:`~drake_energy.transcription.Transcription.restart`: the start, the goal, the
    end time set again as bounds, its solver translation kept)."""
    kept = planner.program if getattr(planner, "keep_program", False) else None
    if kept is None:
        return None
    built, built_pairs, tr = kept
    if not (built_pairs == pairs and _same_program_options(built, options)
            and tr.interior_points == tuple(planner.interior_points)
            and tr.world_margin == float(planner.world_margin) and tr.scaling == units):
        return None
    tr.options = replace(options, mesh=built.mesh)  # this solve's solver fields
    return tr


# The options a program is made of (the others are the solver's: its iterations,
# tolerances, barrier, objective weight, or the guess's route).
PROGRAM_FIELDS = ("knots", "method", "plant", "drawn_eps", "solver")


def _same_program_options(a, b) -> bool:
    """Whether two solves' options make the same program: the same
    :data:`PROGRAM_FIELDS` and mesh, but for its rounding (a flight's mesh is read back
    from its knot times, to ~1e-15)."""
    if (a.mesh is None) != (b.mesh is None):
        return False
    if a.mesh is not None and (len(a.mesh) != len(b.mesh)
                               or not np.allclose(a.mesh, b.mesh, rtol=0, atol=1e-9)):
        return False
    return all(getattr(a, f) == getattr(b, f) for f in PROGRAM_FIELDS)


def _solve_once(planner, problem, options, guess, between_knots) -> Result:
    """One transcription and solve in ``planner``'s session (``Planner.run``), from
    ``guess`` (a Result) or the flatness guess.  With ``planner.keep_program`` the program
    the planner kept is restarted where only the numbers its boxes hold differ
    (:func:`_kept_program`), else a new one is made (and kept)."""
    start = time.perf_counter()
    with stage(f"building the program ({options.knots} knots) and its starting guess"):
        pairs, scaling = sorted(between_knots), getattr(planner, "scaling", None)
        keep = getattr(planner, "keep_program", False)
        tr = _kept_program(planner, options, pairs, scaling or scaling_for(
            problem, options.knots)) if keep else None
        if tr is None or not tr.restart(problem):
            tr = Transcription(problem, options, between_knots=pairs,
                               interior_points=planner.interior_points,
                               world_margin=planner.world_margin, scaling=scaling,
                               variable_steps=keep)
            if keep:
                planner.program = (options, pairs, tr) if tr.variable_steps else None
        corners = None
        if guess is not None:
            tr.set_initial_guess(*interpolate_result(guess))
        elif problem.via:
            tr.set_initial_guess(*waypoint_guess(problem, problem.tf_guess()))
        elif problem.time.cruise_guess:  # speed up, cruise, slow down
            tr.set_initial_guess(*cruise_guess(problem, problem.tf_guess()))
        else:  # round the obstacles (straight where the line is clear)
            *samples, corners = routed_guess(problem, problem.tf_guess(),
                                             corners=options.route)
            tr.set_initial_guess(*samples)
    build_time = time.perf_counter() - start
    with stage(f"solving ({options.solver}, {options.knots} knots)"):
        result = tr.extract(planner.run(tr))
    if corners:
        result.extra["guess_route_m"] = corners
    result.extra["build_and_guess_time_s"] = build_time
    result.extra["between_knot_bounds"] = len(between_knots)
    result.extra["rotor_speed_overshoot_between_knots_rad_s"] = rotor_speed_overshoot(
        result, problem)
    return result


def _steps(before: dict) -> list:
    lists = ("ladder", "passes")  # lists of steps; every other entry is one step
    return [step for key, step in before.items() if key not in lists] + [
        step for key in lists for step in before.get(key, [])]


def _summary(result: Result) -> dict:
    return dict(knots=result.knots, tf_s=result.tf_s, iterations=result.iterations,
                energy_J=result.energy_J, solve_time_s=result.solve_time_s)


def verify_with_certificate(result: Result, problem, tol: Tolerances | None = None) -> dict:
    """:func:`~drake_energy.verification.verify.verify_result`, plus the first-order optimality
    certificate of morbidi2021's planar problems with a terminal penalty."""
    start = time.perf_counter()  # said beside a --time-limit stop: the limit bounds solves
    try:
        with stage(f"verifying ({result.knots} knots): replay, interval defects, checks"):
            report = verify_result(result, problem, tol or Tolerances())
        if certifiable(problem):  # first-order optimality of a planar result (morbidi2021
            # eq. 18): the projected gradient from the RK4 adjoint, and for a direct result
            # the collocation costates against it
            with stage("optimality certificate: the RK4 adjoint"):
                report["optimality"] = (
                    certificate(result, problem)
                    if result.input_interpolation.linear
                    else dict(projected_gradient=result.extra.get("projected_gradient")))
    except BaseException as e:  # a press in C++ (the replay) may come out as another error
        if isinstance(e, Interrupted) or not (isinstance(e, KeyboardInterrupt)
                                              or session.interrupted()):
            raise
        raise Interrupted(_verification_interrupted(result)) from e
    finally:
        result.extra["verification_time_s"] = (result.extra.get("verification_time_s", 0.0)
                                                + time.perf_counter() - start)
    return report


def _verification_interrupted(result: Result) -> str:
    """What a Ctrl-C during the verification stopped: the solve had ended (an optimum, or
    its status), the verification had not, so nothing is verified."""
    found = ("the optimum was found" if result.solver_converged else
             f"the solve had ended ({result.solver_status})")
    return (f"{found}: {result.energy_J:.2f} J on {result.knots} knots in "
            f"{result.iterations} iterations; its verification was interrupted, so it is "
            "not verified")
