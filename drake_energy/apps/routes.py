"""Route choice: the cheapest way round the obstacles, not the nearest.

:func:`solve_routes` asks :func:`~drake_energy.problems.routing.candidate_routes` for
collision-free routes that pass the obstacles on different sides, solves the problem from
each route's guess (in worker processes: a local pool, or a Dask cluster), and keeps the
lowest verified energy. Candidates cost what they are worth: each is first screened by a
cheap solve on :data:`SCREEN_KNOTS` knots, unverified; only those within
:data:`SCREEN_MARGIN` of the cheapest screen are solved on the asked mesh and verified (the
others are listed as screened out, with their screen's energy). Every candidate is listed in
``result.extra["route_candidates"]``: the sides of its route and of its flight, its energy,
end time, whether it verified, and why it was not chosen. The choice depends on the results
only (energies, then the candidates' order: shortest route first), never on which solve
finished first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..core.errors import InputError
from ..core.progress import note, stage

DEFAULT_ROUTES = 2  # candidates solved by default (benchmarks/bench_routes.py: the wall time)
PATH_SAMPLES = 101  # points of each candidate's flight kept for the figures and the replay
TIE_REL = 1e-9  # energies closer than this (relative) are a tie: the earlier candidate wins
SCREEN_KNOTS = 31  # the screen's mesh (the mesh ladder's first rung, pipeline.solve)
# A candidate whose screen costs more than this above the cheapest screen is not solved on
# the asked mesh: the screen's energy is within ~1 % of the fine mesh's on the shipped
# scenes, so a 3 % margin keeps every near-tie (DESIGN.md, "Route choice").
SCREEN_MARGIN = 0.03


@dataclass(frozen=True)
class RouteJob:
    """One candidate's solve (plain data, picklable)."""

    problem: object
    options: object
    tolerances: object
    corners: tuple
    screen: bool = False  # the cheap unverified solve on SCREEN_KNOTS knots
    progress: object = None  # the solver's per-iteration hook (only in the calling process)
    deadline: float | None = None  # the command's --time-limit end, time.monotonic()'s clock


def run_route_job(job: RouteJob) -> dict:
    """Solve from one route's guess (a planner of its own); the result as a dict (or the
    error, as text)."""
    from ..pipeline import Planner
    options = replace(job.options, route=job.corners)
    if job.screen:
        options = replace(options, knots=SCREEN_KNOTS, max_knots=SCREEN_KNOTS, mesh=None,
                          coarse_knots=0)
    if job.deadline is not None:  # what is left of the command's wall budget, here
        options = replace(options, time_limit_s=max(job.deadline - time.monotonic(), 1e-3))
    try:
        r = Planner(job.problem, options, tolerances=job.tolerances,
                    progress=job.progress).solve(verify=not job.screen)
    except InputError as e:
        return dict(error=f"bad input: {e}")
    return dict(result=r.to_dict())


def solve_routes(problem, options, *, routes: int, tolerances=None, workers: int | None = None,
                 dask_scheduler: str | None = None, on_result=None, progress=None):
    """Solve ``problem`` along up to ``routes`` candidate routes and return the result of
    the lowest verified energy (none verified: the shortest route's), with the candidates
    listed in ``extra["route_candidates"]`` and the choice in ``extra["route_choice"]``.
    ``routes = 1``, a flight with waypoints or without obstacles: one
    :func:`~drake_energy.pipeline.solve`, as ever (with ``progress``, the solver's
    per-iteration hook: the candidates' solves in other processes have none).

    The options' budgets are the whole choice's: ``time_limit_s`` ends every candidate's
    solves at the same moment (the screens and the solves on the asked mesh alike), and
    ``iteration_budget`` is shared out (each screen an equal part, then the candidates
    solved on the asked mesh equal parts of what the screens left), so that the choice
    spends no more in all; ``extra["iterations_total"]`` is what it spent."""
    from ..core.session import Budget
    from ..pipeline import solve
    from ..problems.routing import candidate_routes
    from .sweep import parallel_map
    if not isinstance(routes, int) or isinstance(routes, bool) or routes < 1:
        raise InputError(f"--routes must be an integer >= 1, got {routes!r}")
    start = time.perf_counter()
    budget = Budget(options.iteration_budget, options.time_limit_s)
    # waypoints fix the guess's path (and often the sides): one solve, as without obstacles
    found = candidate_routes(problem, routes) if problem.world.obstacles and not problem.via \
        else []
    if len(found) <= 1:  # one way round (or none needed): today's solve, in this process
        result = solve(problem, options, tolerances=tolerances, progress=progress)
        if found and routes > 1:
            result.extra["route_candidates"] = [_entry(0, found[0], result)]
            result.extra["route_choice"] = dict(candidates=1, chosen=1, wall_time_s=float(
                time.perf_counter() - start), workers=1, asked=routes)
        return result
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    jobs = [RouteJob(problem, options, tolerances, tuple(tuple(c) for c in cand["corners"]),
                     deadline=budget.deadline) for cand in found]
    n_workers = workers or min(len(jobs), _cpus())
    screens = [None] * len(jobs)
    if options.knots > SCREEN_KNOTS:
        with stage(f"screening {len(jobs)} candidate routes on {SCREEN_KNOTS} knots"):
            screens = [_result_of(row) for row in parallel_map(
                run_route_job, [replace(j, screen=True, options=_share(budget, j.options,
                                                                       len(jobs), k))
                                for k, j in enumerate(jobs)], workers=n_workers,
                dask_scheduler=dask_scheduler)]
        budget.spend(sum(_spent(r) for r in screens))
    full = sorted(_screened(screens))
    jobs = [replace(j, options=_share(budget, j.options, len(full), full.index(i)))
            if i in full else j for i, j in enumerate(jobs)]
    rows: list = [dict(error=None)] * len(jobs)
    if any(r is not None for r in screens):
        note("screened on {} knots: {}; solving {} on {} knots".format(
            SCREEN_KNOTS, ", ".join(f"route {i + 1} {r.energy_J:.2f} J" if r is not None
                                    and r.solver_converged else f"route {i + 1} not converged"
                                    for i, r in enumerate(screens)),
            "route " + str(full[0] + 1) if len(full) == 1 else
            "routes " + ", ".join(str(i + 1) for i in full), options.knots))
    if len(full) == 1 and not dask_scheduler:  # one survivor: solved here, its progress shown
        with stage(f"route {full[0] + 1} of {len(jobs)} on {options.knots} knots"):
            rows[full[0]] = run_route_job(replace(jobs[full[0]], progress=progress))
        if on_result:
            on_result(rows[full[0]])
    else:
        with stage(f"routes {', '.join(str(i + 1) for i in full)} of {len(jobs)} on "
                   f"{options.knots} knots, {min(n_workers, len(full))} workers"):
            solved = parallel_map(run_route_job, [jobs[i] for i in full],
                                  workers=min(n_workers, len(full)),
                                  dask_scheduler=dask_scheduler, on_result=on_result)
        for i, row in zip(full, solved):
            rows[i] = row
    results = [_result_of(row) for row in rows]
    entries = [_entry(i, cand, r, rows[i].get("error"), screens[i]) for i, (cand, r)
               in enumerate(zip(found, results))]
    chosen = _choose(results)
    _explain(entries, results, chosen, screens)
    best = results[chosen] if results[chosen] is not None else results[0]
    if best is None:
        raise InputError(next(row["error"] for row in rows if row.get("error")) or
                         "no candidate route was solved")
    budget.spend(sum(_spent(r) for r in results))
    best.extra.update(iterations_total=budget.spent, solves=sum(
        r.extra.get("solves", 1) for r in (*screens, *results) if r is not None))
    if budget.iterations is not None:
        best.extra["iteration_budget"] = budget.iterations
    if budget.reached is not None and not best.success:
        best.extra["budget_reached"] = budget.reached
    best.extra["route_candidates"] = entries
    best.extra["route_choice"] = dict(candidates=len(found), chosen=chosen + 1,
                                      wall_time_s=float(time.perf_counter() - start),
                                      workers=1 if dask_scheduler else n_workers, asked=routes,
                                      screen_knots=SCREEN_KNOTS, screen_margin=SCREEN_MARGIN,
                                      solved=len(full))
    return best


def _share(budget, options, parts: int, k: int = 0):
    """``options`` with the ``k``-th of ``parts`` equal parts of what is left of
    ``budget``'s iterations (None: no total); the first ``left % parts`` parts get one
    more, so that the parts spend all that is left (3 over 2: 2 and 1, not 1 and 1)."""
    left = budget.remaining_iterations()
    if left is None:
        return options
    return replace(options, iteration_budget=left // parts + (k < left % parts))


def _spent(r) -> int:
    """The iterations a candidate's session spent in all (0: no result)."""
    if r is None:
        return 0
    return int(r.extra.get("iterations_total", r.iterations or 0))


def _result_of(row: dict):
    from ..outputs.results import Result
    return Result.from_dict(row["result"]) if "result" in row else None


def _screened(screens: list) -> set:
    """The candidates worth the asked mesh: those whose screen converged within
    :data:`SCREEN_MARGIN` of the cheapest converged screen (no screen converged, or no
    screen at all: every candidate)."""
    energies = {i: r.energy_J for i, r in enumerate(screens)
                if r is not None and r.solver_converged}
    if not energies:
        return set(range(len(screens)))
    least = min(energies.values())
    return {i for i, e in energies.items() if e <= least * (1 + SCREEN_MARGIN)}


def _cpus() -> int:
    import os
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def _choose(results) -> int:
    """The index of the lowest verified energy (ties: the earlier candidate); none
    verified: 0, the shortest route."""
    best = None
    for i, r in enumerate(results):
        if r is None or not r.success:
            continue
        if best is None or r.energy_J < results[best].energy_J * (1 - TIE_REL):
            best = i
    return 0 if best is None else best


def _entry(i: int, cand: dict, r, error: str | None = None, screen=None) -> dict:
    """One candidate as the result JSON lists it (``screen``: its cheap solve's result)."""
    from ..problems.routing import describe_sides
    e = dict(index=i + 1, route_sides=cand["sides"], route=describe_sides(cand["sides"]),
             route_length_m=cand["length_m"], corners_m=cand["corners"],
             forced=cand["forced"], mirror_of=cand.get("mirror_of"), chosen=i == 0,
             dropped=None,
             screen_energy_J=screen.energy_J if screen is not None else None,
             screen_converged=bool(screen.solver_converged) if screen is not None else None)
    if r is None and screen is not None and error is None:  # screened out
        e.update(energy_J=None, tf_s=None, verified=False, success=False,
                 status="screened out", knots=screen.knots, path_m=_path(screen))
        return e
    if r is None:
        e.update(energy_J=None, tf_s=None, verified=False, success=False,
                 status=error or "no result", dropped=error or "no result")
        return e
    v = r.verification or {}
    sides = v.get("obstacle_sides")
    e.update(energy_J=r.energy_J, tf_s=r.tf_s, verified=bool(v.get("passed")),
             success=bool(r.success), status=r.solver_status, knots=r.knots,
             solve_time_s=r.solve_time_s, flight_sides=sides,
             flight=describe_sides(sides) if sides else None,
             path_m=_path(r))
    return e


def _path(r) -> list:
    """The flight's positions [m] at :data:`PATH_SAMPLES` times (for the figures)."""
    t = np.linspace(r.t[0], r.t[-1], PATH_SAMPLES)
    x, _ = r.sample(t)
    return np.round(x[:, _position_columns(r)], 4).tolist()


def _position_columns(r) -> list:
    names = ("x", "y", "z") if "y" in r.state_names else ("x", "z")
    return [r.state_names.index(n) for n in names]


def _explain(entries: list, results: list, chosen: int, screens: list) -> None:
    """Mark the chosen candidate and say why each other one was dropped."""
    best = results[chosen]
    least = min((r.energy_J for r in screens if r is not None and r.solver_converged),
                default=None)
    for i, (e, r) in enumerate(zip(entries, results)):
        e["chosen"] = i == chosen
        if i == chosen:
            continue
        if r is None and e["status"] == "screened out":
            screen = screens[i]
            if not screen.solver_converged:
                e["dropped"] = (f"its {screen.knots}-knot screen did not converge "
                                f"({screen.solver_status})")
            else:
                more = screen.energy_J / least - 1
                e["dropped"] = (f"screened out: costs +{100 * more:.2f} % at {screen.knots} "
                                f"knots (more than {100 * SCREEN_MARGIN:g} % above the "
                                f"cheapest screen)")
            continue
        if r is None:
            continue
        if not r.solver_converged:
            e["dropped"] = f"the solver did not converge ({r.solver_status})"
        elif not r.success:
            failed = [k for k, ok in (r.verification or {}).get("checks", {}).items() if not ok]
            e["dropped"] = "not verified" + (f" (failed: {', '.join(failed)})" if failed else "")
        elif best is None or not best.success:
            e["dropped"] = "not the shortest route (none verified)"
        else:
            more = r.energy_J - best.energy_J
            e["dropped"] = (f"costs {more:.2f} J more (+{100 * more / best.energy_J:.2f} %)"
                            if more > 0 else f"ties candidate {chosen + 1} (listed later)")
