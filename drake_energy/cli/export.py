"""``drake-energy export``: a result's flight sampled at a rate, in one of
``exports.FORMATS`` (CSV, NPZ, setpoints, QGC WPL mission, QGroundControl .plan)."""

from __future__ import annotations

import sys

from .common import _writable

DESCRIPTION = ("Sample the result's own interpolants (cubic Hermite states and "
               "first-order-hold inputs for collocation, zero-order hold for transcription) "
               "at --rate and write them.  World frame ENU (x east, y north, z up; yaw from "
               "east, counter-clockwise); the missions in latitude, longitude, altitude "
               "above home and compass headings.")
DEFAULT_FORMAT = "csv"


def add_arguments(p) -> None:
    """The ``export`` command's arguments: the formats, their contents and default rates
    are ``exports.FORMATS``."""
    from ..outputs.exports import ACCEPTANCE_RADIUS_M, FORMATS, FRAMES, MISSION_ITEM_LIMIT
    holds = {}  # what a format holds -> the formats that hold it, in order
    for name, f in FORMATS.items():
        holds.setdefault(f.holds, []).append(name)
    rate = FORMATS[DEFAULT_FORMAT].rate
    other_rates = "".join(f"; {f.rate:g} for --format {name}" for name, f in FORMATS.items()
                          if f.rate != rate)
    missions = "/".join(name for name, f in FORMATS.items() if f.mission)
    p.add_argument("result", help="result JSON written by solve --out")
    p.add_argument("--format", default=DEFAULT_FORMAT, choices=list(FORMATS),
                   help="; ".join(f"{'/'.join(names)}: {text}" for text, names in holds.items()))
    p.add_argument("--rate", type=float,
                   help=f"samples per second [Hz]; for --format {missions} those the "
                        f"waypoints are kept from (default: {rate:g}{other_rates})")
    p.add_argument("--frame", default="enu", choices=list(FRAMES),
                   help="--format setpoints: the world frame; enu: x east, y north, z up, "
                        "yaw from east, counter-clockwise; ned (PX4 offboard): x north, y "
                        "east, z down, yaw from north, clockwise (default: enu)")
    p.add_argument("--home", type=float, nargs=3, metavar=("LAT", "LON", "ALT"),
                   help=f"--format {missions}: the home point [deg, deg, m]; x points east, "
                        f"y north, z up, from it (default: 0 0 0)")
    p.add_argument("--acceptance-radius", type=float, default=ACCEPTANCE_RADIUS_M,
                   metavar="M",
                   help=f"--format {missions}: a waypoint each time the path has moved this "
                        f"far from the last one, and its acceptance radius [m] (default: "
                        f"{ACCEPTANCE_RADIUS_M:g}); more than {MISSION_ITEM_LIMIT} items "
                        f"are warned about")
    p.add_argument("--out", required=True, help="file to write")


def check(args) -> None:
    """The result file, the rate, the home point and the radius, before pydrake loads."""
    from . import checks as c
    from ..outputs.results import Result
    Result.load(args.result)
    from ..outputs.exports import _home
    c.positive("--rate", args.rate, "Hz", hi=1e4)
    if args.home is not None:
        _home(args.home)  # the latitude and longitude, as the exports say them
    c.home(args.home)
    c.positive("--acceptance-radius", args.acceptance_radius, "m", hi=c.MAX_COORDINATE_M)


def run(args) -> int:
    from ..outputs.exports import FORMATS, attitude_warning, export, mission_warning
    from ..outputs.results import Result
    r = Result.load(args.result)
    out = _writable(args.out, "--out")
    f = FORMATS[args.format]
    n = export(r, out, fmt=args.format, rate=args.rate, home=args.home, frame=args.frame,
               acceptance_radius=args.acceptance_radius)
    frame = f", {args.frame.upper()}" if args.format == "setpoints" else ""
    home = ("; no --home: placed at latitude 0, longitude 0, altitude 0 m (give --home LAT "
            "LON ALT of the take-off point)" if f.mission and args.home is None else "")
    print(f"wrote {out}: {n} {f.counts} ({args.format}{frame}, {r.tf_s:.2f} s of flight"
          f"{home})")
    for warning in (mission_warning(n) if f.mission else None,
                    attitude_warning(r) if f.positions else None):
        if warning:
            print(warning, file=sys.stderr)
    return 0
