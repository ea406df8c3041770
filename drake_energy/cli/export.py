"""``drake-energy export``: a result's flight sampled at a rate, in one of
``exports.FORMATS`` (CSV, NPZ, setpoints, QGC mission)."""

from __future__ import annotations

from .common import _writable

DESCRIPTION = ("Sample the result's own interpolants (cubic Hermite states and "
               "first-order-hold inputs for collocation, zero-order hold for transcription) "
               "at --rate and write them.")
DEFAULT_FORMAT = "csv"


def add_arguments(p) -> None:
    """The ``export`` command's arguments: the formats, their contents and default rates
    are ``exports.FORMATS``."""
    from ..exports import FORMATS
    holds = {}  # what a format holds -> the formats that hold it, in order
    for name, f in FORMATS.items():
        holds.setdefault(f.holds, []).append(name)
    rate = FORMATS[DEFAULT_FORMAT].rate
    other_rates = "".join(f"; {f.rate:g} for --format {name}" for name, f in FORMATS.items()
                          if f.rate != rate)
    p.add_argument("result", help="result JSON written by solve --out")
    p.add_argument("--format", default=DEFAULT_FORMAT, choices=list(FORMATS),
                   help="; ".join(f"{'/'.join(names)}: {text}" for text, names in holds.items()))
    p.add_argument("--rate", type=float,
                   help=f"samples per second [Hz] (default: {rate:g}{other_rates})")
    p.add_argument("--home", type=float, nargs=3, metavar=("LAT", "LON", "ALT"),
                   help="--format mission: the home point [deg, deg, m]; x points east, y "
                        "north, z up, from it (default: 0 0 0)")
    p.add_argument("--out", required=True, help="file to write")


def run(args) -> int:
    from ..exports import FORMATS, export
    from ..results import Result
    r = Result.load(args.result)
    out = _writable(args.out, "--out")
    n = export(r, out, fmt=args.format, rate=args.rate, home=args.home)
    print(f"wrote {out}: {n} {FORMATS[args.format].counts} "
          f"({args.format}, {r.tf_s:.2f} s of flight)")
    return 0
