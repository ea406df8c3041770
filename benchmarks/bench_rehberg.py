"""The field's benchmark (Rehberg et al. 2023, arXiv 2304.14062) as the benchmark measures
it: each problem solved by the package (method ``rk4``) from its default guess, and from
``--runs`` of the benchmark's own noisy guesses (its ``calc_initial_guess``: noise 0.01,
0.05 for the obstacles; seeds 0..runs-1), success by the benchmark's test
(``verification/rehberg.py``); beside it, the benchmark's own CasADi formulation
(``rehberg_casadi_baseline.py``) rerun in the same process from the same default guess.

    python benchmarks/bench_rehberg.py                       # four problems, 30 noisy runs
    python benchmarks/bench_rehberg.py --only flip --runs 5  # one problem, fewer runs
    python benchmarks/bench_rehberg.py --runs 0              # default guess and timing only
    python benchmarks/bench_rehberg.py --runs 0 --lifted --max-iterations 600  # the stages
    python benchmarks/bench_rehberg.py --runs 0 --virtual-machine  # blocks not compiled
    python benchmarks/bench_rehberg.py --runs 0 --cold-cache  # the first solve compiles
    python benchmarks/bench_rehberg.py --bldc crazyflie21    # beyond: the BLDC energy optimum
    python benchmarks/bench_rehberg.py --bldc phantom2 --length 16 --only flip  # Froude x16
    python benchmarks/bench_rehberg.py --bldc crazyflie21 --only flip --figures docs

Wall times are medians of ``--repeat`` solves (build included: the program, its
translation and the solver's derivatives), with the load average printed beside them:
this machine's 2 cores are shared.  The RK4 steps' derivative blocks are compiled to C once
per machine (``solvers.compiled``, kept in its cache directory); ``--cold-cache`` starts
from an empty one, so the first problem's first solve includes the compiler's run.
"""

import argparse
import dataclasses
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import rehberg_casadi_baseline as baseline  # noqa: E402

from drake_energy.apps.rehberg import (BLDC_MANEUVERS, bldc_maneuver,  # noqa: E402
                                       electrical_energy_of_forces, sum_of_squares)
from drake_energy.pipeline.benchmark import solve_rk4  # noqa: E402
from drake_energy.solvers.ipopt import clear_cache  # noqa: E402
from drake_energy.vehicles.files import get_vehicle  # noqa: E402
from drake_energy.vehicles.rehberg import CRAZYFLIE20_REHBERG  # noqa: E402
from drake_energy.problems.benchmark import PROBLEMS, REFERENCE_COSTS  # noqa: E402
from drake_energy.transcription import rk4  # noqa: E402
from drake_energy.transcription.rk4_guess import benchmark_guess, default_guesses  # noqa: E402
from drake_energy.verification.rehberg import check  # noqa: E402

FOUR = ("obstacle_flight", "recovery_flight", "flip", "loop")


def load() -> float:
    return os.getloadavg()[0]


def default_runs(problem, repeat: int, lifted: bool = False, settings=None) -> dict:
    """The package and the baseline from the default starts (the flip's structured one,
    else the one default guess), ``repeat`` times each, alternating (so that both see the
    same load), each from cold: the package's built solvers are forgotten before each of
    its solves, as the baseline builds its own every time; with several starts, each
    side's time is the sum over them and its result the cheapest that passes the test
    (iterations: the sum).  Wall and process CPU times [s] for both; ``lifted``: the
    package's program with the RK4 stages as variables (``RK4Program(lifted=True)``)."""
    starts = [g for _, g in default_guesses(problem)]
    ours, theirs, cpu, base_cpu = [], [], [], []
    for _ in range(repeat):
        clear_cache()
        start, c0 = time.perf_counter(), time.process_time()
        s = solve_rk4(problem, settings=settings, lifted=lifted)
        ours.append((time.perf_counter() - start, s))
        cpu.append(time.process_time() - c0)
        runs = []
        c0 = time.process_time()
        for guess in starts:
            b = baseline.solve(problem, guess)
            b["success"] = check(problem, b["x"], b["u"])["success"] and b["status"] in (
                "Solve_Succeeded", "Solved_To_Acceptable_Level")
            runs.append(b)
        base_cpu.append(time.process_time() - c0)
        best = min(runs, key=lambda b: (not b["success"], b["cost"]))
        theirs.append(dict(best, wall_s=sum(b["wall_s"] for b in runs),
                           iterations=sum(b["iterations"] for b in runs)))
    s = ours[0][1]
    its = sum(st["iterations"] for st in s.starts) if s.starts else s.iterations
    return dict(cost=s.cost, iterations=its, success=s.checks["success"], blocks=s.blocks,
                first_wall=ours[0][0],
                wall=statistics.median(w for w, _ in ours), cpu=statistics.median(cpu),
                base_cost=theirs[0]["cost"], base_iterations=theirs[0]["iterations"],
                base_success=theirs[0]["success"],
                base_wall=statistics.median(b["wall_s"] for b in theirs),
                base_cpu=statistics.median(base_cpu))


def noisy_runs(problem, runs: int, lifted: bool = False, settings=None) -> dict:
    costs, iters, walls, ok = [], [], [], 0
    for seed in range(runs):
        g = benchmark_guess(problem, np.random.default_rng(seed))
        start = time.perf_counter()
        s = solve_rk4(problem, g, settings, f"benchmark seed {seed}", lifted=lifted)
        walls.append(time.perf_counter() - start)
        ok += bool(s.checks["success"])
        costs.append(s.cost)
        iters.append(s.iterations)
        print(f"  {problem.name} seed {seed}: cost {s.cost:.6f} iterations {s.iterations} "
              f"success {s.checks['success']} wall {walls[-1]:.2f} s", flush=True)
    return dict(successes=ok, runs=runs, best=min(costs), median_cost=statistics.median(costs),
                median_iterations=statistics.median(iters), median_wall=statistics.median(walls))


def bldc(vehicle_name: str, names, length: float = 1.0, figures: str | None = None) -> int:
    """Each maneuver's two optima on the vehicle: the benchmark's sum of squared forces
    (its RK4 optimum, the forces scaled by the masses and flown by the vehicle's rotors)
    and the package's electrical energy (verified by the replay), each measured by both
    objectives."""
    v = get_vehicle(vehicle_name)
    rows = []
    for name in names:
        start = time.perf_counter()
        r, s = bldc_maneuver(name, v, length=length)
        rows.append((name, s, r, time.perf_counter() - start))
        print(f"{name}: energy optimum {r.energy_J:.3f} J, success {r.success} "
              f"({r.solver_status}, {r.iterations} it, {rows[-1][3]:.1f} s)", flush=True)
        if figures:
            _figure(r, f"{vehicle_name} {name}, BLDC: {r.energy_J:.3f} J "
                    f"(verified: {r.success})", Path(figures) / f"{name}_{vehicle_name}.png")
    print(f"\n{vehicle_name} (the sum-of-squares optimum's forces scaled by m / "
          f"{CRAZYFLIE20_REHBERG.m} kg)\n")
    print("| maneuver | sum f^2 optimum: sum f^2 [N^2] | its electrical energy [J] | "
          "energy optimum: electrical energy [J] (verified) | its sum f^2 [N^2] |")
    print("|---|---|---|---|---|")
    scale = (v.m / CRAZYFLIE20_REHBERG.m) ** 2
    for name, s, r, _ in rows:
        print(f"| {name} | {s.cost * scale:.6f} | {electrical_energy_of_forces(s, v):.3f} | "
              f"{r.energy_J:.3f} ({'yes' if r.success else 'NO'}) | "
              f"{sum_of_squares(r, v):.6f} |")
    return 0


def _figure(result, title: str, path: Path) -> None:
    """The flight in 3D with its thrust axis (blue upright, red upside down)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_energy.outputs.attitude_plots import plot_attitude_path
    q = result.x[:, [result.state_names.index(n) for n in ("qw", "qx", "qy", "qz")]]
    fig = plot_attitude_path(result.x[:, :3], q, every=3, length=0.15, title=title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--only", nargs="+", choices=list(PROBLEMS), default=list(FOUR))
    ap.add_argument("--runs", type=int, default=30, help="noisy guesses per problem")
    ap.add_argument("--repeat", type=int, default=3, help="default-guess solves to time")
    ap.add_argument("--bldc", metavar="VEHICLE", help="instead: the maneuvers on a 3D "
                    "preset with its BLDC motor (apps.rehberg.BLDC_MANEUVERS), both objectives")
    ap.add_argument("--length", type=float, default=1.0, help="with --bldc: the maneuvers "
                    "Froude-scaled by this length factor (apps.rehberg.scaled)")
    ap.add_argument("--figures", metavar="DIR", help="with --bldc: draw each flight in 3D "
                    "(DIR/<maneuver>_<vehicle>.png)")
    ap.add_argument("--lifted", action="store_true", help="the package's program with each "
                    "RK4 step's stages as variables (transcription.rk4.RK4Program's lifted)")
    ap.add_argument("--virtual-machine", action="store_true", help="the steps' blocks "
                    "evaluated by CasADi's virtual machine, not compiled (rk4.COMPILED)")
    ap.add_argument("--cold-cache", action="store_true", help="compile the blocks into a "
                    "new, empty cache directory (DRAKE_ENERGY_CACHE) first")
    ap.add_argument("--max-iterations", type=int, help="IPOPT's budget for the package's "
                    "solves (default rk4.SETTINGS': 3000)")
    args = ap.parse_args(argv)
    if args.runs < 0 or args.repeat < 1:
        ap.error(f"--runs must be >= 0 and --repeat >= 1, got {args.runs} and {args.repeat}")
    if (args.length != 1.0 or args.figures) and not args.bldc:
        ap.error("--length and --figures go with --bldc VEHICLE")
    if args.max_iterations is not None and args.max_iterations < 1:
        ap.error(f"--max-iterations must be >= 1, got {args.max_iterations}")
    if not (args.length > 0 and np.isfinite(args.length)):
        ap.error(f"--length must be a positive factor, got {args.length}")
    settings = None
    if args.max_iterations is not None:
        settings = dataclasses.replace(rk4.SETTINGS, max_iterations=args.max_iterations)
    if args.virtual_machine:
        rk4.COMPILED = False
    if args.cold_cache:
        import tempfile
        import atexit
        import shutil
        os.environ["DRAKE_ENERGY_CACHE"] = tempfile.mkdtemp(prefix="drake_energy_cache_")
        atexit.register(shutil.rmtree, os.environ["DRAKE_ENERGY_CACHE"], True)
        print(f"an empty cache: {os.environ['DRAKE_ENERGY_CACHE']}, removed at the end (the "
              "first solve compiles, in a child process whose CPU time is not counted; with "
              "--repeat 3 or more the median is of the later solves)", flush=True)
    if args.bldc:
        from drake_energy.core.errors import InputError
        try:
            get_vehicle(args.bldc)
        except InputError as e:
            ap.error(str(e))
        return bldc(args.bldc, [n for n in args.only if n in BLDC_MANEUVERS], args.length,
                    args.figures)
    print(f"load average at the start: {load():.1f} ({os.cpu_count()} cores)"
          f"{'; the RK4 stages lifted' if args.lifted else ''}", flush=True)
    rows = []
    for name in args.only:
        p = PROBLEMS[name]
        d = default_runs(p, args.repeat, args.lifted, settings)
        print(f"{name}: default guess cost {d['cost']:.9f} it {d['iterations']} "
              f"success {d['success']} wall {d['wall']:.2f} s (cpu {d['cpu']:.2f} s; first "
              f"{d['first_wall']:.2f} s; blocks {d['blocks']}) | "
              f"CasADi formulation "
              f"{d['base_cost']:.9f} it {d['base_iterations']} success {d['base_success']}"
              f" wall {d['base_wall']:.2f} s (cpu {d['base_cpu']:.2f} s) | load {load():.1f}",
              flush=True)
        n = noisy_runs(p, args.runs, args.lifted, settings) if args.runs else None
        rows.append((name, d, n))
    print()
    print("| problem | cost (default guess) | CASADI ref | KOMO ref | iterations | wall [s] (cpu)"
          " | CasADi formulation wall [s] (cpu; its) | ratio (cpu) | noisy successes | "
          "noisy best | noisy median cost | noisy median wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, d, n in rows:
        ref = REFERENCE_COSTS.get(name, {})
        casadi = f"{ref['CASADI']:.6f}" if ref else "-"
        komo = f"{ref['KOMO']:.6f}" if ref else "-"
        noisy = (f"{n['successes']}/{n['runs']} | {n['best']:.6f} | {n['median_cost']:.6f} | "
                 f"{n['median_wall']:.2f}") if n else "- | - | - | -"
        print(f"| {name} | {d['cost']:.9f}{'' if d['success'] else ' (FAILED)'} | {casadi} | "
              f"{komo} | {d['iterations']} | {d['wall']:.2f} ({d['cpu']:.2f}) | "
              f"{d['base_wall']:.2f} ({d['base_cpu']:.2f}; {d['base_iterations']}) | "
              f"{d['wall'] / d['base_wall']:.2f} ({d['cpu'] / d['base_cpu']:.2f}) | {noisy} |")
    print(f"\nload average at the end: {load():.1f}")
    failed = [name for name, d, _ in rows if not d["success"]]
    if failed:
        print(f"failed the benchmark's test from the default guess: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
