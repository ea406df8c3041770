"""Re-plan times with the world, and whether MPC flights keep it.

    python benchmarks/bench_replan.py            # every row
    python benchmarks/bench_replan.py --quick    # without the courtyard

Each row plans a flight (its solve is not timed), then flies it with ``track --controller
mpc`` (31-knot re-plans every 0.5 s, the default simulated delay: the same flight on any
machine) and prints the re-plans (discarded), their IPOPT iterations (median), their wall
time median / max [ms] (the track JSON's ``replan_solve_time_median_s``: the problem,
transcription, translation, IPOPT and extraction of one re-plan and the adoption's world
and tube checks; this is the column that depends on the machine and its load), the flown
path's least clearance [m] against the one required, and ``success``, and the re-plans' CPU
time median [ms] (``replan_cpu_time_median_s``: the machine is shared, the wall time waits
for a core, the CPU time does not); each flight nominal and in a
2 m/s wind along x with ``--estimate-wind``.  The last rows re-plan scenario 1
and scenario 3 from their plans' states with a 10 cm/s velocity error, every 0.5 s, with
IPOPT started from the shifted plan only (the default) and from the last re-plan's
multipliers too (``ReplanSettings.warm_multipliers``).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from drake_energy.apps import scenarios
from drake_energy.flight.replan import Replanner, ReplanSettings
from drake_energy.flight.tracking import planned_vehicle, track
from drake_energy.vehicles.params import Disturbance
from drake_energy.pipeline import SolveOptions, solve
from drake_energy.outputs.results import Result

HEADER = (f"{'flight':58s} {'re-plans':>9s} {'its':>5s} {'wall ms':>8s} {'max ms':>7s} "
          f"{'cpu ms':>7s} {'clearance m':>16s} {'success':>8s}")


PLANS = {  # name: the solve command's arguments (as the README and the docs write them)
    "scenario 1": [],
    "scenario 1 + sphere (2, 2.5, 3) r 1.5": ["--obstacle", "sphere", "2", "2.5", "3", "1.5"],
    "scene poles to [10, 0, 2], free T": ["--scene", "poles", "--goal", "10", "0", "2",
                                          "--free-time", "--max-rotor-accel", "1000"],
    "scene courtyard to [14, 0, 1], free T": ["--scene", "courtyard", "--goal", "14", "0",
                                              "1", "--free-time", "--max-rotor-accel",
                                              "1000"],
}


def _plan(name: str, folder: str) -> Result:
    out = os.path.join(folder, f"{len(os.listdir(folder))}.json")
    subprocess.run([sys.executable, "-m", "drake_energy.cli", "solve", *PLANS[name],
                    "--out", out], check=True, stdout=subprocess.DEVNULL)
    return Result.load(out)


def flight_rows(quick: bool) -> None:
    print(HEADER)
    with tempfile.TemporaryDirectory() as folder:
        for name in PLANS:
            if quick and "courtyard" in name:
                continue
            r = _plan(name, folder)
            for wind in ((), (2.0, 0.0, 0.0)):
                d = Disturbance(wind=wind) if wind else Disturbance()
                f = track(r, d, controller="mpc",
                          replan=ReplanSettings(estimate_wind=bool(wind)))
                e = f.extra
                its = [i for i in e["replan_iterations"] if i is not None]
                least = e.get("flown_min_clearance_m")
                clear = (f"{least:.3f} / {e['flown_required_clearance_m']:.3f}"
                         if least is not None else "-")
                label = name + (", wind 2 0 0 estimated" if wind else "")
                print(f"{label:58s} {e['replans']:4d} ({e['replan_failures']:d}) "
                      f"{np.median(its) if its else 0:5.0f} "
                      f"{1e3 * e['replan_solve_time_median_s']:8.0f} "
                      f"{1e3 * e['replan_solve_time_max_s']:7.0f} "
                      f"{1e3 * e['replan_cpu_time_median_s']:7.0f} {clear:>16s} "
                      f"{str(f.success):>8s}", flush=True)


def warm_rows() -> None:
    print(f"\n{'re-plans from the plan + 10 cm/s':34s} {'start':>12s} {'iterations':>28s} "
          f"{'failed':>6s} {'wall ms median':>14s} {'cpu ms median':>13s}")
    for name, problem, knots in (("scenario 1", scenarios.scenario1(), 101),
                                 ("scenario 3 (61 knots)", scenarios.scenario3(), 61)):
        r = solve(problem, SolveOptions(knots=knots))
        model = problem.model
        for warm in (False, True):
            rp = Replanner(r, planned_vehicle(r), ReplanSettings(warm_multipliers=warm))
            prev, t0, its, secs, cpus, failed = r, 0.0, [], [], [], 0
            for t in np.arange(0.0, float(r.t[-1]) - 1.0, 0.5):
                x = r.sample([t])[0][0][:model.n_x].copy()
                x[model.velocity[0]] += 0.1
                start = time.perf_counter()
                out = rp.replan(t, x, prev, t0)
                secs.append(time.perf_counter() - start)
                cpus.append(out.cpu_seconds)
                its.append(out.iterations)
                if out.ok:
                    prev, t0 = out.plan, t
                else:
                    failed += 1
            print(f"{name:34s} {'multipliers' if warm else 'plan only':>12s} "
                  f"{'median %.0f, max %d' % (np.median(its), max(its)):>28s} {failed:6d} "
                  f"{1e3 * np.median(secs[1:]):14.0f} {1e3 * np.median(cpus[1:]):13.0f}",
                  flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="without the courtyard")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) on {os.cpu_count()} cores")
    flight_rows(args.quick)
    warm_rows()
    print(f"load average {os.getloadavg()[0]:.1f} (1 min)")


if __name__ == "__main__":
    main()
