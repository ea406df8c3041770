"""Solve-time benchmark: prints scenario, knots, solver, energy, tf, iterations, wall time.

    python benchmarks/bench_solve.py            # scenario 1 and 2 at 31/101 knots, IPOPT
    python benchmarks/bench_solve.py --snopt    # also SNOPT, where the Drake build has it
    python benchmarks/bench_solve.py --table3 --knots 61   # ganchaudhuri Table III, 8 solves
    python benchmarks/bench_solve.py --planar --knots 31 101  # morbidi2021 Table II, direct
                                                              # and indirect (Algorithm 1)
"""

import argparse
import time

from drake_energy import scenarios
from drake_energy.transcription import SolveOptions, solve


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--snopt", action="store_true")
    ap.add_argument("--knots", type=int, nargs="+", default=[31, 101])
    ap.add_argument("--table3", action="store_true", help="ganchaudhuri M1-M4 on Q1, Q2")
    ap.add_argument("--planar", action="store_true", help="morbidi2021 Table II, 15 problems")
    args = ap.parse_args()
    if args.planar:
        return planar(args.knots)
    if args.table3:
        cases = [(f"{m} {veh} paper {scenarios.GANCHAUDHURI_TABLE3[m][1][veh][0]:.1f} J "
                  f"{scenarios.GANCHAUDHURI_TABLE3[m][1][veh][1]} s",
                  scenarios.mission(m, veh))
                 for veh in ("q1", "q2") for m in ("M1", "M2", "M3", "M4")]
    else:
        cases = [("scenario1 [4,5,6]", scenarios.scenario1()),
                 ("scenario2 m=1.0", scenarios.scenario2())]
    solvers = ["ipopt"] + (["snopt"] if args.snopt else [])
    print(f"{'case':34s} {'knots':>5s} {'solver':>6s} {'energy_J':>11s} {'tf_s':>7s} "
          f"{'iters':>11s} {'solve_s':>8s} {'wall_s':>7s} verified")
    for name, problem in cases:
        for n in args.knots:
            for s in solvers:
                start = time.perf_counter()
                r = solve(problem, SolveOptions(knots=n, solver=s))
                wall = time.perf_counter() - start
                coarse = r.extra.get("coarse")
                iters = f"{r.iterations}" + (f"+{coarse['iterations']}c" if coarse else "")
                print(f"{name:34s} {n:5d} {s:>6s} {r.energy_J:11.2f} {r.tf_s:7.3f} {iters:>11s} "
                      f"{r.solve_time_s:8.2f} {wall:7.2f} {r.verification.get('passed')}",
                      flush=True)


def planar(knots):
    from drake_energy.indirect import solve_indirect
    print(f"{'case':28s} {'method':>14s} {'energy_J':>10s} {'paper_J':>9s} {'T_s':>7s} "
          f"{'iters':>9s} {'solve_s':>8s} {'gradient':>9s} verified")
    for number, c in scenarios.MORBIDI2021_TABLE2.items():
        for mode, (_, paper) in (("t_min", c.fixed_t_min), ("free", c.free),
                                 ("compare", c.fixed_compare)):
            problem = scenarios.planar_case(number, mode)
            runs = [(f"direct {n}", lambda n=n: solve(problem, SolveOptions(knots=n)))
                    for n in knots] + [("indirect", lambda: solve_indirect(problem))]
            for label, run in runs:
                r = run()
                coarse = r.extra.get("coarse")
                iters = f"{r.iterations}" + (f"+{coarse['iterations']}c" if coarse else "")
                opt = r.verification.get("optimality", {}).get("projected_gradient") or \
                    r.extra.get("projected_gradient") or {}
                grad = max(opt.values()) if opt else float("nan")
                print(f"{c.name[:14] + ' ' + mode:28s} {label:>14s} {r.energy_J:10.3f} "
                      f"{paper:9.3f} {r.tf_s:7.4f} {iters:>9s} {r.solve_time_s:8.2f} "
                      f"{grad:9.2g} {r.verification.get('passed')}", flush=True)


if __name__ == "__main__":
    main()
