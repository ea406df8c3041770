"""A plan of a forward-flight vehicle (issue 36): the M100 hop of ``drake-energy solve
--vehicle m100 --goal 10 0 2 --tf 6 --knots 21``, its program's build, the solve and the
verification timed apart, beside the same hop with the static model.  Glauert's inflow is
one opaque Drake node that the CasADi walk unrolls (models/inflow.py); before, the unrolled
Newton steps as Drake Expressions built for 25 min and more.
Run: python3 benchmarks/bench_forward_plan.py [KNOTS]."""

from __future__ import annotations

import sys
import time

from drake_energy.pipeline.solve import solve
from drake_energy.problems import FixedTime, Problem
from drake_energy.transcription import SolveOptions, Transcription
from drake_energy.vehicles.files import get_vehicle


def main(knots: int = 21) -> None:
    m100 = get_vehicle("m100")
    for vehicle in (m100, m100.with_power_model("static")):
        problem = Problem(vehicle=vehicle, goal=(10.0, 0.0, 2.0), time=FixedTime(6.0))
        t0 = time.perf_counter()
        Transcription(problem, SolveOptions(knots=knots))
        build = time.perf_counter() - t0
        t0 = time.perf_counter()
        r = solve(problem, SolveOptions(knots=knots))
        total = time.perf_counter() - t0
        v = r.verification
        print(f"{vehicle.power_model:>14}: build {build:5.2f} s, solve + verify + refine "
              f"{total:5.2f} s, {r.iterations} iterations, {len(r.t)} knots, "
              f"{r.energy_J:.2f} J (replay {v['energy_resimulated_J']:.2f} J, rel. "
              f"{v['energy_rel_error']:.1e}), verified {v['passed']}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 21)
