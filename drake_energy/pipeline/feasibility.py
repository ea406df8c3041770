"""Impossible flights refused before the solve, with the number the user needs: an end time
shorter than the fastest flight, an energy budget below the least energy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.errors import InputError
from ..core.progress import stage
from ..problems import FreeTime, MinimumTime, Problem
from ..problems.modes import MAX_FLIGHT_S
from ..outputs.results import Result
from ..transcription import SolveOptions
from .steps import capped, on_mesh


def least_energy_flight(solve, problem: Problem, options: SolveOptions | None = None) -> Result:
    """The least-energy flight of ``problem``'s mission with its end time free in the budget
    problem's [tf_min, tf_max] (not verified), solved by ``solve`` (a planner's nested solve,
    ``Planner.nested``: the orchestration passes itself, so this module does not import
    it)."""
    t = problem.time
    free = replace(problem, time=FreeTime(t.tf_min, t.tf_max))
    with stage("the least energy (free end time), to check the budget"):
        return solve(free, options, verify=False)


def fastest_flight(solve, problem: Problem, options: SolveOptions | None = None, *,
                   guess: Result | None = None) -> Result:
    """The fastest flight of ``problem``'s mission within its rotor and state limits (not
    verified), from ``guess`` (a Result) or the flatness guess, solved by ``solve``."""
    tf_max = min(problem.tf_guess() * 10 + 10.0, MAX_FLIGHT_S)
    fastest = replace(problem, time=MinimumTime(0.05, tf_max))
    with stage("the fastest flight within the rotor limits"):
        return solve(fastest, options, guess=guess, verify=False)


COARSE_KNOTS = 31  # the mesh of the first, quick look at the fastest flight
COARSE_MARGIN = 0.02  # a coarse mesh's fastest flight is ~0.5 % slow: trust it 2 % off


def _diagnosis(options: SolveOptions, coarse: bool = False) -> SolveOptions:
    """Options for a quick feasibility diagnosis (at most 500 iterations; ``coarse``: on
    at most :data:`COARSE_KNOTS` even knots)."""
    options = capped(options, 500)
    return on_mesh(options, min(options.knots, COARSE_KNOTS)) if coarse else options


def _within_limits(problem, tf: float) -> bool:
    """Whether the flatness guess at ``tf`` (a trajectory of the model) keeps every state
    bound, the rotor speeds inside (0, w_max) and the accelerations inside their bound:
    then the end time is certainly feasible."""
    t, x, u = problem.model.flat_guess(problem, tf)
    lo, hi = problem.state_lower_upper()
    w = x[:, problem.model.rotors]
    inside = (np.all(x >= lo - 1e-9) and np.all(x <= hi + 1e-9) and np.all(w > 0.0)
              and np.all(w < problem.w_max_plan * (1 - 1e-9)))  # the guess clips w
    if problem.accel_bound is not None:
        inside = inside and np.all(np.abs(u) <= problem.accel_bound)
    return bool(inside)


def rest_to_rest_bound(problem) -> tuple[float, float, float]:
    """A rigorous least flight time [s]: rest to rest over the distance d [m], straight
    from the start through each waypoint in order to the goal, with |acceleration| <= A
    [m/s^2], the rotors' full thrust over the mass plus gravity, takes at least
    2 sqrt(d / A) (any path is at least that long).  Returns (bound, d, A)."""
    v = problem.vehicle
    points = [problem.start, *(w.position for w in problem.via), problem.goal]
    d = float(np.sum(np.linalg.norm(np.diff(np.asarray(points, float), axis=0), axis=1)))
    A = v.n_rotors * v.kappa_b * v.w_max**2 / v.m + v.g
    return 2.0 * np.sqrt(d / A), d, A


def speed_growth_bound(vehicle) -> float | None:
    """A rigorous bound [m/s^2] of how fast the speed |v| can grow: the rotors' full thrust
    over the mass plus gravity (as :func:`rest_to_rest_bound`'s A); linear drag only slows
    the vehicle in still air (its part along v is -v'M v / |v| <= 0, M = R diag(d) R') and
    adds at most max(d) |wind| in wind.  None for the quadratic drag of the forward-flight
    model in wind, which has no such bound."""
    from ..models.aero import flies_forward
    v = vehicle
    A = v.n_rotors * v.kappa_b * v.w_max**2 / v.m + v.g
    wind = float(np.linalg.norm(getattr(v, "wind", (0.0, 0.0, 0.0))))
    if wind == 0.0:
        return A
    if flies_forward(v):
        return None
    drag = getattr(v, "drag", None)
    drag = (v.beta_x, v.beta_z) if drag is None else drag  # the planar vehicle's
    return A + max(drag) * wind


def said_bound(vehicle, A: float) -> str:
    """:func:`speed_growth_bound`'s A as a refusal says it: what it adds up (the full thrust's
    acceleration alone is less: a thrust/weight of 1.32 gives 12.9 m/s^2, A 22.7 m/s^2)."""
    thrust = vehicle.n_rotors * vehicle.kappa_b * vehicle.w_max**2 / vehicle.m
    rest = A - thrust - vehicle.g  # the drag's part in a wind, else 0
    return (f"{A:.3g} m/s^2 (a bound: the rotors' full thrust over the mass, "
            f"{thrust:.3g} m/s^2, plus gravity's {vehicle.g:.3g}"
            + (f" and the wind's drag {rest:.3g}" if rest > 1e-9 else "") + ")")


def waypoint_time_bounds(start, via, A: float) -> list:
    """For each waypoint of ``via`` (``Waypoint``) with a passing time, the least time it can
    be reached at [s] from ``start`` [m], a necessary bound: the speed grows at most at A
    [m/s^2] (:func:`speed_growth_bound`) from the last moment the flight is at rest (the
    start, at t = 0, or a timed ``stop`` waypoint), so between the previous timed event
    (t_j, the last rest r <= t_j) and the waypoint (t_k) the path, at least the straight
    legs through the untimed waypoints between, of length L, is flown only if
    L <= A ((t_k - r)^2 - (t_j - r)^2) / 2, the waypoint's own velocity free.  Returns
    [(index, time, least, L, A, since)], ``since`` the previous timed event's name."""
    out, t_j, rest, length, since = [], 0.0, 0.0, 0.0, "the start (at rest)"
    prev = np.asarray(start, float)
    for i, w in enumerate(via):
        here = np.asarray(w.position, float)
        length += float(np.linalg.norm(here - prev))
        prev = here
        if w.time is None:
            continue
        least = rest + float(np.sqrt((t_j - rest) ** 2 + 2.0 * length / A))
        out.append((i, float(w.time), least, length, A, since))
        t_j, length = float(w.time), 0.0
        since = f"waypoint {i + 1} at {t_j:g} s" + (" (at rest)" if w.stop else "")
        if w.stop:
            rest = t_j
    return out


def check_time_bounds(problem) -> None:
    """Refuse, at once, a waypoint's passing time before :func:`waypoint_time_bounds` allows,
    and an end time (fixed, or the free time's upper bound) shorter than
    :func:`rest_to_rest_bound`."""
    A = speed_growth_bound(problem.vehicle)  # None: no bound, no check
    rows = [] if A is None else waypoint_time_bounds(problem.start, problem.via, A)
    for i, t, least, length, A, since in rows:
        if t < least:
            where = " ".join(f"{c:g}" for c in problem.via[i].position)
            raise InputError(
                f"waypoint {i + 1} ({where}) cannot be reached by its --via-time {t:g} s: "
                f"it needs at least {least:.2f} s, {length:.3g} m from {since} with the "
                f"speed growing at most at {said_bound(problem.vehicle, A)}")
    bound, d, A = rest_to_rest_bound(problem)
    tf = problem.time.tf_bounds[1]
    if tf < bound:
        flag = "--tf" if problem.time.fixed_tf is not None else "--tf-max"
        raise InputError(
            f"this flight needs more than {bound:.2f} s: {d:.3g} m from rest to rest"
            + (" through the waypoints" if problem.via else "") + " with the speed "
            f"growing at most at {said_bound(problem.vehicle, A)}; {flag} is {tf:g} s")


def _check_end_time(problem: Problem, options: SolveOptions, minimum_time):
    """Refuse a fixed end time shorter than the fastest flight the limits allow
    (``minimum_time(problem, options, guess=)``), before the solve, naming that time
    (checked only where the flatness guess breaks a limit)."""
    tf = problem.time.tf
    if _within_limits(problem, tf):
        return
    check_time_bounds(problem)
    # First on a coarse mesh (cheap): clearly faster than tf, the flight is feasible; the
    # fine mesh's fastest flight from the flatness guess is slow near the limits.  Otherwise
    # the fine one, warm from the coarse, gives the number to refuse with.
    coarse = minimum_time(problem, _diagnosis(options, coarse=True))
    if coarse.solver_converged and coarse.tf_s * (1 + COARSE_MARGIN) < tf:
        return
    fastest = minimum_time(problem, _diagnosis(options),
                           guess=coarse if coarse.solver_converged else None)
    if fastest.solver_converged and fastest.tf_s > tf * (1 + 1e-6):
        a = problem.accel_bound
        raise InputError(
            f"this flight needs at least {fastest.tf_s:.2f} s within the rotor limits "
            f"(w_max {problem.w_max_plan:g} rad/s"
            + (f", |rotor acceleration| <= {a:g} rad/s^2" if a is not None else "")
            + f") and the state bounds; --tf is {tf:g} s")


def most_power_W(problem) -> float:
    """An upper bound [W] of the electrical power: every rotor at the worst of w in [0,
    w_max] and |a| <= the acceleration bound (the power polynomial on a fine grid)."""
    from ..models import dynamics as dyn
    v, a_max = problem.vehicle, problem.accel_bound
    w, a = np.meshgrid(np.linspace(0.0, problem.w_max_plan, 201),
                       np.linspace(-a_max, a_max, 201))
    per_rotor = dyn.rotor_power(w.ravel(), a.ravel(), v.energy)
    return float(v.n_rotors * np.max(per_rotor) + v.energy.avionics_power)


def _check_budget(problem: Problem, options: SolveOptions, minimum_energy):
    """Refuse an energy budget below the flight's least energy
    (``minimum_energy(problem, options)``), before the budget solve (an infeasible budget
    otherwise runs IPOPT to its iteration limit)."""
    budget, t = problem.time.energy_J, problem.time
    pack = getattr(problem.vehicle, "battery", None)
    if pack is not None and budget > pack.energy_J:
        raise InputError(f"the energy budget {budget:g} J is more than "
                         f"{battery_words(problem.vehicle)}")
    most = most_power_W(problem) * t.tf_max if problem.accel_bound is not None else np.inf
    if budget > most:
        raise InputError(
            f"the energy budget {budget:g} J cannot be spent within --tf-max {t.tf_max:g} s: "
            f"at most {most:.0f} J (every rotor at its most power, "
            f"{most / t.tf_max:.0f} W); lower the budget or raise --tf-max")
    least = minimum_energy(problem, options)
    if least.solver_converged and budget < least.energy_J * (1 - 1e-6):
        raise InputError(
            f"this flight needs at least {least.energy_J:.0f} J (its least energy, with "
            f"tf = {least.tf_s:.2f} s); the energy budget is {budget:g} J")


def battery_words(vehicle) -> str:
    """What ``vehicle``'s battery holds, in words: "the battery of 'phantom2' holds:
    207792 J (11.1 V x 18720 A s)"."""
    pack = vehicle.battery
    return (f"the battery of '{vehicle.name}' holds: {pack.energy_J:.0f} J "
            f"({pack.voltage:g} V x {pack.C:g} A s)")


def check_battery(problem, result) -> None:
    """Refuse (InputError) a flight whose least energy (a converged minimum-energy solve,
    ``result``) is more than the vehicle's battery holds, naming both."""
    pack = getattr(problem.vehicle, "battery", None)
    if pack is None or not problem.time.energy_objective or not result.solver_converged:
        return  # (an energy budget's or the fastest flight's energy is not its least)
    if result.energy_J > pack.energy_J:
        raise InputError(f"this flight needs at least {result.energy_J:.0f} J (its least "
                         f"energy in {result.tf_s:.2f} s), more than "
                         f"{battery_words(problem.vehicle)}")


def check_reserve(problem, options: SolveOptions, solve) -> Result | None:
    """Refuse (InputError, both numbers) a flight that cannot keep its battery reserve
    (``--reserve``), before the battery solve: the least energy of the flight without the
    battery terms, on a coarse mesh and trusted ``COARSE_MARGIN`` low, needs at least the
    charge that delivers it at the cells' open-circuit voltage
    (:func:`~drake_energy.problems.battery.check_reserve`).  Returns that flight (a starting
    guess), or None when nothing was solved (no reserve, or no energy objective).  ``solve``
    is a planner's nested solve (``Planner.nested``), passed in (this module comes before
    it)."""
    from ..problems import battery
    plan = getattr(problem, "battery", None)
    if (plan is None or (plan.reserve is None and plan.min_voltage_V is None)
            or not problem.time.energy_objective or _guess_keeps_reserve(problem)):
        return None
    with stage("the least energy without the battery, to check the reserve"):
        least = solve(replace(problem, battery=None), _diagnosis(options, coarse=True),
                      verify=False)
    if least.solver_converged:
        battery.check_reserve(problem, least.energy_J * (1 - COARSE_MARGIN), least.tf_s)
        return least
    return None


def _guess_keeps_reserve(problem) -> bool:
    """Whether the flatness guess already proves the reserve check passes, so that the
    coarse least-energy solve is not needed: where the guess is a flight of the problem (a
    fixed end time, the goal imposed, no waypoints, obstacles or extra terms, the floor and
    geofence kept along its samples, and every limit kept, :func:`_within_limits`), its
    energy is at least the least energy, and at a fixed end time the check's charge only
    grows with the energy."""
    from ..models import dynamics as dyn
    from ..problems import battery
    tf = problem.time.fixed_tf
    world = problem.world.terms(problem)
    if (not isinstance(problem, Problem) or tf is None or problem.via
            or problem.terminal_weight is not None or problem.extra_terms
            or not all(term.linear for term in world) or not _within_limits(problem, tf)):
        return False
    t, x, u = problem.model.flat_guess(problem, tf)
    path = np.asarray(x, float)[:, list(problem.model.position)]
    if any(np.min(term.margins(path)) < 0.0 for term in world):
        return False
    power = battery.electrical_power(problem.vehicle, x, u, regeneration=problem.regeneration,
                                     motor_model=False) - battery.avionics_W(problem.vehicle)
    try:
        battery.check_reserve(problem, float(dyn.cumulative_trapezoid(power, t)[-1]), tf)
    except InputError:
        return False  # not proven: the coarse solve decides
    return True
