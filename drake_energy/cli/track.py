"""``drake-energy track``: a result flown in closed loop (TVLQR) under wind and model error,
once or as a seeded Monte Carlo."""

from __future__ import annotations

import math

from ..core.errors import InputError
from ..core.units import distance
from .common import (VEHICLE_HELP, _finish, _writable, add_disturbance, add_parallel,
                     disturbance, save_figure, say_compiled, study_rows)

DESCRIPTION = ("Track the planned trajectory with a time-varying LQR (the Riccati equations of "
               "Drake's FiniteHorizonLinearQuadraticRegulator on the vehicle model's symbolic "
               "linearisation, integral action, 200 Hz) in a Diagram with the flown vehicle, "
               "rotor limits, motors and energy meter; print planned vs realized energy (the "
               "motors' e*i), terminal and tracking errors, time at a rotor limit, and the flown"
               " path's clearance of the plan's world (a path that breaks the floor, geofence or"
               " an obstacle's clearance by more than 1 mm fails).  --controller mpc re-plans"
               " the rest of the flight from the measured state every --replan-period s and "
               "tracks the latest plan.")


# the re-plans' numeric options: flag, type, metavar, help (after "--controller mpc: ")
REPLAN_OPTIONS = (
    ("--replan-period", float, "S", "seconds of flight between re-plans (default 0.5)"),
    ("--replan-knots", int, "N", "knots of each re-plan (default 31)"),
    ("--replan-budget", float, "S",
     "the delay a re-plan may take [s] (default and at most: the period), in simulated time "
     "unless --replan-clock wall; a re-plan is adopted iff it converged within it, and flown "
     "from its delay on; else the last plan is kept, counted"),
    ("--replan-latency", float, "S",
     "simulated clock: a re-plan's fixed delay [s] (default 0.025)"),
    ("--replan-iteration-cost", float, "S",
     "simulated clock: delay per IPOPT iteration [s] (default 0.005)"),
    ("--replan-margin", float, "M",
     "each re-plan keeps the floor, geofence walls and obstacles' clearance this much further "
     "than the plan [m] (default 0.02: room for the tracking; the flight is checked against "
     "the plan's own world)"),
    ("--replan-rti", int, "N",
     "real-time iterations: at most N IPOPT iterations per re-plan, its last iterate adopted "
     "when it keeps every constraint (default: solve each re-plan to its tolerance)"),
)


def add_arguments(p) -> None:
    """The ``track`` command's arguments."""
    p.add_argument("result", help="result JSON written by solve --out")
    p.add_argument("--vehicle", help=VEHICLE_HELP + " (default: the result's preset)")
    add_disturbance(p)
    p.add_argument("--max-rotor-speed", type=float,
                   help="the flown rotors' speed limit [rad/s] (default: the vehicle's true "
                        "one; solve --headroom plans below it to leave the controller room)")
    p.add_argument("--max-rotor-accel", type=float,
                   help="the flown rotors' acceleration limit [rad/s^2] (default: the plan's)")
    p.add_argument("--controller", choices=("tvlqr", "mpc"), default="tvlqr",
                   help="tvlqr: track the plan; mpc: re-plan the rest of the flight from the "
                        "measured state every --replan-period s (minimum energy to the plan's "
                        "end time, warm-started, one built solver) and track the latest plan")
    for flag, kind, metavar, text in REPLAN_OPTIONS:
        p.add_argument(flag, type=kind, metavar=metavar, help="--controller mpc: " + text)
    p.add_argument("--replan-clock", choices=("simulated", "wall"),
                   help="--controller mpc: a re-plan's delay is simulated (default: "
                        "--replan-latency + iterations x --replan-iteration-cost, the same "
                        "flight on any machine) or its measured wall time (real-time use; "
                        "the flight then depends on the machine's load)")
    p.add_argument("--estimate-wind", action="store_true",
                   help="--controller mpc: estimate a constant wind from the last period's "
                        "acceleration residual and re-plan in it (3D; the vehicle's reference "
                        "drag)")
    p.add_argument("--replan-compile", action="store_true",
                   help="--controller mpc: compile the re-plans' derivative blocks to C, "
                        "kept for this machine as solve --compile's (the same re-plans, each "
                        "iteration cheaper; the first flight of a program structure on a "
                        "machine compiles it first: seconds, minutes for a forward-flight "
                        "vehicle)")
    p.add_argument("--end-tol", type=float, default=0.1, metavar="M",
                   help="success: the flight ends within M metres of the planned end")
    from ..vehicles.params import TUBE_M  # (light: the parser loads no pydrake)
    p.add_argument("--tube", type=float, default=TUBE_M, metavar="M",
                   help="success: the flown path stays within M metres of the planned path "
                        "(the original plan's, also under --controller mpc)")
    p.add_argument("--baseline", action="store_true",
                   help="also fly morbidi2016's sliding-mode baseline to the same goal in the "
                        "same time and disturbance, and compare (3D)")
    _add_monte_carlo(p)
    p.add_argument("--figure", help="--monte-carlo: histogram of energy and terminal error "
                                    "(PNG); else planned vs flown histories (PNG)")
    p.add_argument("--out", help="write the flown flight as a result JSON (replay and plot "
                                 "show it against the plan)")


def _add_monte_carlo(p) -> None:
    """The seeded draws: how many, the spread of the drawn factors, where they run, their
    CSV."""
    p.add_argument("--monte-carlo", type=int, metavar="N",
                   help="fly N seeded draws (seeds --seed ...) in parallel: gusts (--gusts) "
                        "and/or mass and thrust errors (--mass-spread, --thrust-spread)")
    for name in ("mass", "thrust"):  # the factors the Monte Carlo draws
        p.add_argument(f"--{name}-spread", type=float, default=0.0, metavar="S",
                       help=f"--monte-carlo: each draw's {name} factor is --{name}-error x "
                            "(1 + S N(0, 1)) [-]")
    add_parallel(p, what="draws")
    p.add_argument("--csv", help="--monte-carlo: one row per draw to this CSV")


def check(args) -> None:
    """The result file and every number, before pydrake loads."""
    from . import checks as c
    from ..outputs.results import Result
    r = Result.load(args.result)
    from ..problems.benchmark import BenchmarkProblem
    if isinstance(r.problem, dict) and r.problem.get("kind") == BenchmarkProblem.kind:
        raise InputError(f"{args.result}: a {BenchmarkProblem.kind} benchmark result (vehicle "
                         f"'{r.vehicle}', rotor forces as inputs) has no motor model to "
                         "track; track a result of drake-energy solve")
    goal = r.problem.get("goal") if isinstance(r.problem, dict) else None
    c.disturbance(args, dim=len(goal) if isinstance(goal, list) else 3)
    c.positive("--max-rotor-speed", args.max_rotor_speed, "rad/s", hi=1e5)
    c.positive("--max-rotor-accel", args.max_rotor_accel, "rad/s^2", hi=1e7)
    c.positive("--replan-period", args.replan_period, "s", hi=3600.0)
    c.count("re-plan knots (--replan-knots)", args.replan_knots, lo=5, hi=201)  # replan's
    c.positive("--replan-budget", args.replan_budget, "s", hi=3600.0)
    c.positive("--end-tol", args.end_tol, "m", hi=c.MAX_COORDINATE_M)
    _replan_given(args)  # a re-plan flag without --controller mpc
    _light_checks(args)
    c.count("--monte-carlo", args.monte_carlo)
    for name in ("mass", "thrust"):
        c.nonnegative(f"--{name}-spread", getattr(args, f"{name}_spread"), hi=10.0)
    c.parallel(args)
    if args.monte_carlo is not None and not args.csv:
        raise InputError("--monte-carlo writes its draws to --csv FILE")
    if args.monte_carlo is None:  # else flown once, the flag silently without effect
        given = [flag for flag, on in (
            ("--mass-spread", args.mass_spread), ("--thrust-spread", args.thrust_spread),
            ("--csv", args.csv), ("--workers", args.workers),
            ("--dask-scheduler", args.dask_scheduler)) if on]
        if given:
            raise InputError(f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} for "
                             "--monte-carlo N (the seeded draws); one flight has none")
    if args.monte_carlo is not None and args.baseline:
        raise InputError("--baseline flies one flight beside the tracked one; not with "
                         "--monte-carlo")
    for path, flag in ((args.out, "--out"), (args.csv, "--csv"), (args.figure, "--figure")):
        _writable(path, flag)  # last: a refused command creates no folder


def run(args) -> int:
    from ..outputs.results import Result
    from ..flight.tracking import summary, track
    r = Result.load(args.result)
    for path, flag in ((args.out, "--out"), (args.csv, "--csv"), (args.figure, "--figure")):
        _writable(path, flag)
    from ..flight.tracking import planned_problem
    try:  # the plan's problem read back before any work: a damaged file is refused first
        problem = planned_problem(r, args.vehicle)
        planned = problem.vehicle
    except InputError as e:
        raise InputError(f"{args.result}: its problem cannot be read back: {e}") from None
    d = disturbance(args)
    limits = dict(w_max=args.max_rotor_speed, max_rotor_accel=args.max_rotor_accel,
                  **_controller(args))
    _warn_if_riding(r, args)
    if args.monte_carlo is not None:
        return _monte_carlo(args, r, d, limits)
    if args.baseline:  # refused before the flight, not after it
        from ..models import require
        require(planned, "baseline", "--baseline")
    from ..core.progress import checkpoint
    from .signals import NO_RESULT, say_on_interrupt
    if args.out:
        say_on_interrupt(f"{NO_RESULT}nothing written to --out {args.out}")
    flown = track(r, d, vehicle=args.vehicle, end_tol=args.end_tol, tube=args.tube,
                  **limits)
    checkpoint()  # a press that C code swallowed: an interrupted flight has no summary
    _pack(flown, problem, d)
    print(summary(flown))
    say_compiled("--replan-compile", args.replan_compile, flown.extra,
                 "replan_compiled_blocks")
    if flown.battery:
        from .report import _battery_lines
        print("\n".join(_battery_lines(flown.battery)))
    if args.baseline:
        from ..core.progress import stage
        with stage("the sliding-mode baseline, same disturbance"):
            comparison = _baseline_comparison(r, d, flown, args.vehicle)
        print(comparison)
    if args.figure:
        from ..outputs.plots import plot_tracking
        save_figure(plot_tracking(flown), args.figure)
    return _finish(args, flown, _failure(flown))


def _warn_if_riding(r, args) -> None:
    """One line on stderr before the flight when the plan rides the flown rotor limits for
    most of it (:func:`~drake_energy.flight.tracking.limit_warning`); the flight then flies
    as asked."""
    import sys

    from ..flight.tracking import limit_warning
    line = limit_warning(r, args.vehicle, args.max_rotor_speed, args.max_rotor_accel)
    if line:
        print(f"warning: {line}", file=sys.stderr, flush=True)


def _pack(flown, problem, d) -> None:
    """The flown flight's pack, where the plan has a battery plan or its vehicle a [battery]
    circuit: ``problems.battery.flown_pack`` -- the computation of the verification's
    replay -- along the flown states and applied rotor accelerations of the vehicle that
    flew (``d``'s errors applied), from the plan's starting charge; the block in
    ``flown.battery``, with the plan's ``--min-voltage`` and ``--reserve`` beside it (the
    summary says when the flown pack went below them: the plan keeps them, a flight that
    strays from it may not).  A pack with neither (the KiBaM alone, the papers' vehicles)
    has no line, as in ``solve``."""
    from ..problems.battery import battery_block, flown_pack, pack
    b = getattr(problem.vehicle, "battery", None)
    if b is None or (problem.battery is None and not b.R_internal):
        return
    circuit = flown_pack(problem, flown.t, flown.x, flown.u, vehicle=d.flown(problem.vehicle))
    flown.battery = battery_block(circuit, pack(problem))
    plan = problem.battery  # the plan's own terms, against which the flown pack is said
    if plan is not None and plan.min_voltage_V is not None:
        from ..problems.battery import min_voltage_slack
        from ..verification.verify import Tolerances
        flown.battery.update(plan_min_voltage_V=plan.min_voltage_V,
                             plan_min_voltage_slack_V=min_voltage_slack(problem, Tolerances()))
    if plan is not None and plan.reserve is not None:
        flown.battery["plan_reserve_pct"] = 100.0 * plan.reserve


# ReplanSettings' fields and the flags that set them (the argument: the flag's name)
REPLAN_FLAGS = (("period", "--replan-period"), ("knots", "--replan-knots"),
                ("time_budget_s", "--replan-budget"), ("clock", "--replan-clock"),
                ("latency_s", "--replan-latency"),
                ("iteration_cost_s", "--replan-iteration-cost"),
                ("world_margin_m", "--replan-margin"), ("rti_iterations", "--replan-rti"),
                ("estimate_wind", "--estimate-wind"), ("compiled", "--replan-compile"))


def _replan_given(args) -> dict:
    """The ReplanSettings fields the flags give; refused without --controller mpc."""
    values = {flag: getattr(args, flag[2:].replace("-", "_")) for _, flag in REPLAN_FLAGS}
    for switch in ("--estimate-wind", "--replan-compile"):  # switches: set or not
        values[switch] = values[switch] or None
    given = {name: values[flag] for name, flag in REPLAN_FLAGS if values[flag] is not None}
    if args.controller != "mpc" and given:
        flag = dict(REPLAN_FLAGS)[next(iter(given))]
        raise InputError(f"{flag} is for --controller mpc")
    return given


def _light_checks(args) -> None:
    """What ``ReplanSettings`` and ``tracking.track`` refuse, said in their words before
    pydrake loads (their modules import it: a refusal took 3 s at load 9, the others 1 s);
    they check again for Python callers."""
    def finite(v):
        return isinstance(v, (int, float)) and math.isfinite(v)
    if args.replan_iteration_cost is not None and not (
            finite(args.replan_iteration_cost) and args.replan_iteration_cost > 0):
        raise InputError("--replan-iteration-cost must be a positive number of seconds, got "
                         f"{args.replan_iteration_cost}")
    if args.replan_margin is not None and not (finite(args.replan_margin)
                                               and 0 <= args.replan_margin <= 1):
        raise InputError("--replan-margin must be a number of metres from 0 to 1, got "
                         f"{args.replan_margin}")
    if args.replan_latency is not None and not (finite(args.replan_latency)
                                                and args.replan_latency >= 0):
        raise InputError("--replan-latency must be a number of seconds >= 0, got "
                         f"{args.replan_latency}")
    if args.replan_rti is not None and not 1 <= args.replan_rti <= 1000:
        raise InputError("--replan-rti must be a number of IPOPT iterations from 1 to 1000, "
                         f"got {args.replan_rti}")
    if not (finite(args.tube) and args.tube > 0):
        raise InputError(f"the tube radius (--tube) must be a positive number of metres, got "
                         f"{args.tube!r}")


def _controller(args) -> dict:
    """track()'s controller and re-plan settings from the flags (the ones not given: the
    defaults of ReplanSettings)."""
    given = _replan_given(args)
    if args.controller != "mpc":
        return dict(controller=args.controller)
    from ..flight.replan import ReplanSettings
    return dict(controller="mpc", replan=ReplanSettings(**given))


def _failure(flown) -> str:
    """Why a tracked flight failed, in one line: the world term its path breaks (which, by
    how much, when), else how far from the planned end it ends."""
    e = flown.extra
    if e.get("integration_stopped"):
        return f"the tracked flight failed: {e['integration_stopped']}"
    if e.get("flown_world_breach"):
        return f"the tracked flight breaks the world: {e['flown_world_breach']}"
    if e.get("flown_tube_breach"):
        return f"the tracked flight strays: {e['flown_tube_breach']}"
    return f"the tracked flight ends {e['terminal_error_m']:.3f} m from the planned end"


def _baseline_comparison(r, d, flown, vehicle) -> str:
    """The sliding-mode baseline under the same disturbance, to the same goal, in the same
    time: its energy and end error against the tracked optimum."""
    from ..flight.baseline import simulate_baseline
    from ..flight.tracking import planned_vehicle
    from ..models import require
    p = r.problem
    planned = planned_vehicle(r, vehicle)
    require(planned, "baseline", "--baseline")
    b = simulate_baseline(planned, tuple(p["goal"]), tf=r.tf_s,
                          psi_d=p.get("goal_yaw", 0.0), disturbance=d)
    err = b.verification["terminal_position_error_m"]
    saved = b.energy_J - flown.energy_J
    return (f"baseline       sliding mode, same disturbance: {b.energy_J:.2f} J, ends "
            f"{distance(err)} from the goal\n"
            f"saving         {saved:.2f} J ({100 * saved / b.energy_J:.2f} %) by the "
            "optimal trajectory + tracking")


def _monte_carlo(args, r, d, limits) -> int:
    from ..apps.sweep import MC_COLUMNS, monte_carlo
    rows = study_rows(lambda: monte_carlo(
        r, d, args.monte_carlo, vehicle=args.vehicle, workers=args.workers,
        dask_scheduler=args.dask_scheduler, mass_spread=args.mass_spread,
        thrust_spread=args.thrust_spread, end_tol=args.end_tol, tube=args.tube, **limits), args.csv,
        MC_COLUMNS, "draws")
    flown = [row for row in rows if row.get("realized_energy_J") is not None]
    ok = sum(row["success"] for row in rows)
    near = sum(row.get("terminal_error_m") is not None
               and row["terminal_error_m"] <= args.end_tol for row in rows)
    print(f"wrote {args.csv}: {len(rows)} draws, {near} within {args.end_tol:g} m of the end, "
          f"{ok} succeeded (within it and clear of the plan's world)")
    if flown:
        e = [row["realized_energy_J"] for row in flown]
        t = [row["terminal_error_m"] for row in flown]
        mean = sum(e) / len(e)
        sd = math.sqrt(sum((v - mean) ** 2 for v in e) / max(1, len(e) - 1))
        print(f"energy         planned {flown[0]['planned_energy_J']:.2f} J, realized "
              f"{mean:.2f} +- {sd:.2f} J (min {min(e):.2f}, max {max(e):.2f})\n"
              f"end error      mean {distance(sum(t) / len(t))}, max {distance(max(t))}")
    if args.figure:
        from ..outputs.plots import plot_monte_carlo
        save_figure(plot_monte_carlo(rows), args.figure)
    return 0 if ok == len(rows) else 1
