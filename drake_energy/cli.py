"""``drake-energy``: thin command line over the package.

Exit codes: 0 verified success, 1 solver failure or failed verification, 2 bad input.
"""

from __future__ import annotations

import argparse
import functools
import math
import sys

from .errors import InputError

DEFAULT_GOAL = (4.0, 5.0, 6.0)
PLANAR_DEFAULT = dict(start=(0.0, 0.0), goal=(0.0, 10.0), tf=2.2)  # morbidi2021 Case 1, T_min


class _Help(argparse.HelpFormatter):
    """Adds "(default: X)" to a flag's help once, unless the help already says its default
    or there is none to say."""

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        quiet = d is None or isinstance(d, bool) or d == [] or d is argparse.SUPPRESS
        if "default" in text.lower() or not action.option_strings or quiet:
            return text
        return text + " (default: %(default)s)"


VEHICLE_HELP = ("vehicle: a preset (phantom2, q1, q2, planar-morbidi2021) or the path of a "
                "vehicle .toml file; `drake-energy vehicles` lists them")


def version() -> str:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as _v
    try:
        return _v("drake_energy")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="drake-energy", formatter_class=_Help,
        description="Energy-optimal quadrotor trajectories (BLDC motor model) on Drake. "
                    "Units: m, s, rad, rad/s, rad/s^2, J, kg.")
    p.add_argument("--version", action="version", version=f"drake-energy {version()}")
    # every command's parser says its defaults the same way (_Help)
    sub = p.add_subparsers(dest="command", required=True, parser_class=functools.partial(
        argparse.ArgumentParser, formatter_class=_Help))
    _add_solve(sub)
    _add_sweep(sub)
    _add_replay(sub)
    _add_reproduce(sub)
    _add_baseline(sub)
    _add_plot(sub)
    _add_vehicles(sub)
    _add_export(sub)
    _add_track(sub)
    return p


def _add_solve(sub):
    """The ``solve`` command's arguments."""
    s = sub.add_parser(
        "solve", help="solve one trajectory problem, verify it, print a summary",
        description="Solve a hover-to-hover flight. With no --goal this is morbidi2016 "
                    "scenario 1: Phantom 2 from the origin to [4, 5, 6] m, yaw pi/4 rad, "
                    "tf = 20 s, 101 knots. A planar vehicle (planar-morbidi2021) takes 2D "
                    "positions X Z; without --goal it flies morbidi2021 Case 1 (A -> B, "
                    "T = 2.2 s).")
    s.add_argument("--vehicle", default="phantom2", help=VEHICLE_HELP)
    s.add_argument("--mass", type=float, help="all-up mass [kg] (default: the preset's)")
    s.add_argument("--start", type=float, nargs="+", metavar="C",
                   help="start position [m]: X Y Z (planar: X Z); default the origin")
    s.add_argument("--goal", type=float, nargs="+", metavar="C",
                   help="goal position [m]: X Y Z (planar: X Z) (default: scenario 1, "
                        "[4 5 6] with yaw pi/4)")
    s.add_argument("--via", type=float, nargs="+", action="append", default=[], metavar="C",
                   help="a waypoint [m] the flight passes through, X Y Z (planar: X Z); "
                        "repeat for more, in order")
    s.add_argument("--via-time", type=float, nargs="+", metavar="S",
                   help="the waypoints' passing times [s], one per --via (default: free)")
    s.add_argument("--via-stop", action="store_true",
                   help="come to rest at each waypoint (default: fly through)")
    s.add_argument("--start-yaw", type=float, help="start yaw [rad] (default 0)")
    s.add_argument("--goal-yaw", type=float, help="goal yaw [rad] (default 0; pi/4 without "
                   "--goal)")
    mode = s.add_mutually_exclusive_group()
    mode.add_argument("--tf", type=float, help="fixed end time [s] (default 20)")
    mode.add_argument("--free-time", action="store_true",
                      help="minimum energy with free end time in [--tf-min, --tf-max]")
    mode.add_argument("--min-time", action="store_true",
                      help="the fastest flight within the rotor and state limits, end time in "
                           "[--tf-min, --tf-max]")
    mode.add_argument("--energy-budget", type=float, metavar="J",
                      help="fixed energy E_tot [J]: minimize int(eta + w a'a) dt, free end "
                           "time (morbidi2016 eq. 12)")
    s.add_argument("--tf-min", type=float, default=0.5, help="lower end-time bound [s]")
    s.add_argument("--tf-max", type=float, default=60.0, help="upper end-time bound [s]")
    s.add_argument("--eta", type=float, default=1.0, help="weight on time with --energy-budget")
    s.add_argument("--effort-weight", type=float, default=0.0,
                   help="Q = w I on rotor accelerations with --energy-budget [s^4/rad^2]")
    s.add_argument("--knots", type=int, default=101,
                   help="knots of the starting mesh (N - 1 intervals); intervals too coarse "
                        "for --defect-tol are split until the result verifies")
    s.add_argument("--max-knots", type=int, default=401,
                   help="the mesh refinement stops before exceeding this many knots")
    s.add_argument("--defect-tol", type=float, default=1e-3, metavar="M",
                   help="accuracy: each interval replayed from its knot must land within M "
                        "metres (and M radians) of the next knot")
    s.add_argument("--end-tol", type=float, default=0.05, metavar="M",
                   help="accuracy: the flight must end within M metres of the goal")
    s.add_argument("--max-rotor-accel", type=float,
                   help="bound on |rotor acceleration| [rad/s^2] (default: none)")
    s.add_argument("--max-rotor-speed", type=float,
                   help="bound on rotor speed [rad/s] (default: the preset's w_max)")
    s.add_argument("--no-regen", action="store_true",
                   help="the motor drives cannot return braking energy: count each motor's "
                        "e*i only where positive (default: net e*i, as the papers)")
    s.add_argument("--drag", type=float, nargs=3, metavar=("BX", "BY", "BZ"),
                   help="3D: linear drag along the body x, y, z axes [1/s] (default none; "
                        "morbidi2021's planar vehicle uses 0.3)")
    s.add_argument("--wind", type=float, nargs=3, metavar=("VX", "VY", "VZ"),
                   help="3D: constant wind, world frame [m/s] (acts through --drag)")
    s.add_argument("--state-bound", nargs=3, action="append", default=[],
                   metavar=("NAME", "LO", "HI"), help="bound a state, e.g. vx -10 10 (SI)")
    s.add_argument("--inputs", default="rotor-accel", choices=["rotor-accel", "thrust-torque"],
                   help="rotor accelerations (16 states, OCP-I) or thrust and torques "
                        "(12 states, ganchaudhuri OCP-II, free time only)")
    s.add_argument("--solver", default="ipopt", choices=["ipopt", "drake-ipopt", "snopt"],
                   help="ipopt: IPOPT with exact second derivatives (CasADi); drake-ipopt: "
                        "Drake's IpoptSolver (limited-memory Hessian); snopt: Drake's SNOPT "
                        "where the build has it")
    s.add_argument("--method", default="collocation",
                   choices=["collocation", "transcription", "indirect"],
                   help="Hermite-Simpson collocation (FOH input), explicit Euler (ZOH), or "
                        "(planar only) morbidi2021's indirect projected gradient, Algorithm 1")
    s.add_argument("--terminal-weight", type=float, default=4e5,
                   help="planar: alpha of the terminal penalty alpha ||x(T) - x_T||^2 [J]")
    s.add_argument("--hard-terminal", action="store_true",
                   help="planar: impose x(T) = x_T (position, velocity, pitch rate) as "
                        "constraints instead of the penalty")
    s.add_argument("--terminal-hover", action="store_true",
                   help="planar: also end level with the rotors at hover speed (the paper "
                        "leaves pitch and rotor speeds free, so the optimum may spin the "
                        "rotors down and regenerate)")
    s.add_argument("--indirect-steps", type=int, default=100,
                   help="--method indirect: RK4 steps (control samples)")
    s.add_argument("--step-rule", default="bb", choices=["bb", "paper"],
                   help="--method indirect: Barzilai-Borwein trial steps with a non-monotone "
                        "test (bb), or the paper's carried-over shrinking steps (paper)")
    s.add_argument("--battery", action="store_true",
                   help="also run the KiBaM battery (C = 18720 A s, gamma = 0.85, "
                        "k = 4.5e-5 Hz)")
    s.add_argument("--mesh-study", action="store_true",
                   help="also solve on (N+1)/2 and 2N-1 knots and print how the energy settles")
    s.add_argument("--max-iter", type=int, default=3000,
                   help="cap on the solver's iterations per solve")
    s.add_argument("--time-limit", type=float, metavar="S",
                   help="cap on the wall time of each solve [s] (default: none)")
    s.add_argument("--verbose", action="store_true",
                   help="stream the solver's iteration log (IPOPT's) to stdout")
    s.add_argument("--out", help="write the result JSON here (its folder is created; written "
                                 "also when the solve fails or is interrupted, marked "
                                 "success: false)")


def _add_sweep(sub):
    """The ``sweep`` command's arguments."""
    w = sub.add_parser(
        "sweep", help="sweep a vehicle parameter over missions (free end time), write a CSV",
        description="Solve the open-final-time problem for every mission and value, in "
                    "parallel worker processes (or on a Dask cluster); one CSV row per solve.")
    w.add_argument("--vehicle", default="q1", help=VEHICLE_HELP)
    w.add_argument("--goal", type=float, nargs=3, action="append", metavar=("X", "Y", "Z"),
                   help="a mission's goal [m]; repeat for more missions")
    w.add_argument("--param", required=True, help="one of: " + ", ".join(
        f"{k} ({v})" for k, v in _sweep_params().items()))
    w.add_argument("--values", type=float, nargs="+", required=True,
                   help="the parameter's values, in its unit (see --param)")
    w.add_argument("--knots", type=int, default=61, help="collocation knots per solve")
    w.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    w.add_argument("--dask-scheduler", metavar="ADDRESS",
                   help="run the solves on this Dask distributed scheduler instead")
    w.add_argument("--figure", help="also write the energy/time figure (PNG) here")
    w.add_argument("--out", required=True,
                   help="CSV file to write (one row per solve: energy [J], end time [s], ...)")


def _add_replay(sub):
    """The ``replay`` command's arguments."""
    rp = sub.add_parser("replay", help="replay a result in MeshCat (browser) or write a page")
    rp.add_argument("result", nargs="+",
                    help="result JSON(s) written by solve/baseline --out; several play side "
                         "by side (e.g. the optimum and the baseline)")
    rp.add_argument("--html", metavar="OUT.html",
                    help="record the animation into a standalone page and exit")
    rp.add_argument("--spin-scale", type=float, default=0.02,
                    help="propeller animation rate relative to the true rotor speed")
    rp.add_argument("--no-wait", action="store_true",
                    help="exit after playing once instead of serving until Ctrl-C")


def _add_reproduce(sub):
    """The ``reproduce`` command's arguments."""
    rr = sub.add_parser("reproduce", help="solve a paper's cases, write report.md and figures")
    rr.add_argument("paper", help="which paper's tables: morbidi2016, morbidi2021 or "
                                  "ganchaudhuri")
    rr.add_argument("--out", required=True, help="output directory")
    rr.add_argument("--quick", action="store_true", help="fewer cases and knots")


def _add_baseline(sub):
    """The ``baseline`` command's arguments."""
    bl = sub.add_parser(
        "baseline", help="closed-loop sliding-mode baseline of morbidi2016 Sect. IV-A",
        description="Fly the sliding-mode position / PD attitude controller from hover at the "
                    "origin to the goal and integrate the motors' e*i energy (compare with "
                    "`drake-energy solve`). Gains and readings: drake_energy/baseline.py.")
    bl.add_argument("--vehicle", default="phantom2", help=VEHICLE_HELP)
    bl.add_argument("--mass", type=float, help="all-up mass [kg] (default: the preset's)")
    bl.add_argument("--goal", type=float, nargs=3, default=DEFAULT_GOAL, metavar=("X", "Y", "Z"),
                    help="goal position [m]")
    bl.add_argument("--goal-yaw", type=float, default=math.pi / 4, help="psi_d [rad]")
    bl.add_argument("--tf", type=float, default=20.0, help="simulated time [s]")
    bl.add_argument("--paper-gains", action="store_true",
                    help="k_po = k_do = 0.75 on all axes as printed (diverges in this model)")
    bl.add_argument("--no-speed-limit", action="store_true",
                    help="allocate rotor speeds without the w_max bound")
    _add_disturbance(bl)
    bl.add_argument("--out", help="write the result JSON here (replay/plot accept it)")


def _add_plot(sub):
    """The ``plot`` command's arguments."""
    pl = sub.add_parser("plot", help="plot a result JSON: state/input histories and 3D path")
    pl.add_argument("result", help="result JSON written by drake-energy solve --out")
    pl.add_argument("--out", default=".", help="directory for the PNG files")


def _add_vehicles(sub):
    """The ``vehicles`` command's arguments."""
    v = sub.add_parser(
        "vehicles", help="list the vehicle presets, or show a vehicle file's figures",
        description="`drake-energy vehicles` lists the presets with their derived figures; "
                    "`drake-energy vehicles show FILE_OR_NAME` prints one vehicle's. A "
                    "preset's file (printed as its path) is the documented example of the "
                    "format: copy it, edit it, pass it with --vehicle FILE.")
    v.add_argument("action", nargs="?", choices=["list", "show"], default="list",
                   help="list the presets, or show one vehicle")
    v.add_argument("vehicle", nargs="?", help="with show: a preset name or a .toml file")


def _add_export(sub):
    """The ``export`` command's arguments."""
    e = sub.add_parser(
        "export", help="write a result's flight sampled at a rate: CSV, NPZ, setpoints, mission",
        description="Sample the result's own interpolants (cubic Hermite states and "
                    "first-order-hold inputs for collocation, zero-order hold for "
                    "transcription) at --rate and write them.")
    e.add_argument("result", help="result JSON written by solve --out")
    e.add_argument("--format", default="csv", choices=["csv", "npz", "setpoints", "mission"],
                   help="csv/npz: every state, input, power and energy with units; setpoints: "
                        "t, position, velocity, acceleration, yaw (an offboard position "
                        "controller's input); mission: a QGC WPL 110 waypoint list")
    e.add_argument("--rate", type=float,
                   help="samples per second [Hz] (default: 50; 1 for --format mission)")
    e.add_argument("--home", type=float, nargs=3, metavar=("LAT", "LON", "ALT"),
                   help="--format mission: the home point [deg, deg, m]; x points east, y "
                        "north, z up, from it (default: 0 0 0)")
    e.add_argument("--out", required=True, help="file to write")


def _add_disturbance(a, *, wind_help=""):
    """The disturbance flags shared by ``track`` and ``baseline``."""
    a.add_argument("--wind", type=float, nargs=3, metavar=("VX", "VY", "VZ"),
                   help="constant wind, world frame [m/s]; it acts through the body drag "
                        "(--drag, or the vehicle's reference_drag: Phantom 2 0.3 1/s)"
                   + wind_help)
    a.add_argument("--gusts", type=float, default=0.0, metavar="SIGMA",
                   help="seeded band-limited gusts: standard deviation per axis [m/s]")
    a.add_argument("--gust-bandwidth", type=float, default=0.5, metavar="HZ",
                   help="corner frequency of the gusts [Hz]")
    a.add_argument("--seed", type=int, default=0, help="seed of the gusts (first draw)")
    a.add_argument("--drag", type=float, nargs=3, metavar=("BX", "BY", "BZ"),
                   help="the flown vehicle's body-frame drag [1/s] (default: the plan's, "
                        "or the vehicle's reference drag in wind)")
    a.add_argument("--mass-error", type=float, default=1.0, metavar="F",
                   help="flown mass = F x planned mass [-]")
    a.add_argument("--inertia-error", type=float, default=1.0, metavar="F",
                   help="flown inertia = F x planned inertia [-]")
    a.add_argument("--thrust-error", type=float, default=1.0, metavar="F",
                   help="flown propeller thrust and drag factors = F x planned [-]")
    a.add_argument("--resistance-error", type=float, default=1.0, metavar="F",
                   help="flown motor resistance = F x planned [-] (energy only)")
    a.add_argument("--start-offset", type=float, nargs="+", metavar="D",
                   help="initial position error [m]: DX DY DZ (planar: DX DZ) (default: "
                        "none)")


def _disturbance(args):
    from .params import Disturbance
    offset = tuple(args.start_offset or ())
    offset = offset + (0.0,) * (3 - len(offset)) if len(offset) <= 3 else offset
    return Disturbance(wind=tuple(args.wind or (0.0, 0.0, 0.0)), gust_sigma=args.gusts,
                       gust_bandwidth_hz=args.gust_bandwidth, mass_factor=args.mass_error,
                       inertia_factor=args.inertia_error, thrust_factor=args.thrust_error,
                       resistance_factor=args.resistance_error, initial_offset=offset,
                       drag=tuple(args.drag) if args.drag else None, seed=args.seed)


def _add_track(sub):
    """The ``track`` command's arguments."""
    t = sub.add_parser(
        "track", help="fly a result in closed loop (TVLQR) under wind and model error",
        description="Track the planned trajectory with a time-varying LQR (Drake's "
                    "FiniteHorizonLinearQuadraticRegulator on the vehicle's LeafSystem, "
                    "integral action, 200 Hz) in a Diagram with the flown vehicle, rotor "
                    "limits, motors and energy meter; print planned vs realized energy "
                    "(the motors' e*i), terminal and tracking errors, time at a rotor limit.")
    t.add_argument("result", help="result JSON written by solve --out")
    t.add_argument("--vehicle", help=VEHICLE_HELP + " (default: the result's preset)")
    _add_disturbance(t)
    t.add_argument("--max-rotor-speed", type=float,
                   help="the flown rotors' speed limit [rad/s] (default: the plan's; plan "
                        "with a margin below it to leave the controller room)")
    t.add_argument("--max-rotor-accel", type=float,
                   help="the flown rotors' acceleration limit [rad/s^2] (default: the plan's)")
    t.add_argument("--end-tol", type=float, default=0.1, metavar="M",
                   help="success: the flight ends within M metres of the planned end")
    t.add_argument("--baseline", action="store_true",
                   help="also fly morbidi2016's sliding-mode baseline to the same goal in the "
                        "same time and disturbance, and compare (3D)")
    t.add_argument("--monte-carlo", type=int, metavar="N",
                   help="fly N seeded draws (seeds --seed ...) in parallel: gusts (--gusts) "
                        "and/or mass and thrust errors (--mass-spread, --thrust-spread)")
    t.add_argument("--mass-spread", type=float, default=0.0, metavar="S",
                   help="--monte-carlo: each draw's mass factor is --mass-error x "
                        "(1 + S N(0, 1)) [-]")
    t.add_argument("--thrust-spread", type=float, default=0.0, metavar="S",
                   help="--monte-carlo: each draw's thrust factor is --thrust-error x "
                        "(1 + S N(0, 1)) [-]")
    t.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    t.add_argument("--dask-scheduler", metavar="ADDRESS",
                   help="run the draws on this Dask distributed scheduler instead")
    t.add_argument("--csv", help="--monte-carlo: one row per draw to this CSV")
    t.add_argument("--figure", help="--monte-carlo: histogram of energy and terminal error "
                                    "(PNG); else planned vs flown histories (PNG)")
    t.add_argument("--out", help="write the flown flight as a result JSON (replay and plot "
                                 "show it against the plan)")


def _tolerances(args):
    """The verification's accuracy from --defect-tol and --end-tol."""
    from .verify import Tolerances
    for flag, value in (("--defect-tol", args.defect_tol), ("--end-tol", args.end_tol)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{flag} must be a positive number of metres, got {value}")
    return Tolerances(defect_position_m=args.defect_tol, defect_attitude_rad=args.defect_tol,
                      position_m=args.end_tol)


class _Progress:
    """Solver progress on stderr, at most one line every ``every`` seconds (short solves
    print nothing)."""

    def __init__(self, every: float = 2.0):
        import time
        self.clock = time.perf_counter
        self.start = self.clock()
        self.every, self.next = every, every

    def __call__(self, stats: dict) -> bool:
        elapsed = self.clock() - self.start
        if elapsed >= self.next:
            self.next = elapsed + self.every
            print(f"  solving: iteration {stats['iteration']}, objective "
                  f"{stats['objective']:.6g}, constraint violation "
                  f"{stats['constraint_violation']:.1e}, {elapsed:.1f} s",
                  file=sys.stderr, flush=True)
        return False


def _writable(path, flag: str, *, directory: bool = False):
    """Make sure ``path`` can be written before any work: create its folder (or the folder
    itself), and refuse with the flag's name when that is impossible."""
    import os
    from pathlib import Path
    if path is None:
        return None
    p = Path(path)
    folder = p if directory else p.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        blocking = next((a for a in [folder, *folder.parents] if a.exists() and not a.is_dir()),
                        None)
        reason = f"{blocking} is a file, not a folder" if blocking else (e.strerror or str(e))
        raise InputError(f"cannot write {flag} {path}: {reason}") from None
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)) or (
            not directory and p.is_dir()):
        raise InputError(f"cannot write {flag} {path}: not a writable "
                         f"{'folder' if directory else 'file'}")
    return p


def cmd_replay(args) -> int:
    from .replay import replay, start_meshcat, write_html
    from .results import Result
    rs = [Result.load(f) for f in args.result]
    _writable(args.html, "--html")
    if args.spin_scale < 0:
        raise InputError(f"--spin-scale must be >= 0, got {args.spin_scale}")
    tf = max(r.tf_s for r in rs)
    if args.html:
        write_html(rs, args.html, spin_scale=args.spin_scale)
        print(f"wrote {args.html} ({tf:.2f} s of flight; open it in any browser)")
        return 0
    meshcat = start_meshcat()
    print(f"MeshCat: {meshcat.web_url()}  (open it; playing {tf:.2f} s in real time)",
          flush=True)
    replay(rs, meshcat=meshcat, realtime=True, spin_scale=args.spin_scale)
    if not args.no_wait:
        import time
        print("replay recorded; use the page's Animation controls to play it again. "
              "Ctrl-C to quit.")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


def cmd_reproduce(args) -> int:
    from .reports import reproduce
    _writable(args.out, "--out", directory=True)
    report = reproduce(args.paper, args.out, quick=args.quick)
    print(report.read_text())
    print(f"wrote {report}")
    return 0


def cmd_plot(args) -> int:
    from pathlib import Path

    from .plots import plot_convergence, plot_histories, plot_path
    from .results import Result
    r = Result.load(args.result)
    out = _writable(args.out, "--out", directory=True)
    stem = Path(args.result).stem
    figures = [(f"{stem}_states.png", plot_histories(r)), (f"{stem}_path.png", plot_path([r]))]
    if r.extra.get("history_J"):  # an indirect solve: its convergence (morbidi2021 Fig. 4a)
        figures.append((f"{stem}_convergence.png", plot_convergence(r)))
    if isinstance(r.extra.get("planned"), dict):  # a tracked flight: planned vs flown
        from .plots import plot_tracking
        figures.append((f"{stem}_tracking.png", plot_tracking(r)))
    for name, fig in figures:
        fig.savefig(out / name, dpi=110)
        print(f"wrote {out / name}")
    return 0


def _sweep_params():
    from .sweep import PARAMS
    return PARAMS


def cmd_sweep(args) -> int:
    from .sweep import COLUMNS, Interrupted, make_jobs, run_sweep, write_csv, write_done
    jobs = make_jobs(args.vehicle, args.goal, args.param, args.values, knots=args.knots)
    _writable(args.out, "--out")
    _writable(args.figure, "--figure")
    try:
        rows = run_sweep(jobs, workers=args.workers, dask_scheduler=args.dask_scheduler)
    except Interrupted as stop:
        write_done(stop, args.out, COLUMNS, "solves")
        raise
    write_csv(rows, args.out)
    failed = sum(not r["success"] for r in rows)
    print(f"wrote {args.out}: {len(rows)} solves, {len(rows) - failed} verified, "
          f"{failed} failed")
    for r in rows:
        print(f"  M({r['goal']}) {r['param']}={r['value']:g}: {r['energy_J']:.1f} J, "
              f"{r['tf_s']:.3f} s, {r['status']}")
    if args.figure:
        from .plots import plot_sweep
        plot_sweep(rows).savefig(args.figure, dpi=120)
        print(f"wrote {args.figure}")
    return 0 if failed == 0 else 1


def build_problem(args):
    """Problem and SolveOptions from parsed arguments (raises InputError)."""
    from .vehicle_files import get_vehicle
    from .problems import FixedEnergy, FixedTime, FreeTime, MinimumTime, Problem
    from .transcription import SolveOptions

    vehicle = get_vehicle(args.vehicle, mass=args.mass)
    if args.max_rotor_speed is not None:
        vehicle = vehicle.with_limits(w_max=args.max_rotor_speed)
    if args.max_iter < 1:
        raise InputError(f"--max-iter must be a positive integer, got {args.max_iter}")
    if args.time_limit is not None and not args.time_limit > 0:
        raise InputError(f"--time-limit must be a positive number of seconds, got "
                         f"{args.time_limit}")
    options = SolveOptions(knots=args.knots, method="collocation" if args.method == "indirect"
                           else args.method, solver=args.solver,
                           max_iterations=args.max_iter, time_limit_s=args.time_limit,
                           print_level=5 if args.verbose else 0, progress=_Progress(),
                           max_knots=max(args.max_knots, args.knots))
    from .models import model_of
    if model_of(vehicle).dimension == 2:
        if args.drag is not None or args.wind is not None:
            raise InputError("--drag and --wind are for 3D vehicles; the planar vehicle has "
                             "its own drag (beta_x, beta_z) and still air")
        return _planar_problem(args, vehicle), options
    vehicle = vehicle.in_air(drag=args.drag, wind=args.wind)
    if args.method == "indirect":
        raise InputError("--method indirect is morbidi2021's planar method; use "
                         "--vehicle planar-morbidi2021 (or --method collocation)")
    if args.hard_terminal or args.terminal_hover:
        raise InputError("--hard-terminal and --terminal-hover are for the planar vehicle; "
                         "3D flights always end in hover, imposed exactly")
    if args.free_time:
        time_mode = FreeTime(args.tf_min, args.tf_max)
    elif args.min_time:
        time_mode = MinimumTime(args.tf_min, args.tf_max)
    elif args.energy_budget is not None:
        time_mode = FixedEnergy(args.energy_budget, eta=args.eta,
                                effort_weight=args.effort_weight, tf_min=args.tf_min,
                                tf_max=args.tf_max)
    else:
        time_mode = FixedTime(20.0 if args.tf is None else args.tf)
    goal = tuple(args.goal) if args.goal is not None else DEFAULT_GOAL
    start = tuple(args.start) if args.start is not None else (0.0, 0.0, 0.0)
    goal_yaw = args.goal_yaw
    if goal_yaw is None:
        goal_yaw = math.pi / 4 if args.goal is None else 0.0
    problem = Problem(vehicle=vehicle, goal=goal, time=time_mode, start=start,
                      start_yaw=args.start_yaw or 0.0, goal_yaw=goal_yaw,
                      max_rotor_accel=args.max_rotor_accel, state_bounds=_state_bounds(args),
                      regeneration=not args.no_regen, via=_waypoints(args))
    return problem, options


def _waypoints(args) -> tuple:
    """--via, --via-time, --via-stop as Waypoints."""
    from .problems import Waypoint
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


def _planar_problem(args, vehicle):
    from .problems import FixedTime, FreeTime, PlanarProblem
    for flag, value in (("--start-yaw", args.start_yaw), ("--goal-yaw", args.goal_yaw),
                        ("--energy-budget", args.energy_budget)):
        if value is not None:
            raise InputError(f"{flag} does not apply to the planar vehicle '{vehicle.name}'")
    if args.min_time:
        raise InputError("--min-time is for the 3D problem; the planar problem (morbidi2021) "
                         "has fixed or free end time")
    if args.inputs != "rotor-accel":
        raise InputError("--inputs thrust-torque is the 3D OCP-II; the planar model has "
                         "rotor-acceleration inputs")
    if args.free_time:
        time_mode = FreeTime(args.tf_min, args.tf_max)
    else:
        time_mode = FixedTime(PLANAR_DEFAULT["tf"] if args.tf is None else args.tf)
    goal = tuple(args.goal) if args.goal is not None else PLANAR_DEFAULT["goal"]
    start = tuple(args.start) if args.start is not None else PLANAR_DEFAULT["start"]
    return PlanarProblem(vehicle=vehicle, goal=goal, time=time_mode, start=start,
                         terminal_weight=None if args.hard_terminal else args.terminal_weight,
                         terminal_hover=args.terminal_hover,
                         max_rotor_accel=args.max_rotor_accel,
                         state_bounds=_state_bounds(args), regeneration=not args.no_regen,
                         via=_waypoints(args))


def summary(result) -> str:
    """Human-readable lines for a result."""
    v = result.verification
    lines = [
        f"vehicle        {result.vehicle}   problem {result.problem.get('kind')}   "
        f"goal {result.problem.get('goal')} m",
        f"energy         {result.energy_J:.2f} J  ({result.energy_J / 1e3:.4f} kJ)",
        f"end time       {result.tf_s:.4f} s",
        f"solver         {result.solver_name or result.solver}: "
        f"{result.solver_status}, {result.iterations} iterations{_passes_note(result)}, "
        f"{result.solve_time_s:.2f} s ({result.knots} knots, {result.method})",
    ]
    mesh = result.extra.get("mesh_history")
    if mesh:
        lines.append(
            "mesh           " + " -> ".join(str(r["knots"]) for r in mesh) + " knots, worst "
            "interval defect " + " -> ".join(f"{r['worst_defect_m']:.1e}" for r in mesh)
            + " m" + (f" ({result.extra['refinement_stopped']})"
                      if result.extra.get("refinement_stopped") else ""))
    if v:
        lines.append(
            f"verification   {'PASSED' if v.get('passed') else 'FAILED'}: re-simulated energy "
            f"{v.get('energy_resimulated_J', float('nan')):.2f} J (rel. error "
            f"{v.get('energy_rel_error', float('nan')):.1e}), end "
            f"{v.get('knot_terminal_position_error_m', float('nan')):.1e} m from the goal, "
            f"open loop {v.get('terminal_position_error_m', float('nan')):.2e} m "
            f"({'checked' if v.get('open_loop_check') == 'applied' else 'reported'}), rotor "
            f"speed {v.get('min_rotor_speed_rad_s', float('nan')):.1f}.."
            f"{v.get('max_rotor_speed_rad_s', float('nan')):.1f} rad/s")
        for w in v.get("warnings", []):
            lines.append(f"warning        {w}")
        failed = [k for k, ok in v.get("checks", {}).items() if not ok]
        if failed:
            lines.append(f"               failed checks: {', '.join(failed)}")
        opt = v.get("optimality")
        if opt:
            pg = opt.get("projected_gradient") or {}
            text = ", ".join(f"{k} {val:.3g}" for k, val in pg.items())
            ref = opt.get("reference_gradient_at_zero_input", {}).get("control")
            lines.append(f"optimality     projected gradient (eq. 18) {text}"
                         + (f" (at u = 0: {ref:.3g})" if ref else "")
                         + (f"; collocation costates vs adjoint, max rel. diff "
                            f"{opt['costate_max_rel_difference']:.2g}"
                            if "costate_max_rel_difference" in opt else ""))
    if result.objective_J is not None and result.problem.get("terminal_weight"):
        lines.insert(2, f"objective      {result.objective_J:.4f} J (energy + terminal "
                        f"penalty, alpha = {result.problem['terminal_weight']:g})")
    if result.battery:
        b = result.battery
        lines.append(f"battery        y1 {b['y1_start_As']:.0f} -> {b['y1_end_As']:.0f} A s, "
                     f"discharge {b['discharge_percent']:.2f} %")
    lines.append(f"success        {result.success}")
    return "\n".join(lines)


def _passes_note(result) -> str:
    notes = [f"{q['iterations']} before bounding {result.extra.get('between_knot_bounds')} "
             "intervals between knots" for q in result.extra.get("passes", [])[:1]]
    if result.extra.get("fixed_time_start"):
        notes.append(f"{result.extra['fixed_time_start']['iterations']} at fixed time first")
    c = result.extra.get("coarse")
    if c:
        notes.append(f"{c['iterations']} on {c['knots']} knots first")
    return f" (+ {'; '.join(notes)})" if notes else ""


def mesh_table(rows) -> str:
    """The mesh study as text: knots, energy, re-simulated energy, change, verified."""
    lines = [f"{'knots':>6s} {'energy_J':>12s} {'resimulated_J':>14s} {'change_J':>10s} verified"]
    previous = None
    for r in rows:
        change = "" if previous is None else f"{r['energy_J'] - previous:10.3f}"
        lines.append(f"{r['knots']:6d} {r['energy_J']:12.3f} {r['energy_resimulated_J']:14.3f} "
                     f"{change:>10s} {r['success']}")
        previous = r["energy_J"]
    return "\n".join(lines)


def cmd_solve(args) -> int:
    from .pipeline import solve
    from .verify import battery_summary

    problem, options = build_problem(args)
    _writable(args.out, "--out")
    if args.battery and args.inputs == "thrust-torque":
        raise InputError("--battery needs rotor states; not available with --inputs "
                         "thrust-torque")
    if args.battery and problem.vehicle.motor is None:  # say so before solving, not after
        raise InputError(f"--battery needs motor constants; vehicle '{problem.vehicle.name}' "
                         "is given by energy coefficients only")
    if args.no_regen and (args.inputs == "thrust-torque" or args.method == "indirect"):
        raise InputError("--no-regen is for the rotor-acceleration transcription (--method "
                         "collocation or transcription, --inputs rotor-accel)")
    if args.inputs == "thrust-torque":
        return _solve_thrust_torque(args, problem, options)
    if args.method == "indirect":
        from .indirect import IndirectOptions, solve_indirect
        result = solve_indirect(problem, IndirectOptions(steps=args.indirect_steps,
                                                         step_rule=args.step_rule))
    else:
        result = solve(problem, options, tolerances=_tolerances(args))
    if args.battery and result.solver_converged:
        from .scenarios import SCENARIO1_BATTERY
        result.battery = battery_summary(result, problem.vehicle, SCENARIO1_BATTERY)
    print(summary(result))
    if args.mesh_study and args.method == "indirect":
        raise InputError("--mesh-study is for the direct methods (collocation, transcription)")
    if args.mesh_study:
        from .pipeline import mesh_study
        n = options.knots
        rows = mesh_study(problem, knots=((n + 1) // 2, n, 2 * n - 1), options=options,
                          known={n: result})
        result.extra["mesh_study"] = rows
        print(mesh_table(rows))
    why = ""
    if not result.success:
        converged = result.solver_converged
        why = ("the solver did not converge" if not converged
               else "the verification disagrees with the solver")
        why += f" (status {result.solver_status})"
        if result.extra.get("refinement_stopped"):
            why += (f"; the mesh is too coarse for the accuracy and "
                    f"{result.extra['refinement_stopped']} (raise --max-knots or loosen "
                    "--defect-tol)")
        if result.extra.get("interrupted"):
            why = "interrupted (Ctrl-C): the last iterate is kept, unverified"
        elif problem.kind == "fixed_energy" and not converged:
            why += (f"; the energy budget {problem.time.energy_J:g} J may be infeasible for "
                    "this goal (try --free-time to see the least energy it needs)")
    return _finish(args, result, why)


def _finish(args, result, why: str) -> int:
    """Report a failure with its status, write ``--out`` (marked), return the exit code."""
    if not result.success:
        print(f"drake-energy: error: {why}", file=sys.stderr)
    if args.out:
        result.save(args.out)
        print(f"wrote {args.out}" + ("" if result.success else " (marked success: false)"))
    return 0 if result.success else 1


def _solve_thrust_torque(args, problem, options) -> int:
    from .thrust_torque import solve_thrust_torque
    r = solve_thrust_torque(problem, options)
    e = r.extra
    accel = ("" if e["rotor_accel_limit"] is None
             else f" (limit {e['rotor_accel_limit']:g})")
    print(f"vehicle        {r.vehicle}   problem OCP-II thrust/torque inputs   goal "
          f"{r.problem.get('goal')} m\n"
          f"energy         {r.energy_J:.2f} J (eq. 9, no acceleration term); full model on "
          f"the recovered rotors {e['energy_full_model_J']:.2f} J\n"
          f"end time       {r.tf_s:.4f} s\n"
          f"solver         {r.solver_name}: {r.solver_status}, {r.iterations} iterations, "
          f"{r.solve_time_s:.2f} s ({r.knots} knots)\n"
          f"rotors (eq. 2) max speed {e['recovered_rotor_speed_max']:.1f} rad/s (limit "
          f"{e['rotor_speed_limit']:g}), max |accel| {e['recovered_rotor_accel_max']:.0f} "
          f"rad/s^2{accel}\n"
          f"success        {r.success}")
    return _finish(args, r, f"the solver did not converge (status {r.solver_status})")


def cmd_baseline(args) -> int:
    from dataclasses import replace

    from .baseline import BaselineGains, simulate_baseline
    from .vehicle_files import get_vehicle
    vehicle = get_vehicle(args.vehicle, mass=args.mass)
    _writable(args.out, "--out")
    gains = BaselineGains.paper() if args.paper_gains else BaselineGains()
    if args.no_speed_limit:
        gains = replace(gains, limit_rotor_speed=False)
    d = _disturbance(args)
    r = simulate_baseline(vehicle, tuple(args.goal), tf=args.tf, psi_d=args.goal_yaw,
                          gains=gains, disturbance=None if d == type(d)() else d)
    v = r.verification
    print(f"vehicle        {r.vehicle}   closed-loop sliding-mode baseline   goal "
          f"{r.problem['goal']} m\n"
          f"energy         {r.energy_J:.2f} J  ({r.energy_J / 1e3:.4f} kJ, motors' e*i)\n"
          f"end            {r.solver_status}; final yaw {v['final_yaw_rad']:.3f} rad; rotor "
          f"speed {v['min_rotor_speed_rad_s']:.1f}..{v['max_rotor_speed_rad_s']:.1f} rad/s\n"
          f"simulation     {r.solve_time_s:.2f} s\n"
          f"success        {r.success}")
    return _finish(args, r, f"the closed loop did not reach the goal ({r.solver_status})")


def cmd_vehicles(args) -> int:
    from .vehicle_files import PRESETS, describe_vehicle, get_vehicle, preset_path
    if args.action == "show":
        if not args.vehicle:
            raise InputError("vehicles show needs a preset name or a vehicle .toml file")
        names = [args.vehicle]
    else:
        if args.vehicle:
            raise InputError(f"vehicles list takes no argument, got '{args.vehicle}' "
                             "(did you mean `vehicles show`?)")
        names = list(PRESETS)
    for i, name in enumerate(names):
        rows = describe_vehicle(get_vehicle(name))
        where = preset_path(name) if name in PRESETS else name
        print(("\n" if i else "") + f"{rows[0][1]}  ({where})")
        width = max(len(k) for k, _ in rows)
        for k, val in rows[1:]:
            print(f"  {k:<{width}}  {val}")
    return 0


def cmd_export(args) -> int:
    from .exports import export
    from .results import Result
    r = Result.load(args.result)
    out = _writable(args.out, "--out")
    n = export(r, out, fmt=args.format, rate=args.rate, home=args.home)
    print(f"wrote {out}: {n} {'waypoints' if args.format == 'mission' else 'samples'} "
          f"({args.format}, {r.tf_s:.2f} s of flight)")
    return 0


def cmd_track(args) -> int:
    from .results import Result
    from .tracking import summary, track
    r = Result.load(args.result)
    for path, flag in ((args.out, "--out"), (args.csv, "--csv"), (args.figure, "--figure")):
        _writable(path, flag)
    d = _disturbance(args)
    limits = dict(w_max=args.max_rotor_speed, max_rotor_accel=args.max_rotor_accel)
    if args.monte_carlo is not None:
        return _monte_carlo(args, r, d, limits)
    flown = track(r, d, vehicle=args.vehicle, end_tol=args.end_tol, **limits)
    print(summary(flown))
    if args.baseline:
        print(_baseline_comparison(r, d, flown, args.vehicle))
    if args.figure:
        from .plots import plot_tracking
        plot_tracking(flown).savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")
    return _finish(args, flown, f"the tracked flight ends "
                                f"{flown.extra['terminal_error_m']:.3f} m from the planned end")


def _baseline_comparison(r, d, flown, vehicle) -> str:
    """The sliding-mode baseline under the same disturbance, to the same goal, in the same
    time: its energy and end error against the tracked optimum."""
    from .baseline import simulate_baseline
    from .tracking import planned_vehicle
    p = r.problem
    if p.get("model") != "quadrotor3d":
        raise InputError("--baseline is morbidi2016's 3D controller; this result is planar")
    b = simulate_baseline(planned_vehicle(r, vehicle), tuple(p["goal"]), tf=r.tf_s,
                          psi_d=p.get("goal_yaw", 0.0), disturbance=d)
    err = b.verification["terminal_position_error_m"]
    saved = b.energy_J - flown.energy_J
    return (f"baseline       sliding mode, same disturbance: {b.energy_J:.2f} J, ends "
            f"{err * 100:.2f} cm from the goal\n"
            f"saving         {saved:.2f} J ({100 * saved / b.energy_J:.2f} %) by the "
            "optimal trajectory + tracking")


def _monte_carlo(args, r, d, limits) -> int:
    import math

    from .sweep import MC_COLUMNS, Interrupted, monte_carlo, write_done, write_rows
    if not args.csv:
        raise InputError("--monte-carlo writes its draws to --csv FILE")
    try:
        rows = monte_carlo(r, d, args.monte_carlo, vehicle=args.vehicle,
                           workers=args.workers, dask_scheduler=args.dask_scheduler,
                           mass_spread=args.mass_spread, thrust_spread=args.thrust_spread,
                           **limits)
    except Interrupted as stop:
        write_done(stop, args.csv, MC_COLUMNS, "draws")
        raise
    write_rows(rows, args.csv, MC_COLUMNS)
    flown = [row for row in rows if row.get("realized_energy_J") is not None]
    ok = sum(row["success"] for row in rows)
    print(f"wrote {args.csv}: {len(rows)} draws, {ok} within {args.end_tol:g} m")
    if flown:
        e = [row["realized_energy_J"] for row in flown]
        t = [row["terminal_error_m"] for row in flown]
        mean = sum(e) / len(e)
        sd = math.sqrt(sum((v - mean) ** 2 for v in e) / max(1, len(e) - 1))
        print(f"energy         planned {flown[0]['planned_energy_J']:.2f} J, realized "
              f"{mean:.2f} +- {sd:.2f} J (min {min(e):.2f}, max {max(e):.2f})\n"
              f"end error      mean {100 * sum(t) / len(t):.2f} cm, max {100 * max(t):.2f} cm")
    if args.figure:
        from .plots import plot_monte_carlo
        plot_monte_carlo(rows).savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")
    return 0 if ok == len(rows) else 1


INTERRUPTED = 130  # the shell's exit code for Ctrl-C


def _on_interrupt(signum, frame):
    """First Ctrl-C: solves stop after their current iteration and keep their last iterate
    (written to --out, marked unconverged); a second one aborts at once."""
    from .solvers import STOP, request_stop
    if STOP.is_set():
        raise KeyboardInterrupt
    request_stop()
    print("\ndrake-energy: stopping after the current iteration (Ctrl-C again to abort)",
          file=sys.stderr, flush=True)


def main(argv=None) -> int:
    import signal
    import threading

    from .solvers import STOP
    parser = _parser()
    args = parser.parse_args(argv)
    commands = {"solve": cmd_solve, "sweep": cmd_sweep, "plot": cmd_plot,
                "replay": cmd_replay, "reproduce": cmd_reproduce, "baseline": cmd_baseline,
                "vehicles": cmd_vehicles, "export": cmd_export, "track": cmd_track}
    if args.command not in commands:
        parser.error(f"unknown command {args.command}")
    handler = None
    if threading.current_thread() is threading.main_thread():
        handler = signal.signal(signal.SIGINT, _on_interrupt if args.command == "solve"
                                else signal.default_int_handler)
    if args.command in ("plot", "sweep", "reproduce", "track"):  # files, never a window
        import matplotlib
        matplotlib.use("Agg")
    STOP.clear()
    try:
        code = commands[args.command](args)
        if STOP.is_set():
            print("drake-energy: interrupted", file=sys.stderr)
            return INTERRUPTED
        return code
    except InputError as e:
        print(f"drake-energy: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ndrake-energy: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:  # output piped into `head` and the like
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        STOP.clear()
        if handler is not None:
            signal.signal(signal.SIGINT, handler)


if __name__ == "__main__":
    sys.exit(main())
