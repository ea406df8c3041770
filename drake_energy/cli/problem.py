"""``solve``'s arguments as a problem: the 3D ``Problem`` or the ``PlanarProblem``, and the
``SolveOptions`` (every bad combination raises ``InputError`` naming the flags)."""

from __future__ import annotations

import math

from ..core.errors import InputError
from .common import DEFAULT_GOAL

# --inputs values that choose a method of their own (pipeline.METHODS), not --method's
INPUT_METHODS = {"thrust-torque": "thrust-torque"}


def chosen_method(args):
    """The method (``pipeline.Method``) that --inputs and --method choose: an --inputs set
    with a method of its own takes it, else --method's."""
    from ..pipeline.methods import method
    return method(INPUT_METHODS.get(args.inputs, args.method))


PLANAR_DEFAULT = dict(start=(0.0, 0.0), goal=(0.0, 10.0), tf=2.2)  # morbidi2021 Case 1, T_min
TERMINAL_WEIGHT = 4e5  # alpha [J] of the planar terminal penalty, morbidi2021 Sect. VI


def build_problem(args):
    """Problem and SolveOptions from parsed arguments (raises InputError)."""
    from ..models import model_of, require
    from ..transcription import SolveOptions
    from ..vehicles.files import get_vehicle
    from .checks import DEFAULT_MAX_KNOTS

    vehicle = get_vehicle(args.vehicle, mass=args.mass)
    if args.max_rotor_speed is not None:
        vehicle = vehicle.with_limits(w_max=args.max_rotor_speed)
    if getattr(args, "power_model", None):
        vehicle = vehicle.with_power_model(args.power_model)
    if getattr(args, "attitude", "euler") == "quaternion":  # the full rigid body
        from ..models.quaternion import with_quaternion
        if args.drag is not None or args.wind is not None:
            raise InputError("--attitude quaternion flies in still air without drag; "
                             "leave out --drag and --wind")
        vehicle = with_quaternion(vehicle)
    if args.max_iter is not None and args.max_iter < 1:
        raise InputError(f"--max-iter must be a positive integer, got {args.max_iter}")
    if getattr(args, "compile", False) and args.solver != "ipopt":
        raise InputError(f"--compile compiles the exact-Hessian backend's blocks (--solver "
                         f"ipopt); --solver {args.solver} has none")
    if args.time_limit is not None and not args.time_limit > 0:
        raise InputError(f"--time-limit must be a positive number of seconds, got "
                         f"{args.time_limit}")
    chosen = chosen_method(args)
    options = SolveOptions(knots=args.knots, method=chosen.transcription, solver=args.solver,
                           max_iterations=args.max_iter or SolveOptions.max_iterations,
                           iteration_budget=args.max_iter, time_limit_s=args.time_limit,
                           print_level=5 if args.verbose else 0,
                           compiled=bool(getattr(args, "compile", False)),
                           max_knots=max(args.knots, DEFAULT_MAX_KNOTS) if
                           args.max_knots is None else args.max_knots)
    chosen.check_power_model(vehicle)  # a method that prices only the static power
    if chosen.formulation:  # formulations that fit only some models: models.require
        require(vehicle, chosen.formulation, chosen.option)
    if model_of(vehicle).dimension == 2:
        if args.drag is not None or args.wind is not None:
            raise InputError("--drag and --wind are for 3D vehicles; the planar vehicle has "
                             "its own drag (beta_x, beta_z) and still air")
        return _planar_problem(args, vehicle), options
    return _problem(args, vehicle.in_air(drag=_drag(args, vehicle), wind=args.wind)), options


def _drag(args, vehicle):
    """--drag; with --wind alone, the vehicle's reference drag (the drag track and baseline
    fly in wind), said on stderr: without drag the wind would not act on the plan."""
    if args.drag is not None or args.wind is None or not any(args.wind):
        return args.drag
    ref = tuple(vehicle.reference_drag)
    if not any(ref):
        raise InputError(f"--wind acts through drag: give --drag BX BY BZ [1/s] (vehicle "
                         f"'{vehicle.name}' has no reference drag in its file)")
    import sys
    print("note: --wind without --drag: the plan uses the vehicle's reference drag "
          + " ".join(f"{c:g}" for c in ref) + " 1/s", file=sys.stderr)
    return ref


def _problem(args, vehicle):
    """The 3D hover-to-hover problem (morbidi2016 scenario 1 without --goal)."""
    from ..problems import Problem
    flag_conflicts(args, planar=False)
    if args.max_range:
        return _max_range(args, vehicle)
    time_mode = _time_mode(args, default_tf=20.0)
    goal_yaw = args.goal_yaw
    if goal_yaw is None:
        goal_yaw = math.pi / 4 if args.goal is None else 0.0
    return Problem(vehicle=vehicle, goal=_point(args.goal, DEFAULT_GOAL), time=time_mode,
                   start=_point(args.start, (0.0, 0.0, 0.0)), start_yaw=args.start_yaw or 0.0,
                   goal_yaw=goal_yaw, **_declarations(args, 3))


def flag_conflicts(args, *, planar: bool, name: str = "") -> None:
    """The flags that do not apply to the flight asked (the vehicle's model, the time
    mode), refused before they are silently ignored: solve's ``check`` calls this before
    pydrake loads (a refusal from ``build_problem`` took 2.4 s at load 9, the model's
    import), ``build_problem`` again."""
    _time_flag_conflicts(args)
    if planar:
        for flag, value in (("--start-yaw", args.start_yaw), ("--goal-yaw", args.goal_yaw),
                            ("--energy-budget", args.energy_budget),
                            ("--max-range", args.max_range or None),
                            ("--heading", args.heading)):
            if value is not None:
                raise InputError(f"{flag} does not apply to the planar vehicle '{name}'")
        if args.min_time:
            raise InputError("--min-time is for the 3D problem; the planar problem "
                             "(morbidi2021) has fixed or free end time")
        if args.hard_terminal and args.terminal_weight is not None:
            raise InputError("--terminal-weight weighs the terminal penalty, which "
                             "--hard-terminal replaces by constraints: give one of them")
        return
    if args.hard_terminal or args.terminal_hover or args.terminal_weight is not None:
        raise InputError("--hard-terminal, --terminal-hover and --terminal-weight are for the "
                         "planar vehicle; 3D flights always end in hover, imposed exactly")
    if not args.max_range:
        if args.heading is not None:  # --heading 0 included
            raise InputError("--heading is for --max-range")
        return
    for flag, value in (("--goal", args.goal), ("--via", args.via), ("--goal-yaw",
                        args.goal_yaw)):
        if value:
            raise InputError(f"{flag} does not apply to --max-range (the end is free along "
                             "--heading)")
    for flag, value in (("--min-voltage", getattr(args, "min_voltage", None)),
                        ("--battery-soc", getattr(args, "battery_soc", None))):
        if value is not None:
            raise InputError(f"{flag} does not apply to --max-range (its budget is the "
                             "pack's energy down to --reserve)")


# The time-mode flags' defaults (None in the parser: not given) and the modes that use them.
TIME_DEFAULTS = dict(tf_min=0.5, tf_max=60.0, eta=1.0, effort_weight=0.0)
_BOUNDED = ("--free-time", "--min-time", "--energy-budget")
TIME_FLAG_MODES = {"tf_min": _BOUNDED, "tf_max": _BOUNDED, "eta": ("--energy-budget",),
                   "effort_weight": ("--energy-budget",)}


def _time_flag_conflicts(args) -> None:
    """A time-mode flag (--tf-min, --tf-max, --eta, --effort-weight) the mode asked does
    not use, refused as --heading without --max-range is (it was silently ignored)."""
    mode = ("--free-time" if args.free_time else "--min-time" if args.min_time else
            "--energy-budget" if args.energy_budget is not None else
            "--max-range" if args.max_range else None)
    for name, modes in TIME_FLAG_MODES.items():
        if getattr(args, name, None) is not None and mode not in modes:
            flag = "--" + name.replace("_", "-")
            wanted = f"{', '.join(modes[:-1])} or {modes[-1]}" if modes[1:] else modes[0]
            raise InputError(f"{flag} is for {wanted}: it does not apply to "
                             f"{mode or 'a fixed end time (--tf, or its default)'}")


def _time_value(args, name: str) -> float:
    """A time-mode flag's value, its default when not given."""
    value = getattr(args, name, None)
    return TIME_DEFAULTS[name] if value is None else value


def _max_range(args, vehicle):
    """--max-range: the farthest flight along --heading on the battery down to --reserve."""
    from ..problems.problem import max_range_problem
    heading = 0.0 if args.heading is None else args.heading  # along +x by default
    if not math.isfinite(heading):
        raise InputError(f"--heading must be a finite angle in degrees, got {heading}")
    yaw = args.start_yaw or 0.0
    declarations = _declarations(args, 3)
    declarations["battery"] = None  # --reserve sets the budget (max_range_problem)
    return max_range_problem(vehicle, heading_rad=math.radians(heading),
                             reserve_pct=args.reserve or 0.0,
                             start=_point(args.start, (0.0, 0.0, 0.0)),
                             start_yaw=yaw, goal_yaw=yaw, **declarations)


def _planar_problem(args, vehicle):
    """The planar problem (morbidi2021 Case 1 without --goal)."""
    from ..problems import PlanarProblem
    flag_conflicts(args, planar=True, name=vehicle.name)
    time_mode = _time_mode(args, default_tf=PLANAR_DEFAULT["tf"])
    weight = TERMINAL_WEIGHT if args.terminal_weight is None else args.terminal_weight
    return PlanarProblem(vehicle=vehicle, goal=_point(args.goal, PLANAR_DEFAULT["goal"]),
                         time=time_mode, start=_point(args.start, PLANAR_DEFAULT["start"]),
                         terminal_weight=None if args.hard_terminal else weight,
                         terminal_hover=args.terminal_hover, **_declarations(args, 2))


def _time_mode(args, *, default_tf: float):
    """--free-time, --min-time, --energy-budget or (else) a fixed --tf."""
    from ..problems import FixedEnergy, FixedTime, FreeTime, MinimumTime
    lo, hi = _time_value(args, "tf_min"), _time_value(args, "tf_max")
    if args.free_time:
        return FreeTime(lo, hi)
    if args.min_time:
        return MinimumTime(lo, hi)
    if args.energy_budget is not None:
        return FixedEnergy(args.energy_budget, eta=_time_value(args, "eta"),
                           effort_weight=_time_value(args, "effort_weight"), tf_min=lo,
                           tf_max=hi)
    return FixedTime(default_tf if args.tf is None else args.tf)


def _point(value, default) -> tuple:
    return tuple(value) if value is not None else default


def _declarations(args, dim: int) -> dict:
    """What both problems declare alike: rotor acceleration and state bounds, the headroom
    below the rotor limits, regeneration, waypoints, the world."""
    out = dict(max_rotor_accel=args.max_rotor_accel, state_bounds=_state_bounds(args),
               regeneration=not args.no_regen, via=_waypoints(args), world=_world(args, dim),
               headroom=(getattr(args, "headroom", None) or 0.0) / 100.0)
    plan = _battery_plan(args)
    if plan is not None:
        out["battery"] = plan
    return out


def _battery_plan(args):
    """--reserve, --min-voltage, --battery-soc, --minimize as a BatteryPlan (None without)."""
    from ..problems.battery import BatteryPlan
    reserve, soc = getattr(args, "reserve", None), getattr(args, "battery_soc", None)
    vmin, objective = getattr(args, "min_voltage", None), getattr(args, "minimize", "energy")
    if reserve is None and soc is None and vmin is None and objective == "energy":
        return None
    for flag, value in (("--reserve", reserve), ("--battery-soc", soc)):
        if value is not None and not math.isfinite(value):
            raise InputError(f"{flag} must be a finite percentage, got {value}")
    return BatteryPlan(reserve=None if reserve is None else reserve / 100.0,
                       min_voltage_V=vmin, soc0=None if soc is None else soc / 100.0,
                       objective=objective)


def _world(args, dim: int):
    """--scene, then --floor, --geofence, --obstacle and --clearance on top of it."""
    from dataclasses import replace

    from ..problems.scene_files import load_scene
    from ..problems.world import World
    world = load_scene(args.scene) if args.scene else World()
    if args.floor is not None:
        if args.floor.strip().lower() == "none":
            world = replace(world, floor=None)
        else:
            try:
                world = replace(world, floor=float(args.floor))
            except ValueError:
                raise InputError(f"--floor must be a height in m or 'none', got "
                                 f"'{args.floor}'") from None
    for flag, change in (("--geofence", args.geofence is not None
                          and dict(geofence=tuple(args.geofence))),
                         ("--clearance", args.clearance is not None
                          and dict(clearance=args.clearance))):
        if change:
            try:
                world = replace(world, **change)
            except InputError as e:  # the library names the field; here, the flag
                raise InputError(f"{flag}: {e}") from None
    extra = tuple(_obstacle(words, dim) for words in args.obstacle)
    if extra:
        world = replace(world, obstacles=world.obstacles + extra)
    return world


def _obstacle(words: list, dim: int):
    """One --obstacle KIND NUMBERS... as a shape (InputError naming what it needs): KIND is
    a shape's name (problems.shapes), its numbers its ``usage``."""
    from ..problems.shapes import shapes
    kind, numbers = words[0].lower(), words[1:]
    known = {s.name: s for s in shapes()}
    if kind not in known:
        raise InputError(f"--obstacle {words[0]}: the kinds are " + ", ".join(known))
    shape = known[kind]
    usage = shape.usage.get(dim)
    if usage is None:
        fit = " and ".join(f"{s.name} {s.usage[dim]}" for s in shapes() if dim in s.usage)
        raise InputError(f"--obstacle {kind} is for {' and '.join(map(str, shape.usage))}D "
                         f"vehicles; the {'planar' if dim == 2 else '3D'} model takes {fit}")
    try:
        v = [float(w) for w in numbers]
    except ValueError:
        raise InputError(f"--obstacle {' '.join(words)}: {kind} takes numbers {usage}") from None
    counts = {len(usage.replace("[", "").replace("]", "").split()),
              len(usage.split()) - usage.count("[")}
    if len(v) not in counts:
        raise InputError(f"--obstacle {kind} takes {usage} [m], got {len(v)} numbers")
    try:
        return shape.from_numbers(v, dim)
    except InputError as e:  # the library names the field; here, the flag
        raise InputError(f"--obstacle {' '.join(words)}: {e}") from None


def _waypoints(args) -> tuple:
    """--via, --via-time, --via-stop as Waypoints."""
    from ..problems import Waypoint
    times = args.via_time or [None] * len(args.via)
    if len(times) != len(args.via):
        raise InputError(f"--via-time needs one time per --via: {len(args.via)} waypoints, "
                         f"{len(times)} times")
    if args.via_stop and not args.via:
        raise InputError("--via-stop needs --via waypoints")
    return tuple(Waypoint(tuple(p), t, args.via_stop) for p, t in zip(args.via, times))


def _state_bounds(args) -> dict:
    bounds = {}
    for name, lo, hi in args.state_bound:
        try:
            bounds[name] = (float(lo), float(hi))
        except ValueError:
            raise InputError(f"--state-bound {name} {lo} {hi}: bounds must be numbers") from None
    return bounds
