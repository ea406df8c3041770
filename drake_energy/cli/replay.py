"""``drake-energy replay``: results flown in MeshCat (a browser) or recorded into a page."""

from __future__ import annotations

from ..core.errors import InputError
from .common import _writable


def add_arguments(p) -> None:
    """The ``replay`` command's arguments."""
    p.add_argument("result", nargs="+",
                   help="result JSON(s) written by solve/baseline --out; several play side "
                        "by side (e.g. the optimum and the baseline)")
    p.add_argument("--html", metavar="OUT.html",
                   help="record the animation into a standalone page and exit")
    p.add_argument("--spin-scale", type=float, default=0.02,
                   help="propeller animation rate relative to the true rotor speed")
    p.add_argument("--no-wait", action="store_true",
                   help="exit after playing once instead of serving until Ctrl-C")


def check(args) -> None:
    """The result files and --spin-scale, before pydrake loads."""
    from . import checks as c
    from ..outputs.results import Result
    for f in args.result:
        Result.load(f)
    c.nonnegative("--spin-scale", args.spin_scale, hi=1e3)


def run(args) -> int:
    from ..outputs.replay import replay, start_meshcat, write_html
    from ..outputs.results import Result
    rs = [Result.load(f) for f in args.result]
    _writable(args.html, "--html")
    if args.spin_scale < 0:
        raise InputError(f"--spin-scale must be >= 0, got {args.spin_scale}")
    tf = max(r.tf_s for r in rs)
    if args.html:
        write_html(rs, args.html, spin_scale=args.spin_scale)
        print(f"wrote {args.html} ({tf:.2f} s of flight; open it in any browser)")
        return 0
    from ..core.progress import stage
    from .signals import pressed
    meshcat = start_meshcat()
    print(f"MeshCat: {meshcat.web_url()}  (open it; playing {tf:.2f} s in real time)",
          flush=True)
    # a stage: a press that C code swallowed during the imports (pydrake's) is raised here
    with stage("playing the flight in real time"):
        replay(rs, meshcat=meshcat, realtime=True, spin_scale=args.spin_scale)
    if not args.no_wait:
        import time
        print("replay recorded; use the page's Animation controls to play it again. "
              "Ctrl-C to quit.")
        try:
            while not pressed():  # also a press the playback's C++ swallowed
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
    return 0
