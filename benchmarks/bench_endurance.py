"""Endurance and range: how long `drake-energy endurance` and the max-range OCP take.

    python benchmarks/bench_endurance.py              # endurance rows and the small max range
    python benchmarks/bench_endurance.py --full       # also the full-pack max-range flights

Rows: ``endurance`` in process (the compute alone, after the imports) and as a process
(start to exit, what a user waits for; issue 27 asks for at most 2 s); the max-range OCP on
a tenth of the Phantom 2's pack (the default test's flight) and, with ``--full``, on its full
pack and on the Crazyflie 2.1's (with Förster's drag), each against the steady best-range
flight of ``endurance`` on the same energy.  Idle machine, 2 cores: run nothing else.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CF_DRAG = (0.2415, 0.2415, 0.2713)  # Förster 2015's rotor drag at crazyflie21's hover [1/s]
# The Phantom 2's morbidi2016 motors need 14.11 V in hover, above its full 3S pack's 12.59 V
# (refused: performance.endurance.check_pack_hovers): its rows fly the preset on 4 cells
PHANTOM2_4S = ROOT / "docs" / "examples" / "phantom2-4s.toml"


def vehicle_file(name: str) -> str:
    """What --vehicle gets: the preset's name, or for phantom2 its copy on 4S."""
    return str(PHANTOM2_4S) if name == "phantom2" else name


def endurance_rows() -> list:
    from drake_energy.performance.endurance import endurance
    from drake_energy.vehicles.files import get_vehicle
    rows = []
    for name, drag in (("phantom2", None), ("crazyflie21", CF_DRAG)):
        v = get_vehicle(vehicle_file(name))
        endurance(v, drag=drag)  # warm: scipy's first import
        t0 = time.perf_counter()
        e = endurance(v, drag=drag)
        rows.append((f"endurance {name} (in process)", f"{time.perf_counter() - t0:.3f} s",
                     f"hover {e.hover_time_s:.0f} s, range {e.best_range_m:.0f} m at "
                     f"{e.best_range_speed_m_s:.2f} m/s"))
        cmd = [sys.executable, "-m", "drake_energy.cli", "endurance", "--vehicle",
               vehicle_file(name)]
        if drag:
            cmd += ["--drag", *map(str, drag)]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        rows.append((f"drake-energy endurance --vehicle {name} (process)", f"{wall:.2f} s",
                     f"target <= 2 s; CPU {cpu:.2f} s (user + system: the wall time on an "
                     "idle core)"))
    return rows


def max_range_row(name: str, reserve: float, knots: int, drag=None) -> tuple:
    from drake_energy import SolveOptions, solve
    from drake_energy.performance.endurance import endurance
    from drake_energy.problems import World, max_range_problem
    from drake_energy.vehicles.files import get_vehicle
    v = get_vehicle(vehicle_file(name))
    if drag is not None:
        v = v.in_air(drag=drag)
    p = max_range_problem(v, reserve_pct=reserve, world=World.empty())
    t0 = time.perf_counter()
    r = solve(p, SolveOptions(knots=knots))
    wall = time.perf_counter() - t0
    steady = endurance(p.vehicle, reserve_pct=reserve)
    cruise = p.time.energy_J * steady.best_range_speed_m_s / steady.best_range_power_W
    rng = r.verification.get("range_m", float("nan"))
    return (f"max range {name}, reserve {reserve:g} %", f"{wall:.1f} s",
            f"success {r.success}, {r.knots} knots, {r.iterations} iterations, "
            f"{rng:.1f} m in {r.tf_s:.1f} s; steady {cruise:.1f} m "
            f"({100 * (rng / cruise - 1):+.2f} %)")


def main(argv=None) -> int:
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--full", action="store_true", help="also the full-pack flights (minutes)")
    args = a.parse_args(argv)
    rows = endurance_rows()
    rows.append(max_range_row("phantom2", 90.0, 41))
    if args.full:
        rows.append(max_range_row("phantom2", 0.0, 61))
        rows.append(max_range_row("crazyflie21", 0.0, 61, CF_DRAG))
    width = max(len(r[0]) for r in rows)
    for label, wall, details in rows:
        print(f"{label:<{width}}  {wall:>8}  {details}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
