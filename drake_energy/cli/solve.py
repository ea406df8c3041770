"""``drake-energy solve``: one trajectory problem, solved, verified and summarized."""

from __future__ import annotations

from ..core.errors import InputError
from .common import (_finish, _Progress, _writable, add_parallel, add_tolerances, add_vehicle,
                     say_compiled, tolerances)
from . import checks
from .problem import INPUT_METHODS, build_problem, chosen_method
from .report import mesh_table, summary, thrust_torque_summary

DESCRIPTION = ("Solve a hover-to-hover flight. With no --goal this is morbidi2016 scenario 1: "
               "Phantom 2 from the origin to [4, 5, 6] m, yaw pi/4 rad, tf = 20 s, 101 knots. "
               "A planar vehicle (planar-morbidi2021) takes 2D positions X Z; without --goal "
               "it flies morbidi2021 Case 1 (A -> B, T = 2.2 s).")


# solvers.SOLVERS, each with what it is for --solver's help (named here so that the parser
# does not import the solvers, which load pydrake; a test keeps the two the same)
SOLVER_HELP = {"ipopt": "IPOPT with exact second derivatives (CasADi)",
               "drake-ipopt": "Drake's IpoptSolver (limited-memory Hessian)",
               "snopt": "Drake's SNOPT where the build has it"}


def add_arguments(p) -> None:
    """The ``solve`` command's arguments, in the order ``--help`` lists them."""
    for add in (_add_mission, _add_time, _add_mesh, _add_flight_model, _add_battery,
                _add_world, _add_method, _add_studies, _add_run):
        add(p)


def _add_mission(p) -> None:
    """The vehicle and the flight: start, goal, waypoints, yaw."""
    add_vehicle(p, default="phantom2")
    p.add_argument("--start", type=float, nargs="+", metavar="C",
                   help="start position [m]: X Y Z (planar: X Z); default the origin")
    p.add_argument("--goal", type=float, nargs="+", metavar="C",
                   help="goal position [m]: X Y Z (planar: X Z) (default: scenario 1, "
                        "[4 5 6] with yaw pi/4)")
    p.add_argument("--via", type=float, nargs="+", action="append", default=[], metavar="C",
                   help="a waypoint [m] the flight passes through, X Y Z (planar: X Z); "
                        "repeat for more, in order")
    p.add_argument("--via-time", type=float, nargs="+", metavar="S",
                   help="the waypoints' passing times [s], one per --via (default: free)")
    p.add_argument("--via-stop", action="store_true",
                   help="come to rest at each waypoint (default: fly through)")
    p.add_argument("--start-yaw", type=float, help="start yaw [rad] (default 0)")
    p.add_argument("--goal-yaw", type=float, help="goal yaw [rad] (default 0; pi/4 without "
                   "--goal)")


def _add_time(p) -> None:
    """The end time: fixed, free, minimum, or fixed energy (morbidi2016 eq. 12)."""
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--tf", type=float, help="fixed end time [s] (default 20)")
    mode.add_argument("--free-time", action="store_true",
                      help="minimum energy with free end time in [--tf-min, --tf-max]")
    mode.add_argument("--min-time", action="store_true",
                      help="the fastest flight within the rotor and state limits, end time in "
                           "[--tf-min, --tf-max]")
    mode.add_argument("--energy-budget", type=float, metavar="J",
                      help="fixed energy E_tot [J]: minimize int(eta + w a'a) dt, free end "
                           "time (morbidi2016 eq. 12)")
    mode.add_argument("--max-range", action="store_true",
                      help="fly as far as the battery allows along --heading, down to "
                           "--reserve: hover to hover, free end position and time (needs the "
                           "vehicle's [battery]; drag: --drag, else its reference drag)")
    p.add_argument("--heading", type=float, metavar="DEG",
                   help="with --max-range: direction of the flight, from +x towards +y [deg] "
                        "(default 0)")
    # None when not given (the defaults: problem.TIME_DEFAULTS), so that a flag the time
    # mode asked does not use is refused (problem.flag_conflicts), not ignored
    p.add_argument("--tf-min", type=float, help="with --free-time, --min-time or "
                   "--energy-budget: lower end-time bound [s] (default 0.5)")
    p.add_argument("--tf-max", type=float, help="with --free-time, --min-time or "
                   "--energy-budget: upper end-time bound [s] (default 60)")
    p.add_argument("--eta", type=float,
                   help="weight on time with --energy-budget (default 1)")
    p.add_argument("--effort-weight", type=float,
                   help="Q = w I on rotor accelerations with --energy-budget [s^4/rad^2] "
                        "(default 0)")


def _add_mesh(p) -> None:
    """The knots, the mesh refinement and the verification's accuracy."""
    p.add_argument("--knots", type=int, default=101,
                   help="knots of the starting mesh (N - 1 intervals); intervals too coarse "
                        "for --defect-tol are split until the result verifies")
    p.add_argument("--max-knots", type=int, default=None,
                   help=f"the mesh refinement stops before exceeding this many knots "
                        f"(default {checks.DEFAULT_MAX_KNOTS}, or --knots if more)")
    add_tolerances(p)


def _add_flight_model(p) -> None:
    """Rotor and state bounds, regeneration, drag and wind."""
    p.add_argument("--max-rotor-accel", type=float,
                   help="bound on |rotor acceleration| [rad/s^2] (default: none)")
    p.add_argument("--max-rotor-speed", type=float,
                   help="bound on rotor speed [rad/s] (default: the preset's w_max)")
    p.add_argument("--headroom", type=float, metavar="PCT",
                   help="plan this many percent below the rotor-speed limit and the "
                        "rotor-acceleration limit, so that a tracking controller has "
                        "authority left (track flies with the true limits; default 0)")
    p.add_argument("--no-regen", action="store_true",
                   help="the motor drives cannot return braking energy: count each motor's "
                        "e*i only where positive (default: net e*i, as the papers)")
    p.add_argument("--drag", type=float, nargs=3, metavar=("BX", "BY", "BZ"),
                   help="3D: linear drag along the body x, y, z axes [1/s] (default none; "
                        "morbidi2021's planar vehicle uses 0.3)")
    p.add_argument("--wind", type=float, nargs=3, metavar=("VX", "VY", "VZ"),
                   help="3D: constant wind, world frame [m/s] (acts through --drag)")
    p.add_argument("--power-model", choices=["static", "forward-flight"], default=None,
                   help="the power model (default: the vehicle file's power_model): static "
                        "(eq. 7 of the rotor speeds) or forward-flight (models/aero.py: "
                        "momentum theory at the airspeed)")
    p.add_argument("--state-bound", nargs=3, action="append", default=[],
                   metavar=("NAME", "LO", "HI"), help="bound a state, e.g. vx -10 10 (SI)")


def _add_battery(p) -> None:
    """The pack in the plan (problems.battery): reserve, least voltage, start charge, and
    the charge drawn as the objective."""
    p.add_argument("--reserve", type=float, metavar="PCT",
                   help="keep at least PCT %% of the pack's charge at the end (the vehicle "
                        "file's [battery]: its circuit, R_internal, an RC pair); with "
                        "--max-range, the charge the farthest flight leaves (default 0)")
    p.add_argument("--min-voltage", type=float, metavar="V",
                   help="the pack's terminal voltage under load stays >= V [V] all along")
    p.add_argument("--battery-soc", type=float, metavar="PCT",
                   help="the pack's charge at the start [%%] (default: the file's soc0, "
                        "else 100)")
    p.add_argument("--minimize", default="energy", choices=["energy", "battery-charge"],
                   help="the objective: the motors' energy (default), or the charge drawn "
                        "from the pack [A s] (its internal losses and sag count)")


def _add_world(p) -> None:
    """The world: floor, geofence, obstacles, clearance, scene files."""
    p.add_argument("--scene", metavar="FILE",
                   help="the world from a file: a TOML scene (see drake_energy/scenes/*.toml; "
                        "shipped: poles, courtyard) or an SDFormat/URDF file whose collision "
                        "geometry is the obstacles; the flags below add to it")
    p.add_argument("--floor", metavar="Z",
                   help="the ground: z >= Z [m] for the vehicle's centre, or 'none' (default "
                        "0, or the scene's)")
    p.add_argument("--geofence", type=float, nargs="+", metavar="B",
                   help="stay inside XMIN XMAX YMIN YMAX ZMIN ZMAX [m] (planar: XMIN XMAX "
                        "ZMIN ZMAX), --clearance from each wall")
    p.add_argument("--obstacle", nargs="+", action="append", default=[], metavar="A",
                   help="an obstacle [m, rad], repeatable: sphere X Y Z R | box CX CY CZ SX SY "
                        "SZ [YAW] (centre, full sides, yaw about z) | cylinder X Y R ZMIN ZMAX "
                        "(vertical); planar: sphere X Z R | box CX CZ SX SZ")
    p.add_argument("--clearance", type=float, metavar="M",
                   help="least distance [m] from the vehicle's centre to any obstacle and "
                        "geofence wall (default: the vehicle's radius + 0.1 m)")
    from ..apps.routes import DEFAULT_ROUTES
    p.add_argument("--routes", type=int, metavar="N",
                   help="solve along up to N candidate routes that pass the obstacles on "
                        "different sides, in parallel, and keep the lowest verified energy; "
                        f"1: the shortest route only (default {DEFAULT_ROUTES})")
    add_parallel(p, what="candidate routes' solves")


def _add_method(p) -> None:
    """The inputs, the solver and the method, with the planar and indirect options."""
    p.add_argument("--inputs", default="rotor-accel", choices=["rotor-accel", *INPUT_METHODS],
                   help="rotor accelerations (16 states, OCP-I) or thrust and torques "
                        "(12 states, ganchaudhuri OCP-II, free time only)")
    p.add_argument("--attitude", default="euler", choices=["euler", "quaternion"],
                   help="3D attitude: roll, pitch, yaw (morbidi2016 eq. 4, 16 states) or the "
                        "full rigid body with a unit quaternion and body rates (17 states, "
                        "any attitude: flips)")
    p.add_argument("--solver", default="ipopt", choices=list(SOLVER_HELP), help="; ".join(
        f"{name}: {text}" for name, text in SOLVER_HELP.items()))
    from ..pipeline.methods import METHODS
    methods = [m for m in METHODS.values() if m.name not in INPUT_METHODS]
    p.add_argument("--method", default="collocation", choices=[m.name for m in methods],
                   help="; ".join(f"{m.name}: {m.title}" for m in methods))
    p.add_argument("--terminal-weight", type=float, default=None,
                   help="planar: alpha of the terminal penalty alpha ||x(T) - x_T||^2 [J] "
                        "(default: 4e5, morbidi2021 Sect. VI)")
    p.add_argument("--hard-terminal", action="store_true",
                   help="planar: impose x(T) = x_T (position, velocity, pitch rate) as "
                        "constraints instead of the penalty")
    p.add_argument("--terminal-hover", action="store_true",
                   help="planar: also end level with the rotors at hover speed (the paper "
                        "leaves pitch and rotor speeds free, so the optimum may spin the "
                        "rotors down and regenerate)")
    p.add_argument("--indirect-steps", type=int, default=100,
                   help="--method indirect: RK4 steps (control samples)")
    p.add_argument("--step-rule", default="bb", choices=["bb", "paper"],
                   help="--method indirect: Barzilai-Borwein trial steps with a non-monotone "
                        "test (bb), or the paper's carried-over shrinking steps (paper)")


def _add_studies(p) -> None:
    """What else is computed besides the solve: each flag's help says it after "also"."""
    for flag, also in (
            ("--battery", "run the KiBaM battery (the vehicle file's [battery]; else the "
                          "Phantom 2's C = 18720 A s, gamma = 0.85, k = 4.5e-5 Hz)"),
            ("--mesh-study", "solve on (N+1)/2 and 2N-1 knots and print how the energy "
                             "settles")):
        p.add_argument(flag, action="store_true", help="also " + also)


def _add_run(p) -> None:
    """The solver's caps and log, and the result file."""
    p.add_argument("--compile", action="store_true",
                   help="compile the solver's derivative blocks to C (with --solver ipopt; "
                        "$CC, else cc; kept for this machine in $DRAKE_ENERGY_CACHE, default "
                        "~/.cache/drake_energy): the same iterations and result, each "
                        "iteration cheaper; each new program structure compiles first, "
                        "seconds, minutes for a forward-flight vehicle (the m100: ~3 min)")
    p.add_argument("--max-iter", type=int, metavar="N",
                   help="cap on the solver's iterations in all: every solve the command "
                        "runs (retries, coarse meshes, refinement, candidate routes) "
                        "spends from the N (default: 3000 per solve, no total)")
    p.add_argument("--time-limit", type=float, metavar="S",
                   help="the command's wall-time budget [s]: every solve it runs "
                        "(retries, coarse meshes, refinement, screens, candidate routes) "
                        "gets what is left of it; a result it stops is not a success, "
                        "and building the program and verifying the last iterate run on "
                        "after it (their times said beside the stop) (default: none, "
                        "results never depend on the clock)")
    p.add_argument("--verbose", action="store_true",
                   help="print the program's units (the scaling) and stream the solver's "
                        "iteration log (IPOPT's) to stderr")
    p.add_argument("--out", help="write the result JSON here (its folder is created; written "
                                 "also when the solve fails or is interrupted, marked "
                                 "success: false)")


def check(args) -> None:
    """Every refusal that needs no solver: the numbers (``checks``), the vehicle file, the
    time mode, the scene file and the obstacles, before pydrake and CasADi load."""
    from . import checks as c
    from ..vehicles.params import PlanarVehicle
    from ..vehicles.files import get_vehicle
    from .problem import PLANAR_DEFAULT, _time_mode, _world, flag_conflicts
    vehicle = get_vehicle(args.vehicle, mass=args.mass)  # the file read, its values checked
    planar = isinstance(vehicle, PlanarVehicle)
    least, why = least_knots(vehicle, args)
    c.count("knots (--knots)", args.knots, lo=least, hi=c.MAX_KNOTS, note=(
        f" ({why}; accuracy comes from the defect tolerance, --defect-tol: the mesh is "
        "refined where it needs to be)"))
    c.count("--max-knots", args.max_knots, lo=least, hi=c.MAX_KNOTS)
    if args.max_knots is not None and args.max_knots < args.knots:
        raise InputError(f"--max-knots ({args.max_knots}) must be at least --knots "
                         f"({args.knots}): the refinement only adds knots")
    c.count("--max-iter", args.max_iter, hi=c.MAX_ITERATIONS)
    c.count("--indirect-steps", args.indirect_steps, lo=2, hi=c.MAX_COUNT)
    c.parallel(args)
    c.positive("--time-limit", args.time_limit, "s")
    for flag, value in (("--defect-tol", args.defect_tol), ("--end-tol", args.end_tol)):
        c.positive(flag, value, "m", hi=c.MAX_COORDINATE_M)
    c.positive("--max-rotor-speed", args.max_rotor_speed, "rad/s", hi=1e5)
    c.positive("--max-rotor-accel", args.max_rotor_accel, "rad/s^2", hi=1e7)
    c.number("--headroom", args.headroom, lo=0.0, hi=90.0, unit="%")
    c.nonnegative("--eta", args.eta, hi=1e9)
    c.nonnegative("--effort-weight", args.effort_weight, "s^4/rad^2", hi=1e9)
    c.positive("--terminal-weight", args.terminal_weight, "J", hi=1e15)
    c.nonnegative("--clearance", args.clearance, "m", hi=c.MAX_COORDINATE_M)
    c.speeds("--wind", args.wind)
    for v in args.drag or ():
        c.nonnegative("--drag", v, "1/s", hi=1e3)
    for flag in ("--start-yaw", "--goal-yaw"):
        c.yaw(flag, getattr(args, flag[2:].replace("-", "_")))
    c.coordinates("--start", args.start)
    c.coordinates("--goal", args.goal)
    for point in args.via:
        c.coordinates("--via", point)
    for t in args.via_time or ():
        c.positive("--via-time", t, "s", hi=3600.0)
    c.coordinates("--geofence", args.geofence)
    for name, lo, hi in args.state_bound:
        _check_state_bound(name, lo, hi)
    c.number("--heading", args.heading, lo=-360.0, hi=360.0, unit="deg", what="angle")
    dim = 2 if planar else 3
    for flag, points in (("--start", [args.start]), ("--goal", [args.goal]),
                         ("--via", args.via)):
        for point in points:
            if point is not None and len(point) != dim:
                raise InputError(f"{flag} takes {dim} coordinates "
                                 f"{'X Z' if planar else 'X Y Z'} [m] for vehicle "
                                 f"'{vehicle.name}', got {len(point)}: "
                                 + " ".join(c._say(v) for v in point))
    flag_conflicts(args, planar=planar, name=vehicle.name)
    if args.via_time is not None and len(args.via_time) != len(args.via):
        raise InputError(f"--via-time needs one time per --via: {len(args.via)} waypoints, "
                         f"{len(args.via_time)} times")
    args.routes_default = args.routes is None  # the routes line says "default", not "asked"
    if args.routes_default:
        from ..apps.routes import DEFAULT_ROUTES
        args.routes = DEFAULT_ROUTES
    if args.routes < 1:  # (apps.routes says so too, for Python callers)
        raise InputError(f"--routes must be an integer >= 1, got {args.routes}")
    _time_mode(args, default_tf=PLANAR_DEFAULT["tf"] if planar else 20.0)
    _world(args, 2 if planar else 3)  # the scene file and the obstacles
    _writable(args.out, "--out")  # last: a refused command creates no folder


def least_knots(vehicle, args) -> tuple:
    """(the fewest knots a solve can work with, why): the flight needs more inputs than the
    rows its end fixes (its start fixes the first knot's states; each interval's defects
    fix the next knot's), i.e. knots x inputs > end rows -- fewer, and the program is
    overconstrained (CasADi says so, IPOPT fails).  Measured: scenario 1 solves and
    verifies from 5 knots, 4 is square and fails; the planar vehicle with --hard-terminal
    from 3."""
    from ..vehicles.files import STATE_NAMES
    from ..vehicles.params import PlanarVehicle
    inputs, chosen = vehicle.n_rotors, chosen_method(args)
    if isinstance(vehicle, PlanarVehicle):
        if not args.hard_terminal:
            return 2, "a terminal penalty fixes no end row"
        end = len(STATE_NAMES["planar"]) if args.terminal_hover else 5
        what = "every state" if args.terminal_hover else "position, velocity, pitch rate"
    else:
        end, what = len(STATE_NAMES["quadrotor3d"]), "hover: every state"
        if not chosen.rotor_states:  # thrust and 3 torques as inputs, no rotor speeds
            end, inputs = end - vehicle.n_rotors, 4
    least = max(2, end // inputs + 1)
    return least, (f"the end fixes {end} rows ({what}), which the {inputs} inputs a knot "
                   f"must outnumber")


def _check_state_bound(name: str, lo: str, hi: str) -> None:
    """--state-bound NAME LO HI: numbers (infinite allowed: no bound that side), LO < HI."""
    try:
        low, high = float(lo), float(hi)
    except ValueError:
        raise InputError(f"--state-bound {name} {lo} {hi}: bounds must be numbers") from None
    if low != low or high != high or not low < high:
        raise InputError(f"--state-bound {name} {lo} {hi}: needs numbers LO < HI (inf for no "
                         "bound on a side)")


def run(args) -> int:
    from ..pipeline import solve
    from ..verification.verify import battery_summary

    problem, options = build_problem(args)
    chosen = chosen_method(args)
    _writable(args.out, "--out")
    if args.battery and not chosen.rotor_states:
        raise InputError(f"--battery needs rotor states; not available with {chosen.option}")
    if args.battery and problem.vehicle.motor is None:  # say so before solving, not after
        raise InputError(f"--battery needs motor constants; vehicle '{problem.vehicle.name}' "
                         "is given by energy coefficients only")
    if args.battery:  # the pack modelled: the same rule as every other use of it
        from ..performance.endurance import check_pack_hovers
        check_pack_hovers(problem.vehicle, _studied_pack(problem))
    if args.no_regen and not chosen.direct:
        raise InputError("--no-regen is for the rotor-acceleration transcription (--method "
                         "collocation or transcription, --inputs rotor-accel)")
    if args.out:  # a press before a result exists (building the program, a pre-solve's
        from .signals import NO_RESULT, say_on_interrupt  # bookkeeping): none is written
        say_on_interrupt(f"{NO_RESULT}nothing written to --out {args.out}")
    if args.verbose and chosen.direct:
        _print_scaling(problem, options)
    if not chosen.rotor_states:  # its rotors recovered after the solve: said apart
        return _solve_recovered(args, problem, options, chosen)
    if chosen.name in METHOD_OPTIONS:  # through the method registry, as every method
        from dataclasses import replace
        options = replace(options, method_options=METHOD_OPTIONS[chosen.name](args))
    if chosen.direct and (args.routes != 1 or args.dask_scheduler):
        from ..apps.routes import solve_routes
        result = solve_routes(problem, options, routes=args.routes, tolerances=tolerances(args),
                              workers=args.workers, dask_scheduler=args.dask_scheduler,
                              progress=_Progress())
        if "route_choice" in result.extra:
            result.extra["route_choice"]["default"] = args.routes_default
    else:
        result = solve(problem, options, tolerances=tolerances(args), method=chosen.name,
                       progress=_Progress())
    if args.battery and result.solver_converged:
        result.battery = {**(result.battery or {}),
                          **battery_summary(result, problem.vehicle, _studied_pack(problem))}
        _check_motor_voltage(result, tolerances(args))
    print(summary(result))
    say_compiled("--compile", options.compiled, result.extra, "compiled_blocks")
    if problem.time.energy_budget_J is not None and result.solver_converged:
        print(_budget_line(problem, options, result))
    from ..problems.modes import MaxRange
    if isinstance(problem.time, MaxRange):
        print(_range_line(problem, result))
    if args.mesh_study and not chosen.direct:
        raise InputError("--mesh-study is for the direct methods (collocation, transcription)")
    if args.mesh_study:
        from ..pipeline import mesh_study
        n = options.knots
        rows = mesh_study(problem, knots=((n + 1) // 2, n, 2 * n - 1), options=options,
                          known={n: result})
        result.extra["mesh_study"] = rows
        print(mesh_table(rows))
    return _finish(args, result, "" if result.success else _why_failed(problem, result))


def _check_motor_voltage(result, tol) -> None:
    """The --battery study's pack, as a battery plan's: motors that need more than its
    terminal voltage fail the check ``motor_voltage`` (``problems.battery.
    motor_voltage_check``), and the result is no success."""
    from ..problems.battery import motor_voltage_check
    fields, check = motor_voltage_check(result.battery, tol)
    if not check or not result.verification:
        return
    v = result.verification
    v.update(fields)
    v["checks"] = {**v.get("checks", {}), **check}
    v["passed"] = bool(v.get("passed")) and all(check.values())
    result.success = bool(result.success) and v["passed"]


def _studied_pack(problem):
    """The pack ``--battery`` runs: the vehicle file's, else scenario 1's (the Phantom 2's)."""
    from ..apps.scenarios import SCENARIO1_BATTERY
    return getattr(problem.vehicle, "battery", None) or SCENARIO1_BATTERY


def _print_scaling(problem, options) -> None:
    """--verbose: the program's units (``Transcription.scaling``, from the vehicle and the
    mission) on stderr, before IPOPT's log; a refined mesh computes its own interval."""
    import sys

    from ..transcription.scaling import scaling_for
    scaling = scaling_for(problem, options.knots)
    print(f"scaling ({options.knots} knots; value_SI = scaled x unit):", file=sys.stderr)
    for label, value in scaling.describe():
        print(f"  {label:26s} {value}", file=sys.stderr)


def _budget_line(problem, options, result) -> str:
    """An energy budget is spent exactly (morbidi2016 eq. 12, x17(tf) = E_tot); say so, and
    name the fastest flight (--min-time), which may need less."""
    from ..pipeline import minimum_time
    spent = result.verification.get("energy_resimulated_J", result.energy_J)
    line = (f"budget         {problem.time.energy_J:g} J spent exactly, as morbidi2016 eq. (12) "
            f"asks (re-simulated {spent:.1f} J)")
    if options.time_limit_s is not None:  # the command's wall budget went to the flight
        return line
    if options.iteration_budget is not None:  # the fastest flight spends what is left
        from dataclasses import replace
        left = options.iteration_budget - result.extra.get("iterations_total", 0)
        if left <= 0:
            return line
        options = replace(options, iteration_budget=left)
    fastest = minimum_time(problem, options)
    if fastest.solver_converged and fastest.energy_J < problem.time.energy_J:
        line += (f"; the fastest flight (--min-time) takes {fastest.tf_s:.2f} s on "
                 f"{fastest.energy_J:.0f} J")
    return line


def _range_line(problem, result) -> str:
    """The range flown against steady flight at the best-range speed on the same energy
    (:mod:`drake_energy.performance.endurance`)."""
    from ..performance.endurance import endurance
    v, t = result.verification, problem.time
    nan = float("nan")
    steady = endurance(problem.vehicle, reserve_pct=t.reserve_pct)
    cruise = t.energy_J * steady.best_range_speed_m_s / steady.best_range_power_W
    return (f"range          {v.get('range_m', nan):.1f} m along {t.heading_deg:g} deg "
            f"(replay {v.get('range_replay_m', nan):.1f} m) on "
            f"{v.get('energy_spent_J', nan):.0f} J of {t.energy_J:.0f} J; steady flight at "
            f"the best-range {steady.best_range_speed_m_s:.2f} m/s goes {cruise:.1f} m on it")


def _why_failed(problem, result) -> str:
    """The error line's reason: no convergence or a failed verification, and what to try."""
    converged = result.solver_converged
    why = ("the solver did not converge" if not converged
           else "the verification disagrees with the solver")
    why += f" (status {result.solver_status})"
    if result.extra.get("refinement_stopped"):
        why += (f"; the mesh is too coarse for the accuracy and "
                f"{result.extra['refinement_stopped']} (raise --max-knots or loosen "
                "--defect-tol)")
    checks = result.verification.get("checks", {})
    if result.extra.get("interrupted"):
        why = "interrupted (Ctrl-C): the last iterate is kept, unverified"
    elif result.extra.get("budget_reached") == "iterations":
        why = (f"the iteration limit was reached (--max-iter): {_spent(result)} (status "
               f"{result.solver_status}); raise --max-iter or drop it")
    elif result.stopped_by_time or result.extra.get("budget_reached") == "time":
        from .report import after_the_limit
        why = (f"stopped by time: your time limit (--time-limit) ran out before the solve "
               f"converged (status {result.solver_status}){after_the_limit(result)}; raise "
               "--time-limit or drop it")
    elif converged and checks.get("motor_voltage") is False:
        v = result.verification
        why = (f"the flight is not flyable on its pack: the motors need up to "
               f"{v['max_motor_voltage_V']:.2f} V (e = R i + K_E w), "
               f"{v['motor_voltage_over_pack_V']:.2f} V more than the pack's terminal voltage "
               "under that load (the plan does not bound the motors' voltage): "
               + problem.time.over_voltage_advice)
    elif converged and problem.terminal_weight and checks.get("end") is False:
        why = _out_of_reach(problem, result)
    elif converged and checks.get("end_time_stationary") is False:
        v = result.verification
        why = (f"the end time {result.tf_s:.3f} s is not optimal: dJ*/dT = "
               f"{v['end_time_dJ_dT_J_s']:.3g} J/s (allowed {v['end_time_dJ_dT_allowed_J_s']:.3g});"
               f" the indirect method's secant on T stopped early ({result.solver_status}); "
               "the direct method (--method collocation) solves T with the flight")
    elif problem.time.energy_budget_J is not None and not converged:
        why += (f"; the energy budget {problem.time.energy_J:g} J may be infeasible for "
                "this goal (try --free-time to see the least energy it needs)")
    return why


def _spent(result) -> str:
    """"N iterations over K solves": what the command's solves spent in all."""
    n, k = result.extra.get("iterations_total", result.iterations), result.extra.get("solves", 1)
    return f"{n} iterations over {k} solve{'s' if k != 1 else ''}"


def _out_of_reach(problem, result) -> str:
    """A terminal-penalty flight that ends short of its goal: the goal is out of reach in
    its time; by how much, and the least time a rest-to-rest flight could need."""
    from ..pipeline.feasibility import rest_to_rest_bound
    short = result.verification["knot_terminal_position_error_m"]
    bound, _, _ = rest_to_rest_bound(problem)
    t = problem.time
    when = f"T = {t.fixed_tf:g} s" if t.fixed_tf is not None else f"T <= {t.tf_max:g} s"
    return (f"the goal is out of reach in {when}: the best flight (terminal penalty) ends "
            f"{short:.2f} m short of it; at full thrust it needs more than {bound:.2f} s, "
            "and within the rotor limits longer: give a longer --tf, or --free-time to let "
            "the flight find it")


def _indirect_options(args):
    from ..methods.indirect import IndirectOptions
    return IndirectOptions(steps=args.indirect_steps, step_rule=args.step_rule,
                           max_seconds=args.time_limit)


# a method's own options (SolveOptions.method_options) from the command line, by its name
METHOD_OPTIONS = {"indirect": _indirect_options}


def _solve_recovered(args, problem, options, chosen) -> int:
    """A method without rotor states (OCP-II): its summary and its failure say how the
    rotors recovered from its thrusts and torques fare."""
    from ..pipeline import solve
    r = solve(problem, options, method=chosen.name,  # through the method registry
              progress=_Progress())
    print(thrust_torque_summary(r))
    why = f"the solver did not converge (status {r.solver_status})"
    if r.solver_converged:
        e, a = r.extra, r.extra["rotor_accel_limit"]
        why = (f"the OCP-II optimum cannot be flown: its recovered rotors reach "
               f"{e['recovered_rotor_speed_max']:.0f} rad/s (limit {e['rotor_speed_limit']:g})"
               + (f" and {e['recovered_rotor_accel_max']:.0f} rad/s^2 (limit {a:g})"
                  if a is not None else "")
               + " (ganchaudhuri's point against thrust/torque inputs; --inputs rotor-accel "
                 "keeps the rotors inside)")
    return _finish(args, r, why)
