"""What the commands share: the help formatter, the vehicle flag's help, the solver progress
line, the output checks, the exit code of a flight, figures and studies written to files,
and the flag groups used by more than one command (disturbance, tolerances)."""

from __future__ import annotations

import argparse
import math
import sys

from ..core.errors import InputError
from ..vehicles.files import PRESETS
from .signals import INTERRUPTED  # 130, the shell's exit code for Ctrl-C

DEFAULT_GOAL = (4.0, 5.0, 6.0)  # morbidi2016 scenario 1

VEHICLE_HELP = (f"vehicle: a preset ({', '.join(PRESETS)}) or the path of a vehicle .toml "
                "file; `drake-energy vehicles` lists them")


def add_vehicle(a, *, default: str) -> None:
    """--vehicle (a preset or a file) and --mass, as ``solve`` and ``baseline`` take them."""
    a.add_argument("--vehicle", default=default, help=VEHICLE_HELP)
    a.add_argument("--mass", type=float, help="all-up mass [kg] (default: the preset's)")


def add_parallel(a, *, what: str) -> None:
    """Where a study's ``what`` (solves, draws) run: local processes or a Dask cluster."""
    a.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    a.add_argument("--dask-scheduler", metavar="ADDRESS",
                   help=f"run the {what} on this Dask distributed scheduler instead")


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
            from ..core.progress import said
            said()
        return False


def _writable(path, flag: str, *, directory: bool = False):
    """Make sure ``path`` can be written before any work: create its folder (or the folder
    itself), and refuse with the flag's name when that is impossible."""
    import os
    from pathlib import Path
    if path is None:
        return None
    if not str(path).strip():  # Path("") is the working directory: never what was meant
        raise InputError(f"{flag} is empty: give a {'folder' if directory else 'file'} name")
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
    if not directory and not p.exists():  # access() says yes to root on /sys and /proc:
        try:  # create it, for real, and take it back
            p.touch()
            p.unlink()
        except OSError as e:
            raise InputError(f"cannot write {flag} {path}: {e.strerror or e}") from None
    return p


def _finish(args, result, why: str) -> int:
    """Report a failure with its status, write ``--out`` (marked), return the exit code
    (130 for a result stopped by Ctrl-C: its reason is said here, once)."""
    from .signals import say_on_interrupt
    say_on_interrupt(None)  # a result exists now: a press from here on is said plainly
    interrupted = bool(result.extra.get("interrupted"))
    if not result.success:
        print(f"drake-energy: {'' if interrupted else 'error: '}{why}", file=sys.stderr)
    if args.out:
        path = args.out
        try:
            result.save(path)
        except OSError as e:  # checked before the solve, so the disk filled or it vanished
            import tempfile
            path = tempfile.NamedTemporaryFile(prefix="drake_energy_", suffix=".json",
                                               delete=False).name
            result.save(path)
            print(f"drake-energy: error: cannot write --out {args.out} ({e.strerror or e}); "
                  f"the result is saved in {path}", file=sys.stderr)
        print(f"wrote {path}" + ("" if result.success else " (marked success: false)"))
    return INTERRUPTED if interrupted else 0 if result.success else 1


def save_figure(fig, path, *, dpi: int = 110) -> None:
    """Write a matplotlib figure as PNG and say so."""
    fig.savefig(path, dpi=dpi)
    print(f"wrote {path}")


def study_rows(run, path, columns: list, what: str) -> list:
    """The rows of a parallel study ``run()`` (a sweep, the Monte Carlo), written to the CSV
    ``path``; after Ctrl-C the rows done are written, said on stderr, and the interrupt goes
    on."""
    from ..apps.sweep import Interrupted, write_done, write_rows
    try:
        rows = run()
    except Interrupted as stop:
        write_done(stop, path, columns, what)
        raise
    write_rows(rows, path, columns)
    return rows


# the flown vehicle's model errors: --NAME-error F is Disturbance's NAME_factor
MODEL_ERRORS = {"mass": "flown mass = F x planned mass [-]",
                "inertia": "flown inertia = F x planned inertia [-]",
                "thrust": "flown propeller thrust and drag factors = F x planned [-]",
                "resistance": "flown motor resistance = F x planned [-] (energy only)"}


def add_disturbance(a) -> None:
    """The disturbance flags shared by ``track`` and ``baseline``."""
    a.add_argument("--wind", type=float, nargs=3, metavar=("VX", "VY", "VZ"),
                   help="constant wind, world frame [m/s]; it acts through the body drag "
                        "(--drag, or the vehicle's reference_drag: Phantom 2 0.3 1/s)")
    a.add_argument("--gusts", type=float, default=0.0, metavar="SIGMA",
                   help="seeded band-limited gusts: standard deviation per axis [m/s]")
    a.add_argument("--gust-bandwidth", type=float, default=0.5, metavar="HZ",
                   help="corner frequency of the gusts [Hz]")
    a.add_argument("--seed", type=int, default=0, help="seed of the gusts (first draw)")
    a.add_argument("--drag", type=float, nargs=3, metavar=("BX", "BY", "BZ"),
                   help="the flown vehicle's body-frame drag [1/s] (default: the plan's, "
                        "or the vehicle's reference drag in wind)")
    for name, flown in MODEL_ERRORS.items():
        a.add_argument(f"--{name}-error", type=float, default=1.0, metavar="F", help=flown)
    a.add_argument("--start-offset", type=float, nargs="+", metavar="D",
                   help="initial position error [m]: DX DY DZ (planar: DX DZ) (default: "
                        "none)")


def disturbance(args):
    """The ``params.Disturbance`` of the flags :func:`add_disturbance` added."""
    from ..vehicles.params import Disturbance
    offset = tuple(args.start_offset or ())
    offset = offset + (0.0,) * (3 - len(offset)) if len(offset) <= 3 else offset
    factors = {f"{name}_factor": getattr(args, f"{name}_error") for name in MODEL_ERRORS}
    return Disturbance(wind=tuple(args.wind or (0.0, 0.0, 0.0)), gust_sigma=args.gusts,
                       gust_bandwidth_hz=args.gust_bandwidth, initial_offset=offset,
                       drag=tuple(args.drag) if args.drag else None, seed=args.seed, **factors)


def add_tolerances(a) -> None:
    """The verification's accuracy flags (``solve``)."""
    a.add_argument("--defect-tol", type=float, default=1e-3, metavar="M",
                   help="accuracy: each interval replayed from its knot must land within M "
                        "metres (and M radians) of the next knot")
    a.add_argument("--end-tol", type=float, default=0.05, metavar="M",
                   help="accuracy: the flight must end within M metres of the goal")


def tolerances(args):
    """The verification's accuracy from --defect-tol and --end-tol."""
    from ..verification.verify import Tolerances
    for flag, value in (("--defect-tol", args.defect_tol), ("--end-tol", args.end_tol)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{flag} must be a positive number of metres, got {value}")
    return Tolerances(defect_position_m=args.defect_tol, defect_attitude_rad=args.defect_tol,
                      position_m=args.end_tol)


def say_compiled(flag: str, asked: bool, extra: dict, key: str) -> None:
    """What ``flag`` did where it was ``asked``: ``extra[key]`` (the result file's) "compiled"
    or why not, and :func:`compile_note`'s line when not."""
    if not asked:
        return
    from ..solvers import compiled
    extra[key] = compiled.last_fallback() or "compiled"
    note = compile_note(flag, asked)
    if note:
        print(note)


def compile_note(flag: str, asked: bool) -> str | None:
    """The summary's line when ``flag`` (--compile, --replan-compile) asked for compiled
    blocks and the last of them stayed in CasADi's virtual machine (solvers.compiled: no
    working C compiler, or a cache it cannot write): the same result, not the speed."""
    if not asked:
        return None
    from ..solvers import compiled
    why = compiled.last_fallback()
    return None if why is None else (f"note           {flag}: the blocks stayed in CasADi's "
                                     f"virtual machine, {why}: the same result, uncompiled")
