"""Re-planning in flight: the receding-horizon controller (flight.mpc) against TVLQR tracking
of the same plan under the same disturbance, its report, its failures and its ghosts."""

import numpy as np
import pytest

from drake_energy import Result, SolveOptions, scenarios, solve
from drake_energy.cli import main
from drake_energy.errors import InputError
from drake_energy.flight.replan import ReplanSettings, Replanner
from drake_energy.flight.tracking import planned_vehicle, summary, track
from drake_energy.params import Disturbance
from conftest import message_lines

REPORT = ("controller", "replans", "replan_failures", "replan_solve_time_median_s",
          "replan_solve_time_max_s", "planned_energy_J", "realized_energy_J",
          "terminal_error_m")


def test_nominal_mpc_flies_scenario1_like_tvlqr(scenario1_file):
    """Without a disturbance every re-plan is the rest of the optimum: the same energy as
    TVLQR tracking within 0.1 %, the end within 1 cm."""
    r, _ = scenario1_file
    tvlqr = track(r)
    mpc = track(r, controller="mpc")
    e = mpc.extra
    assert mpc.success and e["controller"] == "mpc" and tvlqr.extra["controller"] == "tvlqr"
    assert e["terminal_error_m"] < 0.01
    assert abs(e["realized_energy_J"] - tvlqr.energy_J) < 1e-3 * tvlqr.energy_J
    # one re-plan every 0.5 s while more than 1 s remains: t = 0.5 .. 19.0
    assert e["replans"] == 38 - 1 and e["replan_failures"] == 0
    assert 0 < e["replan_solve_time_median_s"] <= e["replan_solve_time_max_s"]
    assert len(e["replanned_paths"]) == e["replans"]
    # each re-plan ends at the goal at the plan's end time
    for p in e["replanned_paths"]:
        assert p["t"][-1] == pytest.approx(r.tf_s, abs=1e-9)
        assert np.allclose(p["position"][-1], r.problem["goal"], atol=1e-6)
    assert "re-plans       37 (0 not adopted)" in summary(mpc)


def test_replans_that_miss_their_budget_are_counted_and_the_plan_is_kept(scenario1_file):
    """A re-plan over its wall-time budget is not adopted: the flight goes on with the last
    plan, so with none adopted it is the TVLQR flight to the last joule."""
    r, _ = scenario1_file
    settings = ReplanSettings(period=4.0, time_budget_s=1e-6)
    mpc = track(r, controller="mpc", replan=settings)
    e = mpc.extra
    assert e["replans"] == 4 and e["replan_failures"] == 4 and e["replanned_paths"] == []
    assert any("time budget" in why or "WallTime" in why
               for why in e["replan_failure_reasons"])
    assert mpc.energy_J == pytest.approx(track(r).energy_J, rel=1e-12)


def test_mpc_in_wind_and_mass_error_with_a_wind_estimate_ends_within_5_cm(
        scenario1_file, tmp_path, capsys):
    r, path = scenario1_file
    out = tmp_path / "mpc.json"
    assert main(["track", str(path), "--controller", "mpc", "--estimate-wind", "--wind", "3",
                 "0", "0", "--mass-error", "1.1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    flown = Result.load(out)
    e = flown.extra
    for key in REPORT:
        assert key in e, key
    assert e["controller"] == "mpc" and e["terminal_error_m"] < 0.05
    assert e["replan_failures"] <= 2
    # the wind along x is found (the mass error shows as a downdraft)
    assert e["wind_estimate_m_s"][0] == pytest.approx(3.0, rel=0.2)
    assert e["wind_estimate_m_s"][2] < -1.0
    assert "wind estimate" in text and "re-plans" in text
    # the replay shows the re-planned paths as ghosts, older ones fainter
    from drake_energy.replay import hud_html, replanned_paths, with_ghosts
    paths = replanned_paths([flown])
    assert len(paths) == e["replans"] - e["replan_failures"]
    alphas = [a for _, _, a in paths]
    assert alphas == sorted(alphas) and alphas[0] < alphas[-1]
    assert "re-planned paths" in hud_html(with_ghosts(flown), 1.0)


def test_mpc_flies_scenario3_with_its_true_limits():
    """The isoenergetic optimum rides the rotor-speed limit: TVLQR cannot track it with the
    true limits (it ends metres away); re-planned every 0.5 s it ends within 5 cm, within
    the limits and within its budget (a re-plan is the minimum energy to the plan's end
    time)."""
    r = solve(scenarios.scenario3(), SolveOptions(knots=61))
    assert r.success
    v = planned_vehicle(r)
    mpc = track(r, controller="mpc")
    e = mpc.extra
    assert e["terminal_error_m"] < 0.05, summary(mpc)
    assert e["max_rotor_speed_rad_s"] <= v.w_max + 1e-6
    assert e["realized_energy_J"] <= r.problem["energy_J"] + 1.0
    assert e["replan_failures"] == 0


def test_planar_free_time_mpc_reoptimises_the_end_time():
    """morbidi2021 Case 1, free T: nominal, every re-plan keeps the optimum's end time; 5 %
    heavier, the re-plans choose their own (earlier) end, and the flight ends there, at the
    goal."""
    r = solve(scenarios.planar_case(1, "free"), SolveOptions(knots=101))
    settings = ReplanSettings(period=0.25, min_horizon_s=0.5)
    nominal = track(r, controller="mpc", replan=settings)
    ends = [p["t"][-1] for p in nominal.extra["replanned_paths"]]
    assert nominal.extra["terminal_error_m"] < 0.01 and len(ends) == 8
    assert max(abs(t - r.tf_s) for t in ends) < 5e-3
    heavier = track(r, Disturbance(mass_factor=1.05), controller="mpc", replan=settings)
    ends = [p["t"][-1] for p in heavier.extra["replanned_paths"]]
    assert heavier.extra["terminal_error_m"] < 0.02
    assert ends[-1] < r.tf_s - 0.05  # re-optimised, not the plan's
    assert heavier.tf_s == pytest.approx(ends[-1], abs=0.02)  # the flight ends with its plan
    with pytest.raises(InputError, match=r"wind estimate \(--estimate-wind\) is for the 3D model"):
        track(r, controller="mpc", replan=ReplanSettings(estimate_wind=True))


def test_a_replan_from_below_the_floor_plans_back_up(scenario1_file):
    """The simulation has no ground: a vehicle that sank below the floor re-plans from
    there (its floor lowered to it) instead of being refused."""
    r, _ = scenario1_file
    rp = Replanner(r, planned_vehicle(r))
    x = r.x[0, :16].copy()
    x[4] = -0.04
    out = rp.replan(0.5, x, r, 0.0)
    assert out.ok, out.why
    assert min(np.asarray(out.plan.x)[:, 4]) >= -0.041


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--controller", "mpc", "--replan-period", "0"], "--replan-period must be a positive"),
    (["--controller", "mpc", "--replan-knots", "2"],
     "re-plan knots (--replan-knots) must be an integer"),
    (["--controller", "mpc", "--replan-budget", "-1"], "--replan-budget must be a positive"),
    (["--estimate-wind"], "--estimate-wind is for --controller mpc"),
    (["--replan-period", "1"], "--replan-period is for --controller mpc"),
])
def test_bad_replan_input_is_one_line(tmp_path, args, message, capsys):
    from drake_energy.problems import FixedTime, Problem, World
    from drake_energy.vehicle_files import get_vehicle
    p = Problem(get_vehicle("phantom2"), (1.0, 0.0, 1.0), FixedTime(3.0), world=World.empty())
    path = tmp_path / "r.json"
    solve(p, SolveOptions(knots=11), verify=False).save(path)
    assert main(["track", str(path), *args]) == 2
    lines = message_lines(capsys.readouterr().err)
    assert len(lines) == 1 and message in lines[0], lines
