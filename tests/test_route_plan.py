"""The planned route against the flown one (performance/route_plan.py, issue 36 item 5): the
steady-phase mission priced by the forward-flight power of its motion, its least-energy
speeds, and the route read from a flown log (tests/data/m100-cmu: trimmed CMU M100 flights,
Rodrigues et al. 2020, doi 10.1184/R1/12683453, CC BY 4.0)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drake_energy.models import aero
from drake_energy.performance import flightlogs as fl
from drake_energy.performance import route_plan as rp
from drake_energy.vehicles.files import get_vehicle

M100 = Path(__file__).parent / "data" / "m100-cmu"


@pytest.mark.fast
def test_a_mission_is_priced_by_the_forward_flight_power():
    v = get_vehicle("m100")
    # with a gentle acceleration (2 m/s^2: the thrust 2 % over the weight) a leg costs
    # nearly its level power x time; a climb of h pays at least m g h / eta beside the
    # avionics (momentum theory: its induced power falls, so less than that over hovering)
    m = rp.mission(v, 30.0, 600.0, 2.0, 10.0, 2.0, accel=2.0)
    cruise = m.phases["cruise"]
    assert cruise["duration_s"] == pytest.approx(65.0, rel=1e-9)
    assert cruise["energy_J"] == pytest.approx(float(aero.level_power(v, 10.0)) * 65.0,
                                               rel=2e-2)
    climb = m.phases["takeoff"]
    hover = aero.hover_power(v) * climb["duration_s"]
    avionics = v.energy.avionics_power * climb["duration_s"]
    assert climb["energy_J"] - avionics >= v.m * v.g * 30.0 / v.forward_flight.eta
    assert hover < climb["energy_J"] and m.phases["landing"]["energy_J"] < hover


@pytest.mark.fast
def test_the_plan_spends_less_than_any_other_pace_and_cruises_near_best_range():
    v = get_vehicle("m100")
    plan = rp.plan_route(v, 50.0, 460.0)
    for name, (lo, hi) in rp.BOUNDS.items():
        assert lo - 1e-9 <= getattr(plan, name) <= hi + 1e-9
    for pace in ((2.5, 8.0, 1.5), (3.0, 6.0, 3.0), (1.0, 12.0, 1.0)):
        assert plan.energy_J < rp.mission(v, 50.0, 460.0, *pace).energy_J
    assert abs(plan.speed - fl.best_speeds(v)["range_speed"]) < 1.0


@pytest.mark.fast
def test_the_route_is_read_from_the_motion():
    log = fl.read_log(M100 / "114.csv")  # R1 at 75 m, 10 m/s commanded
    r = rp.route_of(log)
    assert r["height_m"] == pytest.approx(float(log.meta["altitude"]), abs=3.0)
    assert 400.0 < r["distance_m"] < 520.0
    assert 2.0 < r["climb_m_s"] < 3.5 and 6.0 < r["speed_m_s"] < 10.0
    assert np.isfinite(r["descent_m_s"]) and r["descent_m_s"] > 0.5
