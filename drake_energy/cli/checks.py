"""The commands' numbers checked up front, before any heavy module loads: every flag that
takes a number has a finite, sensible range, and a value outside it is refused in one line
naming the flag and the range (``InputError``, exit 2).

The ranges are the problem's own where it has one (knots, flight time), else a bound far
beyond any flight of these vehicles, so that nothing unbounded (1e300, nan, inf) reaches a
solver, an integrator or a file.  Each command's ``check(args)`` calls these.
"""

from __future__ import annotations

import math

from ..core.errors import InputError

# the largest coordinate [m]: 1000 km, far more than any of these vehicles flies on a
# battery (the rest-to-rest bound refuses the flights too long for their time with the
# number; this keeps nan, inf and 1e300 from reaching it)
MAX_COORDINATE_M = 1e6
MAX_ALTITUDE_M = 1e5  # --home's altitude [m]: 100 km, the edge of space
# |yaw| [rad]: two turns either way (the problem's yaw is a state, not an angle mod 2 pi;
# beyond this the verification's replay and the solve run on without meaning)
MAX_YAW_RAD = 4 * math.pi
# a tracked flight's initial position error [m]: beyond it the linearised controller (and
# the question) has no meaning, and Drake's integrator fails on the flight
MAX_START_OFFSET_M = 100.0
# the largest wind [m/s]: above the strongest gust measured on Earth, 113.3 m/s (Barrow
# Island, 1996; WMO Archive of Weather and Climate Extremes)
MAX_WIND_M_S = 150.0
MAX_COUNT = 100_000  # Monte Carlo draws, iterations, steps: what a person means to wait for
MAX_ITERATIONS = 1_000_000
MAX_KNOTS = 2001  # transcription.options.MAX_KNOTS (a test keeps them the same)
DEFAULT_MAX_KNOTS = 401  # solve --max-knots when not given (or --knots, if more)


def _say(value) -> str:
    """A value as the user typed it (floats with %g)."""
    return f"{value:g}" if isinstance(value, float) else repr(value)


def number(flag: str, value, *, lo: float = -math.inf, hi: float = math.inf,
           lo_open: bool = False, unit: str = "", what: str = "number") -> None:
    """Refuse ``value`` unless finite and in [lo, hi] ((lo, hi] with ``lo_open``)."""
    if value is None:
        return
    inside = math.isfinite(value) and (value > lo if lo_open else value >= lo) and value <= hi
    if inside:
        return
    u = f" {unit}" if unit else ""
    if lo == -math.inf and hi == math.inf:
        rule = f"a finite {what}{u}"
    elif hi == math.inf:
        rule = f"a finite {what} {'>' if lo_open else '>='} {lo:g}{u}"
    elif lo == -hi and not lo_open:
        rule = f"a finite {what} within +-{hi:g}{u}"
    else:
        rule = f"a finite {what} in {'(' if lo_open else '['}{lo:g}, {hi:g}]{u}"
    raise InputError(f"{flag} must be {rule}, got {_say(value)}")


UNIT_WORDS = {"s": "seconds", "m": "metres"}


def positive(flag: str, value, unit: str = "", *, hi: float = math.inf) -> None:
    """A finite number > 0 (and <= hi), said as "a positive number of metres"."""
    if value is None or (math.isfinite(value) and 0 < value <= hi):
        return
    words = UNIT_WORDS.get(unit, unit)
    raise InputError(f"{flag} must be a positive number" + (f" of {words}" if words else "")
                     + (f" (at most {hi:g})" if hi < math.inf else "") + f", got {_say(value)}")


def nonnegative(flag: str, value, unit: str = "", *, hi: float = math.inf) -> None:
    """A finite number >= 0 (and <= hi)."""
    number(flag, value, lo=0.0, hi=hi, unit=unit)


def count(flag: str, value, *, lo: int = 1, hi: int = MAX_COUNT, note: str = "") -> None:
    """An integer in [lo, hi] (``note``: said after the value)."""
    if value is not None and not lo <= value <= hi:
        raise InputError(f"{flag} must be an integer from {lo} to {hi}, got {value}{note}")


def coordinates(flag: str, values, *, bound: float = MAX_COORDINATE_M) -> None:
    """Positions [m]: each finite, within +-bound."""
    for v in values or ():
        if not (math.isfinite(v) and abs(v) <= bound):
            raise InputError(f"{flag} takes finite coordinates within +-{bound:g} m, got "
                             + " ".join(_say(c) for c in values))


def yaw(flag: str, value) -> None:
    """A yaw [rad] within +-MAX_YAW_RAD (two turns)."""
    if value is not None and not (math.isfinite(value) and abs(value) <= MAX_YAW_RAD):
        raise InputError(f"{flag} must be a finite yaw within +-4 pi rad (+-{MAX_YAW_RAD:.2f}, "
                         f"two turns either way), got {_say(value)}")


def speeds(flag: str, values) -> None:
    """A velocity [m/s] (wind): finite components, its speed at most MAX_WIND_M_S (how
    much wind a flight can hold against is ``params.check_wind``'s to say, with the
    number)."""
    if values is None:
        return
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{flag} must be finite components [m/s], got "
                         + " ".join(_say(v) for v in values))
    if math.hypot(*values) > MAX_WIND_M_S:
        raise InputError(f"{flag} must be a wind of at most {MAX_WIND_M_S:g} m/s (beyond any "
                         "measured on Earth), got " + " ".join(_say(v) for v in values))


def home(values) -> None:
    """``--home LAT LON ALT``: latitude in [-90, 90] deg, longitude in [-180, 180] deg, a
    finite altitude within +-MAX_ALTITUDE_M."""
    if values is None:
        return
    lat, lon, alt = values
    number("--home LAT", lat, lo=-90.0, hi=90.0, unit="deg", what="latitude")
    number("--home LON", lon, lo=-180.0, hi=180.0, unit="deg", what="longitude")
    number("--home ALT", alt, lo=-MAX_ALTITUDE_M, hi=MAX_ALTITUDE_M, unit="m",
           what="altitude")


def disturbance(args, dim: int = 3) -> None:
    """The flags of ``common.add_disturbance`` (track, baseline) for a flight in ``dim``
    dimensions: ``params.Disturbance``'s own checks (finite wind and drag, positive model
    errors, gusts >= 0), then the bounds it leaves open."""
    from .common import MODEL_ERRORS
    from .common import disturbance as made
    offset = args.start_offset
    if offset is not None:
        if len(offset) != dim:  # (one short was padded with 0: a 1.8 km divergence)
            raise InputError(f"--start-offset takes {'DX DY DZ' if dim == 3 else 'DX DZ'} [m]"
                             f" for this {dim}D flight, got {len(offset)} number"
                             f"{'s' if len(offset) != 1 else ''}: "
                             + " ".join(_say(c) for c in offset))
        if not (all(math.isfinite(c) for c in offset)
                and math.sqrt(sum(c * c for c in offset)) <= MAX_START_OFFSET_M):
            raise InputError(f"--start-offset must be a finite initial error of at most "
                             f"{MAX_START_OFFSET_M:g} m, got "
                             + " ".join(_say(c) for c in offset))
    speeds("--wind", args.wind)
    made(args)
    number("--gusts", args.gusts, lo=0.0, hi=MAX_WIND_M_S / 3, unit="m/s",
           what="standard deviation")
    positive("--gust-bandwidth", args.gust_bandwidth, "Hz", hi=1e3)
    count("--seed", args.seed, lo=0, hi=2**32 - 1)
    for c in args.drag or ():
        nonnegative("--drag", c, "1/s", hi=1e3)
    for name in MODEL_ERRORS:
        positive(f"--{name}-error", getattr(args, f"{name}_error"), hi=100.0)
        _factor_warning(name, getattr(args, f"{name}_error"))


def _factor_warning(name: str, factor) -> None:
    """One line on stderr for a model error below 0.5: the flag is a factor (1.1 = +10 %),
    and 0.03 read as "+3 %" flies a vehicle of 3 % of the planned one (it flies as asked)."""
    if factor is not None and factor < 0.5:
        import sys
        print(f"warning: --{name}-error is a factor of the planned {name} (1.1 = +10 %): "
              f"{_say(factor)} flies {100 * factor:g} % of it", file=sys.stderr, flush=True)


def parallel(args) -> None:
    """--workers of ``common.add_parallel``."""
    count("--workers", getattr(args, "workers", None), hi=1024)
