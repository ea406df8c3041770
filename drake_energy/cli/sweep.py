"""``drake-energy sweep``: a vehicle parameter over missions (free end time), one CSV row
per solve."""

from __future__ import annotations

from .common import VEHICLE_HELP, _writable, add_parallel, save_figure, study_rows

DESCRIPTION = ("Solve the open-final-time problem for every mission and value, in parallel "
               "worker processes (or on a Dask cluster); one CSV row per solve.")


def add_arguments(p) -> None:
    """The ``sweep`` command's arguments; the parameters are ``sweep.PARAMS``."""
    from ..apps.sweep import PARAMS
    p.add_argument("--vehicle", default="q1", help=VEHICLE_HELP)
    p.add_argument("--goal", type=float, nargs=3, action="append", metavar=("X", "Y", "Z"),
                   help="a mission's goal [m]; repeat for more missions")
    p.add_argument("--param", required=True, help="one of: " + ", ".join(
        f"{k} ({v})" for k, v in PARAMS.items()))
    p.add_argument("--values", type=float, nargs="+", required=True,
                   help="the parameter's values, in its unit (see --param)")
    p.add_argument("--knots", type=int, default=61, help="collocation knots per solve")
    add_parallel(p, what="solves")
    p.add_argument("--figure", help="also write the energy/time figure (PNG) here")
    p.add_argument("--out", required=True,
                   help="CSV file to write (one row per solve: energy [J], end time [s], ...)")


def check(args) -> None:
    """The goals, the values, the knots and the workers, before pydrake loads (the rest:
    ``sweep.make_jobs``)."""
    from . import checks as c
    for goal in args.goal or ():
        c.coordinates("--goal", goal)
    for v in args.values:
        c.number("--values", v, lo=-1e9, hi=1e9)
    from types import SimpleNamespace

    from ..vehicles.files import get_vehicle
    from .solve import least_knots
    # each solve is solve's collocation with rotor accelerations: its least knot count (2
    # here was accepted, and every solve then failed overconstrained, exit 1)
    least, why = least_knots(get_vehicle(args.vehicle), SimpleNamespace(
        inputs="rotor-accel", method="collocation", hard_terminal=False, terminal_hover=False))
    c.count("--knots", args.knots, lo=least, hi=c.MAX_KNOTS, note=f" ({why})")
    c.parallel(args)


def run(args) -> int:
    from ..apps.sweep import COLUMNS, make_jobs, run_sweep
    jobs = make_jobs(args.vehicle, args.goal, args.param, args.values, knots=args.knots)
    _writable(args.out, "--out")
    _writable(args.figure, "--figure")
    rows = study_rows(lambda: run_sweep(jobs, workers=args.workers,
                                        dask_scheduler=args.dask_scheduler),
                      args.out, COLUMNS, "solves")
    failed = sum(not r["success"] for r in rows)
    print(f"wrote {args.out}: {len(rows)} solves, {len(rows) - failed} verified, "
          f"{failed} failed")
    for r in rows:
        print(f"  M({r['goal']}) {r['param']}={r['value']:g}: {r['energy_J']:.1f} J, "
              f"{r['tf_s']:.3f} s, {r['status']}")
    if args.figure:
        from ..outputs.plots import plot_sweep
        save_figure(plot_sweep(rows), args.figure, dpi=120)
    return 0 if failed == 0 else 1
