"""End to end: what a user waits for, before and after, in one run (issue 21's table).

    python benchmarks/bench_e2e.py                       # every row, before and after
    python benchmarks/bench_e2e.py --rows solve track    # some rows
    python benchmarks/bench_e2e.py --no-before           # this tree only
    python benchmarks/bench_e2e.py --before <git ref>    # another "before"

Every row is a process, run once in this tree and once in a git worktree of ``--before``
(default f92847e, the last commit before the speed work: the verification replayed Python
LeafSystems, the TVLQR came from Drake's regulator through AutoDiff, the indirect method
looped over RK4 steps in Python, the package imported every module).  Each tree runs its
own code (``PYTHONPATH``), with its own result files.  Wall times are process start to
exit (before_s, after_s); the in-process rows' targets are about the times measured inside
the process, in their details column.  Idle machine, 2 cores: run nothing else.  The default
rows take about 8 minutes (the before tree's 4 of them); each says on stderr when it starts.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "f92847e"
PY = sys.executable
CLI = [PY, "-m", "drake_energy.cli"]

# In-process: the same solve unverified, then verified (the second of each pair is timed, so
# both pay the process's one-time setup equally).
IN_PROCESS = """
import time
from drake_energy import scenarios
from drake_energy.pipeline import solve, SolveOptions
problem = {problem}
times = {{}}
for verify in (False, True, False, True):
    t0 = time.perf_counter()
    r = solve(problem, SolveOptions(knots=101), verify=verify)
    times[verify] = time.perf_counter() - t0
print(f"unverified {{times[False]:.2f}} s, verified {{times[True]:.2f}} s "
      f"({{times[True] / times[False]:.1f}}x), {{r.energy_J:.2f}} J, success {{r.success}}")
"""

PROBLEMS = {"s1": "scenarios.scenario1()", "case1": 'scenarios.planar_case(1, "t_min")',
            "q1m4": 'scenarios.mission("M4", "q1")'}
INDIRECT = ["solve", "--vehicle", "planar-morbidi2021", "--start", "0", "0", "--goal", "2",
            "10", "--free-time", "--tf-min", "2.2", "--tf-max", "10", "--method", "indirect"]

# name: (label, target, how to run it)
ROWS = {
    "import": ("import drake_energy", "<= 0.8 s", [PY, "-c", "import drake_energy"]),
    "help": ("drake-energy --help", "<= 0.8 s", CLI + ["--help"]),
    "solve": ("drake-energy solve (default, verified)", "<= 2.0 s",
              CLI + ["solve", "--out", "{work}/s1.json"]),
    **{f"inproc_{k}": (f"solve() in process, {k}", "verified <= 2x",
                       [PY, "-c", IN_PROCESS.format(problem=p)]) for k, p in PROBLEMS.items()},
    "track": ("drake-energy track s1.json", "<= 5 s", CLI + ["track", "{work}/s1.json"]),
    "mc": ("track, 20-draw gust Monte Carlo, 2 workers", "<= 40 s",
           CLI + ["track", "{work}/s1.json", "--gusts", "1", "--monte-carlo", "20",
                  "--workers", "2", "--csv", "{work}/mc.csv"]),
    "indirect": ("--method indirect, Case 2 free T", "<= 10 s", CLI + INDIRECT),
    "reproduce_quick": ("reproduce morbidi2021 --quick", "-",
                        CLI + ["reproduce", "morbidi2021", "--quick", "--out", "{work}/q"]),
    "reproduce": ("reproduce, all three papers (full)", "<= 180 s", None),
    "fast_tests": ("fast test tier (pytest -m fast)", "<= 30 s",
                   [PY, "-m", "pytest", "-q", "-m", "fast", "-p", "no:cacheprovider"]),
    "tests": ("default test run (pytest)", "<= 240 s",
              [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider"]),
}
DEFAULT_ROWS = [r for r in ROWS if r != "tests"]  # the default run: --rows tests (4 min each)
PAPERS = ("morbidi2016", "morbidi2021", "ganchaudhuri")


def run(cmd, tree: Path, work: Path) -> tuple[float, int, str]:
    """Wall time [s], exit code and the last informative output line of ``cmd`` in ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    cmd = [c.replace("{work}", str(work)) for c in cmd]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    lines = [ln.strip() for ln in (p.stdout + "\n" + p.stderr).splitlines() if ln.strip()]
    return wall, p.returncode, summary(lines, p.returncode)


def summary(lines: list[str], code: int) -> str:
    """The line worth printing: the in-process figures, pytest's tally, the energy, or the
    error."""
    for pattern in (r"^unverified ", r"\d+ passed", r"^energy", r"success"):
        hits = [ln for ln in lines if re.search(pattern, ln)]
        if hits:
            return hits[-1][:90]
    return (lines[-1][:90] if lines else "") if code else ""


def run_row(name: str, tree: Path, work: Path) -> tuple[float, int, str]:
    if name == "reproduce":
        total, codes = 0.0, []
        for paper in PAPERS:
            wall, code, _ = run(CLI + ["reproduce", paper, "--out", "{work}/" + paper],
                                tree, work)
            total += wall
            codes.append(code)
        return total, max(codes), "exit codes " + "/".join(map(str, codes))
    if name == "mc" and not (work / "s1.json").exists() or name == "track" and not (
            work / "s1.json").exists():
        run(ROWS["solve"][2], tree, work)
    return run(ROWS[name][2], tree, work)


def worktree(ref: str) -> Path:
    path = Path(tempfile.mkdtemp(prefix="bench_before_"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(path),
                    ref], check=True, capture_output=True)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", nargs="+", choices=list(ROWS), default=DEFAULT_ROWS)
    ap.add_argument("--before", default=BEFORE, help=f"git ref of the before column "
                    f"(default {BEFORE})")
    ap.add_argument("--no-before", action="store_true", help="only this tree")
    args = ap.parse_args()
    trees = [("after", ROOT)]
    before = None
    if not args.no_before:
        before = worktree(args.before)
        trees.insert(0, ("before", before))
    print(f"{'row':46s} {'target':>14s} {'before_s':>9s} {'after_s':>8s} {'ratio':>6s}  "
          f"exit b/a  details (after | before)", flush=True)
    try:
        for name in args.rows:
            out = {}
            for label, tree in trees:
                print(f"  {ROWS[name][0]}: {label} ...", file=sys.stderr, flush=True)
                work = Path(tempfile.mkdtemp(prefix=f"bench_{label}_"))
                try:
                    out[label] = run_row(name, tree, work)
                finally:
                    shutil.rmtree(work, ignore_errors=True)
            a = out["after"]
            b = out.get("before")
            ratio = f"{b[0] / a[0]:5.1f}x" if b else ""
            bs = f"{b[0]:9.2f}" if b else f"{'':9s}"
            codes = f"{b[1]}/{a[1]}" if b else f"-/{a[1]}"
            detail = a[2] + (f" | {b[2]}" if b and b[2] else "")
            label, target, _ = ROWS[name]
            print(f"{label:46s} {target:>14s} {bs} {a[0]:8.2f} {ratio:>6s}  {codes:8s} "
                  f"{detail}", flush=True)
    finally:
        if before is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(before)], capture_output=True)


if __name__ == "__main__":
    main()
