"""Flyable plans (issue 38, item 6): a plan that rides its rotor limits leaves a tracking
controller no authority; ``--headroom PCT`` plans that far below w_max and the
rotor-acceleration limit, the verification checks the plan against the reduced bounds
(``rotor_headroom``), the flight flies with the true ones, and ``track`` warns before
flying a plan that rides its limits."""

import copy
import json

import numpy as np
import pytest

from drake_energy import Result
from drake_energy.apps import scenarios
from drake_energy.cli import main
from drake_energy.core.errors import InputError
from drake_energy.flight.replan import Replanner
from drake_energy.flight.tracking import (RIDES_SHARE, SUGGESTED_HEADROOM_PCT, limit_warning,
                                          planned_vehicle, track)
from drake_energy.pipeline import solve
from drake_energy.problems import FixedEnergy, Problem
from drake_energy.transcription import SolveOptions
from drake_energy.verification.verify import verify_result
from drake_energy.vehicles.files import get_vehicle
from conftest import message_lines


def _budget_hop(headroom: float = 0.0) -> Problem:
    """A short flight that rides its rotor limits: the fastest flight to (1, 1, 2) m that
    spends exactly 6 kJ (the fastest alone takes less), as scenario 3 does with 22 kJ."""
    return Problem(vehicle=get_vehicle("phantom2"), goal=(1.0, 1.0, 2.0),
                   time=FixedEnergy(6000.0, eta=1.0, effort_weight=0.0, tf_min=0.5,
                                    tf_max=20.0),
                   max_rotor_accel=1000.0, world=scenarios.PAPERS_WORLD, headroom=headroom)


@pytest.mark.fast
def test_the_headroom_is_the_plans_bound_and_round_trips_with_the_true_limits():
    p = _budget_hop(0.1)
    v = p.vehicle
    assert p.w_max_plan == pytest.approx(0.9 * v.w_max)
    assert p.accel_bound == pytest.approx(900.0) and p.rotor_accel_limit == 1000.0
    lo, hi = p.state_lower_upper()
    assert np.all(hi[p.model.rotors] == pytest.approx(0.9 * v.w_max))
    d = json.loads(json.dumps(p.describe()))
    # the description carries the true limits (what track flies) and the headroom beside
    assert d["headroom"] == 0.1 and d["w_max_rad_s"] == v.w_max
    assert d["max_rotor_accel"] == 1000.0
    back = Problem.from_dict(d)
    assert back == p and back.accel_bound == pytest.approx(900.0)
    for bad in (-0.1, 1.0, float("nan")):
        with pytest.raises(InputError, match=r"--headroom"):
            _budget_hop(bad)
    # a headroom that leaves less thrust than the weight is refused, naming it
    hover = v.hover_speed / v.w_max
    with pytest.raises(InputError, match=r"cannot hover.*headroom \(--headroom\)"):
        _budget_hop(1.0 - 0.99 * hover)


@pytest.mark.fast
def test_solve_refuses_a_headroom_out_of_range(capsys):
    assert main(["solve", "--headroom", "95"]) == 2
    assert message_lines(capsys.readouterr().err) == [
        "drake-energy: error: --headroom must be a finite number in [0, 90] %, got 95"]


@pytest.fixture(scope="module")
def hops():
    """The short budget flight planned without and with a 10 % headroom (31 knots)."""
    return solve(_budget_hop(), SolveOptions(knots=31)), solve(_budget_hop(0.1),
                                                               SolveOptions(knots=31))


def test_the_plan_keeps_its_headroom_and_its_verification_checks_it(hops):
    riding, kept = hops
    p = _budget_hop(0.1)
    v = kept.verification
    assert kept.success and v["checks"]["rotor_headroom"]
    assert kept.energy_J == pytest.approx(6000.0, abs=1.0)  # the same budget, spent slower
    assert kept.tf_s > riding.tf_s
    # the replay's and the interpolant's rotor speeds and accelerations keep the bounds
    assert v["max_rotor_speed_rad_s"] <= p.w_max_plan + 1.0
    assert v["max_abs_rotor_accel_rad_s2"] <= 900.0 + 1.0
    assert v["plan_rotor_speed_bound_rad_s"] == pytest.approx(p.w_max_plan)
    assert v["least_rotor_margin_pct"] > 9.9
    # the riding plan, verified against what a headroom promises, fails that check
    other = copy.deepcopy(riding)
    verify_result(other, p)
    assert other.verification["checks"]["rotor_headroom"] is False and not other.success
    assert other.verification["rotor_headroom_violation"] > 0.05 * p.vehicle.w_max
    # the result's problem is the plan's own: the headroom reaches the MPC's re-plans
    stored = Result.from_dict(json.loads(json.dumps(kept.to_dict())))
    assert Problem.from_dict(stored.problem).headroom == 0.1
    rp = Replanner(stored, planned_vehicle(stored))
    assert rp.planned.w_max_plan == pytest.approx(p.w_max_plan)
    # an energy budget re-plans with what the plan leaves of it, its end time free
    left = rp.energy_left(1.0, stored, 0.0)
    assert 0.0 < left < 6000.0
    k = stored.state_names.index("energy_J")
    assert left == pytest.approx(6000.0 - stored.sample([1.0])[0][0, k])
    mode = rp.mode(1.0, stored.tf_s, left)
    assert isinstance(mode, FixedEnergy) and mode.energy_J == left
    assert mode.tf_max == pytest.approx(20.0 - 1.0)


def test_track_warns_before_flying_a_plan_that_rides_its_limits(hops, tmp_path, capsys):
    riding, kept = hops
    line = limit_warning(riding)
    assert line is not None and line.startswith("the plan rides its rotor limit for ")
    share = float(line.split(" for ")[1].split(" %")[0])
    # all its rotors at w_max for a fifth of the flight (tracking.THRUST_MARGIN): 25 %
    assert 20.0 < share < 30.0
    assert line.endswith(f"re-plan with --headroom {SUGGESTED_HEADROOM_PCT}")
    assert limit_warning(kept) is None  # 10 % below the limits the flight flies with
    path = tmp_path / "riding.json"
    riding.save(path)
    code = main(["track", str(path)])  # warned, then flown as asked
    out, err = capsys.readouterr()
    warnings = [s for s in message_lines(err) if s.startswith("warning:")]
    assert warnings == [f"warning: {line}"]
    assert "flight         phantom2" in out and code == 1  # no authority: off the plan
    path = tmp_path / "kept.json"
    kept.save(path)
    assert main(["track", str(path)]) == 0
    assert "warning:" not in capsys.readouterr().err


def test_the_warning_counts_the_thrust_left_not_one_rotor_or_the_rate_bound(hops):
    """Issue 40: a plan with one rotor at w_max all along and every input at the
    acceleration bound (as the README's poles plan: 93 % and 66 % of its flight, flown by
    the MPC to 4.9 cm) keeps thrust to add with the other rotors: no warning; with every
    rotor at w_max it has none: the warning, with the share."""
    from drake_energy.flight.tracking import THRUST_MARGIN, limit_share
    _, kept = hops
    v = planned_vehicle(kept)
    r = copy.deepcopy(kept)
    rotors = [r.state_names.index(f"w{i}") for i in range(1, 5)]
    one = copy.deepcopy(r)
    one.x[:, rotors[0]] = v.w_max
    one.xdot[:, rotors[0]] = 0.0
    one.u[:] = 1000.0 * np.sign(one.u + 1e-12)  # every input at the bound
    assert limit_warning(one) is None and limit_share(one, v.w_max) == 0.0
    every = copy.deepcopy(r)
    every.x[:, rotors] = v.w_max
    every.xdot[:, rotors] = 0.0
    line = limit_warning(every)
    assert line == (f"the plan rides its rotor limit for 100 % of the flight (its rotors can "
                    f"add less than {100 * THRUST_MARGIN:.0f} % of their full thrust, every "
                    "one within ~2 % of w_max): the controller has no authority left; its "
                    "--headroom 10 does not leave it below the flown limits; re-plan with "
                    "more")
    # against a higher flown w_max the same rotors have thrust to add: no warning
    assert limit_warning(every, w_max=1.1 * v.w_max) is None


def test_a_plan_with_headroom_is_flown_where_the_riding_one_fails(hops):
    """Both controllers fly the plan with the 10 % headroom within 1 cm of its end and the
    1 m tube, with the vehicle's true limits (the rotors may use the headroom); the plan
    that rides its limits is flown off its end by both."""
    riding, kept = hops
    w_max = planned_vehicle(kept).w_max
    for controller in ("tvlqr", "mpc"):
        flown = track(kept, controller=controller)
        e = flown.extra
        assert flown.success and e["flown_tube_kept"], (controller, flown.solver_status)
        assert e["terminal_error_m"] < 0.01 and e["max_rotor_speed_rad_s"] <= w_max + 1e-6
        assert e["plan_riding_limit_share"] == 0.0
        bad = track(riding, controller=controller)
        assert not bad.success and bad.extra["terminal_error_m"] > 0.1
        assert bad.extra["plan_riding_limit_share"] > RIDES_SHARE


@pytest.mark.slow
def test_scenario3_with_a_headroom_is_flown_within_the_tube_by_tvlqr_and_mpc():
    """morbidi2016 scenario 3 (22 kJ, 61 knots) rides w_max for almost all its flight:
    without a headroom track warns; planned 10 % below the limits, TVLQR and the MPC (whose
    re-plans spend what the plan leaves of the budget) keep the 1 m tube and the end."""
    riding = solve(scenarios.scenario3(), SolveOptions(knots=61))
    assert riding.success and limit_warning(riding) is not None
    p = Problem.from_dict(dict(scenarios.scenario3().describe(), headroom=0.1))
    kept = solve(p, SolveOptions(knots=61))
    assert kept.success and kept.verification["checks"]["rotor_headroom"]
    assert kept.energy_J == pytest.approx(22000.0, abs=1.0) and kept.tf_s > riding.tf_s
    assert limit_warning(kept) is None
    for controller in ("tvlqr", "mpc"):
        flown = track(kept, controller=controller)
        assert flown.success and flown.extra["flown_tube_kept"], flown.solver_status
        assert flown.extra["terminal_error_m"] < 0.05
