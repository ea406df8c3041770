"""Route R1 of the shared M100 flights (Rodrigues et al., CMU 2020, doi 10.1184/R1/12683453,
CC BY 4.0) planned with the forward-flight model against what each flight spent
(performance/route_plan.py, issue 36 item 5), and what moves the M100's best-range speed
(docs/how-to/flight-logs.md states both).  Run: python3 benchmarks/bench_route_plan.py
[DATA_DIR] (default ../shared/data/flight-logs/m100-cmu beside the repository)."""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from drake_energy.performance import flightlogs as fl
from drake_energy.performance import route_plan as rp
from drake_energy.vehicles.files import get_vehicle

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / ".." / "shared" / "data" / \
    "flight-logs" / "m100-cmu"


def _stats(name: str, e) -> None:
    e = np.asarray(e)
    print(f"{name:<58} median {np.median(e):+.1f} %  range {e.min():+.1f} .. {e.max():+.1f} %")


def plan_against_flown(v) -> None:
    frame = fl.Airframe.of(v)
    rows, seconds = [], []
    for path in sorted(DATA.glob("*.csv")):
        if path.name == "parameters.csv":
            continue
        log = fl.read_log(path, "m100")
        if log.meta.get("route") != "R1":
            continue
        r, pay = rp.route_of(log), float(log.payload_kg or 0.0)
        flown = fl.predict(log, frame)
        t0 = time.perf_counter()
        plan = rp.plan_route(v, r["height_m"], r["distance_m"], pay)
        seconds.append(time.perf_counter() - t0)
        own = rp.mission(v, r["height_m"], r["distance_m"], max(r["climb_m_s"], 0.5),
                         r["speed_m_s"], max(r["descent_m_s"], 0.5), pay)
        vertical = rp.mission(v, r["height_m"], r["distance_m"], plan.climb, r["speed_m_s"],
                              plan.descent, pay)
        capped = rp.plan_route(v, r["height_m"], r["distance_m"], pay,
                               bounds=dict(speed=(1.0, 12.0)))
        rows.append((flown.measured_energy_J, flown.energy_J, plan.energy_J, own.energy_J,
                     vertical.energy_J, capped.energy_J))
        print(f"{log.name}: {log.meta['speed']:>4} m/s {pay:.2f} kg {r['height_m']:5.1f} m "
              f"{r['distance_m']:4.0f} m | flown climb {r['climb_m_s']:.1f} cruise "
              f"{r['speed_m_s']:.1f} descent {r['descent_m_s']:.1f} m/s | plan {plan.climb:.1f}"
              f" / {plan.speed:.2f} / {plan.descent:.1f} m/s | measured "
              f"{flown.measured_energy_J / 1e3:6.1f} predict {flown.energy_J / 1e3:6.1f} plan "
              f"{plan.energy_J / 1e3:6.1f} kJ")
    meas, pred, plan, own, vert, capped = np.array(rows).T
    _stats("predict vs measured", 100 * (pred - meas) / meas)
    _stats("steady mission at the flights' own mean speeds vs predict", 100 * (own - pred) / pred)
    _stats("plan vs measured", 100 * (plan - meas) / meas)
    _stats("plan vs predict", 100 * (plan - pred) / pred)
    _stats("of it the climb and descent rates (of predict)", 100 * (vert - own) / pred)
    _stats("of it the cruise speed (of predict)", 100 * (plan - vert) / pred)
    _stats("cruise capped at 12 m/s vs the plan", 100 * (capped - plan) / plan)
    print(f"plan of one route: median {np.median(seconds):.2f} s")


def best_range(v) -> None:
    ff = v.forward_flight

    def show(name, vehicle, payload=0.0):
        b = fl.best_speeds(vehicle, payload)
        print(f"{name:<22} best range {b['range_speed']:5.2f} m/s {b['range_J_per_m']:5.1f} J/m"
              f"  best endurance {b['endurance_speed']:5.2f} m/s")

    def changed(**kw):
        return dataclasses.replace(v, forward_flight=dataclasses.replace(ff, **kw))
    show("fitted", v)
    for name, kw in (("CdA x 0.8", dict(CdA=0.8 * ff.CdA)), ("CdA x 1.2", dict(CdA=1.2 * ff.CdA)),
                     ("k 0.1", dict(k=0.1)), ("k 9.1", dict(k=9.1)),
                     ("P0 - 7.9 W", dict(P0=ff.P0 - 7.9)), ("P0 + 7.9 W", dict(P0=ff.P0 + 7.9)),
                     ("eta 0.73", dict(eta=0.73)), ("eta 0.83", dict(eta=0.83)),
                     ("kappa 1.15", dict(kappa=1.15))):
        show(name, changed(**kw))
    show("no avionics", dataclasses.replace(v, energy=dataclasses.replace(
        v.energy, avionics_power=0.0)))
    for pay in (0.25, 0.5):
        show(f"payload {pay:g} kg", v, pay)
    groups = {}
    for path in sorted(DATA.glob("*.csv")):
        if path.name != "parameters.csv":
            log = fl.read_log(path, "m100")
            if log.meta.get("route") == "R1":
                groups.setdefault(float(log.meta["speed"]), []).append(log)
    for speed, logs in sorted(groups.items()):
        cda = fl.drag_area_from_tilt(logs, v.m, ff.rho)
        show(f"CdA {cda:.4f} ({speed:g} m/s)", changed(CdA=cda))


if __name__ == "__main__":
    if not any(DATA.glob("*.csv")):
        raise SystemExit(f"no M100 flights in {DATA}: give the data folder as the argument")
    m100 = get_vehicle("m100")
    plan_against_flown(m100)
    best_range(m100)
