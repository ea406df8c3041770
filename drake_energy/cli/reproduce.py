"""``drake-energy reproduce PAPER``: a paper's cases solved into report.md and figures."""

from __future__ import annotations

from .common import _writable


# reports.PAPERS' names (here so that checking them loads no solver; a test keeps them the
# same)
PAPERS = ("morbidi2016", "ganchaudhuri", "morbidi2021", "rehberg2023")
# problems.benchmark.PROBLEMS' names (the same: a test keeps them so)
REHBERG_PROBLEMS = ("simple_flight", "obstacle_flight", "recovery_flight", "flip", "loop")


def add_arguments(p) -> None:
    """The ``reproduce`` command's arguments (the papers: ``reports.PAPERS``)."""
    p.add_argument("paper", help="which paper's tables: morbidi2016, morbidi2021, "
                                 "ganchaudhuri or rehberg2023 (the field's benchmark)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quick", action="store_true", help="fewer cases and knots")
    p.add_argument("--only", action="extend", nargs="+", default=None, metavar="PROBLEM",
                   help="rehberg2023: solve only these problems (one or more, or the flag "
                        "repeated): " + ", ".join(REHBERG_PROBLEMS))


def check(args) -> None:
    """The paper's name and the problems of --only, before pydrake loads."""
    from ..core.errors import InputError
    if args.paper not in PAPERS:
        raise InputError(f"unknown paper '{args.paper}'; known: {', '.join(PAPERS)}")
    if args.only and args.paper != "rehberg2023":
        raise InputError("--only picks rehberg2023's problems; the other papers have none")
    if args.quick and args.paper == "rehberg2023":
        raise InputError("--quick has no effect on rehberg2023: its problems have one size "
                         "(pick fewer with --only)")
    if args.only:  # each once, in the order asked (twice was solved and drawn twice)
        args.only = list(dict.fromkeys(args.only))
    for name in args.only or ():
        if name not in REHBERG_PROBLEMS:
            raise InputError(f"unknown rehberg2023 problem '{name}' (--only); known: "
                             + ", ".join(REHBERG_PROBLEMS))


def run(args) -> int:
    from ..apps.reports import reproduce
    from .signals import NO_RESULT, say_on_interrupt
    _writable(args.out, "--out", directory=True)
    # every case is solved before any file is written (a press stops the run there;
    # ``writing`` says when that begins)
    say_on_interrupt(f"{NO_RESULT}nothing written to --out {args.out}")
    report = reproduce(args.paper, args.out, quick=args.quick, only=args.only,
                       writing=lambda: say_on_interrupt(
                           f"while writing --out {args.out}: its files may be incomplete"))
    print(report.read_text())
    print(f"wrote {report}")
    if args.paper == "rehberg2023":  # a problem that failed the benchmark's test: exit 1
        import json
        names = args.only or REHBERG_PROBLEMS
        files = [report.parent / f"{n}.json" for n in names]
        if not all(json.loads(f.read_text())["checks"]["success"] for f in files):
            return 1
    return 0
