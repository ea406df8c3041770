"""Flying the optimum in closed loop: TVLQR tracking under wind, gusts and model error, the
energy integrated from the motors' e*i inside the simulation, against the sliding-mode
baseline under the same disturbance."""

import csv
import dataclasses

import numpy as np
import pytest

from drake_energy import Result, SolveOptions, solve
from drake_energy.models import dynamics
from drake_energy.apps import scenarios
from drake_energy.cli import main
from drake_energy.core.errors import InputError
from drake_energy.vehicles.params import Disturbance
from drake_energy.flight.tracking import planned_vehicle, summary, track
from conftest import message_lines


@pytest.fixture
def s1(scenario1_file):
    """Scenario 1 at 101 knots, saved (conftest)."""
    return scenario1_file


def _ei_energy(flown: Result, vehicle) -> float:
    """The motors' e*i recomputed afterwards from the sampled flight (a cross-check)."""
    w, a = flown.x[:, 12:16], flown.u
    p = sum(dynamics.motor_voltage(w[:, j], dynamics.motor_current(w[:, j], a[:, j], vehicle),
                                   vehicle.motor)
            * dynamics.motor_current(w[:, j], a[:, j], vehicle) for j in range(4))
    return float(np.trapezoid(p, flown.t))


def test_nominal_tracking_of_scenario1_ends_at_the_goal_with_the_planned_energy(s1):
    r, _ = s1
    flown = track(r)
    e = flown.extra
    assert e["terminal_error_m"] < 0.02
    assert abs(e["realized_energy_J"] - e["planned_energy_J"]) < 2e-3 * e["planned_energy_J"]
    # the meter of the simulation, not a sum afterwards: it agrees with e*i recomputed from
    # the 50 Hz samples (trapezoid) to the sampling error
    assert flown.energy_J == flown.state("energy_J")[-1] == e["realized_energy_J"]
    assert _ei_energy(flown, planned_vehicle(r)) == pytest.approx(flown.energy_J, rel=1e-3)


def test_wind_and_a_heavier_vehicle_end_within_10_cm_and_cost_more(s1, tmp_path, capsys):
    r, path = s1
    out = tmp_path / "t.json"
    assert main(["track", str(path), "--wind", "3", "0", "0", "--mass-error", "1.1",
                 "--baseline", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    flown = Result.load(out)
    e = flown.extra
    assert e["terminal_error_m"] < 0.10
    assert e["realized_energy_J"] > 1.05 * e["planned_energy_J"]  # 10 % heavier, headwind
    assert e["disturbance"]["wind"] == [3.0, 0.0, 0.0]
    assert e["flown_mass_kg"] == pytest.approx(1.43, rel=1e-12)
    assert f"realized {e['realized_energy_J']:.2f} J" in text
    # the sliding-mode baseline under the same wind and mass error, to the same goal
    assert "baseline       sliding mode, same disturbance" in text and "saving" in text
    saving = float(text.split("saving")[1].split("J")[0])
    assert saving > 0
    # the track JSON carries the report and the plan: replay shows the plan as a ghost
    for key in ("planned_energy_J", "realized_energy_J", "terminal_error_m",
                "max_tracking_error_m"):
        assert isinstance(e[key], float)
    from drake_energy.outputs.replay import hud_html, with_ghosts
    shown = with_ghosts(flown)
    assert [s.extra.get("ghost", False) for s in shown] == [True, False]
    assert "planned (ghost)" in hud_html(shown, 1.0)
    assert main(["plot", str(out), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "t_tracking.png").stat().st_size > 20_000


def test_scenario3_planned_with_a_margin_is_tracked_to_the_goal():
    """The isoenergetic optimum rides the rotor-speed limit 80 % of the time, so a tracking
    controller has no room to correct; planned 3 % below the limits and flown with the true
    ones it ends within 5 cm, where open loop the same plan drifts metres."""
    p = scenarios.scenario3()
    v = p.vehicle
    margin = dataclasses.replace(p, vehicle=v.with_limits(w_max=0.97 * v.w_max,
                                                          max_rotor_accel=900.0))
    r = solve(margin, SolveOptions(knots=61))
    assert r.success and r.energy_J == pytest.approx(22000.0, abs=1.0)
    assert r.verification["open_loop_drift_m"] > 0.5
    flown = track(r, w_max=v.w_max, max_rotor_accel=1000.0)
    assert flown.extra["terminal_error_m"] < 0.05
    assert flown.extra["max_rotor_speed_rad_s"] <= v.w_max + 1e-6
    assert flown.extra["plan_at_rotor_limit_fraction"] == 0.0 and "hint" not in summary(flown)


def test_planar_tracking_and_its_model_error():
    r = solve(scenarios.planar_case(1, "free"), SolveOptions(knots=101))
    nominal = track(r)
    assert nominal.extra["terminal_error_m"] < 0.02
    heavier = track(r, Disturbance(mass_factor=1.05))
    assert heavier.extra["terminal_error_m"] < 0.05
    assert heavier.energy_J > nominal.energy_J
    with pytest.raises(InputError, match="the planar model has its own drag and no wind"):
        track(r, Disturbance(wind=(1.0, 0.0, 0.0)))


def test_monte_carlo_of_gust_draws_on_two_workers_writes_csv_and_figure(s1, tmp_path,
                                                                          capsys):
    _, path = s1
    out, fig = tmp_path / "mc.csv", tmp_path / "mc.png"
    code = main(["track", str(path), "--gusts", "0.5", "--seed", "7", "--monte-carlo", "4",
                 "--workers", "2", "--csv", str(out), "--figure", str(fig)])
    assert code == 0, capsys.readouterr()
    rows = list(csv.DictReader(out.open()))
    assert [int(row["seed"]) for row in rows] == [7, 8, 9, 10]
    assert all(float(row["gust_sigma"]) == 0.5 for row in rows)
    energies = [float(row["realized_energy_J"]) for row in rows]
    assert len(set(energies)) == 4  # different draws, different flights
    assert all(float(row["terminal_error_m"]) < 0.1 for row in rows)
    assert fig.stat().st_size > 10_000


def test_monte_carlo_draws_mass_errors_reproducibly(s1, tmp_path, capsys):
    """--mass-spread: each draw flies its own seeded mass (a payload error); the heavier
    draws spend more, and the same seeds draw the same masses."""
    from drake_energy.vehicles.params import Disturbance
    from drake_energy.apps.sweep import draw_disturbance
    _, path = s1
    out = tmp_path / "mc.csv"
    assert main(["track", str(path), "--mass-spread", "0.05", "--monte-carlo", "3",
                 "--workers", "2", "--csv", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    masses = [float(row["mass_factor"]) for row in rows]
    assert len(set(masses)) == 3 and all(0.8 < m < 1.2 for m in masses)
    assert masses == [draw_disturbance(Disturbance(), i, mass_spread=0.05).mass_factor
                      for i in range(3)]
    energy = [float(row["realized_energy_J"]) for row in rows]
    assert np.argsort(masses).tolist() == np.argsort(energy).tolist()
    assert all(float(row["gust_sigma"]) == 0.0 for row in rows)


@pytest.mark.slow
def test_monte_carlo_of_20_gust_draws(s1, tmp_path):
    _, path = s1
    assert main(["track", str(path), "--gusts", "1.0", "--monte-carlo", "20", "--workers", "2",
                 "--csv", str(tmp_path / "mc.csv"), "--figure", str(tmp_path / "mc.png")]) in (
        0, 1)
    assert len(list(csv.DictReader((tmp_path / "mc.csv").open()))) == 20


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--monte-carlo", "3", "--csv", "x.csv"], "--monte-carlo draws gusts or model errors"),
    (["--monte-carlo", "3", "--csv", "x.csv", "--mass-spread", "0.7"],
     "--mass-spread is a relative standard deviation in [0, 0.5)"),
    (["--mass-error", "-1"], "the mass error factor (--mass-error) must be a positive number"),
    (["--gusts", "-1"], "gusts (--gusts) must be a standard deviation >= 0"),
    (["--vehicle", "q1", "--wind", "2", "0", "0"], "wind acts through drag, and vehicle 'q1'"),
])
def test_bad_tracking_input_is_one_line(s1, tmp_path, args, message, capsys, monkeypatch):
    _, path = s1
    monkeypatch.chdir(tmp_path)
    assert main(["track", str(path), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(message_lines(err)) == 1, err


@pytest.mark.fast
def test_flown_clearance_of_a_synthetic_path_names_the_broken_term():
    """The world check of the flown path, on a straight climb past a sphere: each term's
    least margin, the least distance to an obstacle's surface, and a one-line breach."""
    from drake_energy.flight.clearance import flown_clearance, world_lines
    from drake_energy.models import get_model
    from drake_energy.vehicles.files import phantom2
    model = get_model("quadrotor3d")
    t = np.linspace(0.0, 10.0, 101)
    x = np.zeros((len(t), model.n_x))
    x[:, 0], x[:, 4] = 0.4 * t, 0.5 * t - 0.002  # starts 2 mm below the floor
    world = dict(floor=0.0, geofence=[-1.0, 5.0, -2.0, 2.0, -1.0, 6.0], clearance_m=0.3,
                 obstacles=[dict(kind="sphere", centre=[2.0, 1.0, 2.5], radius=0.5)])
    from drake_energy.problems import FixedTime, Problem, World
    # a result's problem description (read back by Problem.from_dict)
    problem = Problem(phantom2(), (4.0, 0.0, 5.0), FixedTime(10.0),
                      world=World.from_dict(world)).describe()
    f = flown_clearance(problem, phantom2(), model, t, x)
    # 2 mm below the floor at take-off: on the ground, which the simulation does not model
    assert f["flown_floor_sink_on_ground_m"] == pytest.approx(0.002)
    assert f["flown_floor_min_margin_m"] > 0.05 and f["flown_world_kept"] is True
    assert f["flown_geofence_min_margin_m"] == pytest.approx(1.0 - 0.002 - 0.3)  # z >= -1
    assert f["flown_geofence_closest"] == "the geofence wall z = -1 m"
    # the path passes (2, 0, 2.5) at t = 5 s: 1 m from the centre, 0.5 m from the surface
    assert f["flown_min_clearance_m"] == pytest.approx(0.5, abs=1e-5)
    assert f["flown_obstacles_min_margin_m"] == pytest.approx(0.5 - 0.3, abs=1e-5)
    assert f["flown_min_clearance_obstacle"] == "sphere at (2, 1, 2.5) r 0.5"
    lines = world_lines(f, world)
    assert lines[0].startswith("world          flown: floor z >= 0 m (lowest 0.0")
    assert "sank 0.002 m on the ground" in lines[0]
    assert "geofence walls kept at the clearance with 0.698 m to spare" in lines[0]
    assert lines[1].startswith("clearance      flown, 1 obstacle: least 0.500 m (required "
                               "0.300 m) from the sphere")
    # airborne, a dip through the floor is a breach, named in one line
    x[40:45, 4] = -0.01
    f = flown_clearance(problem, phantom2(), model, t, x)
    assert f["flown_world_kept"] is False
    assert f["flown_world_breach"] == ("the flown path is below the floor at z = 0 m by 0.01 m"
                                       " at t = 4.00 s")
    # a path that ends through the floor far from the goal flew through it: not "on the
    # ground" (the trial's strayed MPC flight sank 2 m, 10 m off its goal, and passed)
    strayed = x.copy()
    strayed[:, 4] = 0.5 * t - 0.002
    strayed[90:, 4] = -2.0
    strayed[90:, 0] = 14.0
    f = flown_clearance(problem, phantom2(), model, t, strayed)
    assert f["flown_world_kept"] is False and "below the floor" in f["flown_world_breach"]
    strayed[90:, 0] = 4.3  # landed within the tube of the goal: the ground
    assert flown_clearance(problem, phantom2(), model, t, strayed)["flown_floor_sink_on_ground_m"
                                                                  ] == pytest.approx(2.0)
    # within the 1 mm tolerance the world is kept; an empty world reports nothing
    x[40:45, 4] = -0.0009
    assert flown_clearance(problem, phantom2(), model, t, x)["flown_world_kept"] is True
    assert flown_clearance(dict(world=dict(floor=None)), phantom2(), model, t, x) == {}


def test_track_reports_the_flown_clearance_and_fails_on_an_obstacle_in_its_path(tmp_path,
                                                                                 capsys):
    """A plan round a sphere, flown: the least clearance is the plan's (exit 0); the same
    plan with a sphere put on its path in its stored world fails in one line (exit 1)."""
    import json
    plan = tmp_path / "round.json"
    assert main(["solve", "--goal", "4", "5", "6", "--tf", "20", "--knots", "41",
                 "--obstacle", "sphere", "2", "2.5", "3", "1.5", "--out", str(plan)]) == 0
    capsys.readouterr()
    out = tmp_path / "flown.json"
    assert main(["track", str(plan), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    e = Result.load(out).extra
    assert e["flown_min_clearance_m"] > e["flown_required_clearance_m"] - 1e-3
    assert e["flown_min_clearance_obstacle"] == "sphere at (2, 2.5, 3) r 1.5"
    assert e["flown_floor_min_margin_m"] > -1e-3 and e["flown_world_kept"] is True
    assert (f"clearance      flown, 1 obstacle: least {e['flown_min_clearance_m']:.3f} m "
            "(required") in text
    assert "world          flown: floor z >= 0 m" in text
    d = json.loads(plan.read_text())
    k = int(np.argmin(np.abs(np.array(d["t"]) - 14.0)))
    on_path = [round(float(d["x"][k][i]), 3) for i in (0, 2, 4)]
    d["problem"]["world"]["obstacles"].append(dict(kind="sphere", centre=on_path, radius=0.3))
    bad = tmp_path / "blocked.json"
    bad.write_text(json.dumps(d))
    assert main(["track", str(bad)]) == 1
    err = capsys.readouterr().err
    assert len(message_lines(err)) == 1, err
    assert ("drake-energy: error: the tracked flight breaks the world: the flown path is "
            "inside the clearance of the sphere at") in err
    assert "r 0.3 by 0.69" in err and "at t = 14.00 s (clearance 0.395 m)" in err


def test_riccati_gains_are_drakes_finite_horizon_lqr():
    """The TVLQR from the symbolic linearisation (flight.lqr) against Drake's
    FiniteHorizonLinearQuadraticRegulator on the model's LeafSystem plant, same plan, same
    weights: the gains agree to the Riccati integration's accuracy (a wrong sign, a missing
    term or a transposed B would be off by order one)."""
    from drake_energy.flight.lqr import drake_regulator
    from drake_energy.flight.tracking import TrackingWeights, _plan, tvlqr_gains
    from drake_energy.models import model_of
    r = solve(scenarios.planar_case(1, "free"), SolveOptions(knots=51))
    vehicle, w = planned_vehicle(r), TrackingWeights()
    model = model_of(vehicle)
    ours = tvlqr_gains(r, vehicle, w)
    X, U = _plan(r, model)
    Q = w.Q(model)
    drake = drake_regulator(X, U, vehicle, Q, w.R(model), w.terminal * Q)
    for t in np.linspace(r.t[0], r.t[-1], 7):
        K, k0 = ours.at(t)
        Kd = drake.K.value(t)
        assert np.abs(K - Kd).max() <= 1e-2 * np.abs(Kd).max(), t
        assert np.abs(k0 - drake.k0.value(t).ravel()).max() <= 1e-2 * (
            1.0 + np.abs(drake.k0.value(t)).max()), t
        assert np.allclose(ours.S[np.searchsorted(ours.t, t) - 1],
                           ours.S[np.searchsorted(ours.t, t) - 1].T)


def test_monte_carlo_success_uses_the_end_tolerance_given(s1, tmp_path, capsys):
    """--end-tol decides each draw's success, as it does a single flight's."""
    _, path = s1
    csv_path = tmp_path / "mc.csv"
    assert main(["track", str(path), "--gusts", "1", "--monte-carlo", "2", "--workers", "1",
                 "--end-tol", "1e-5", "--csv", str(csv_path)]) == 1
    rows = list(csv.DictReader(csv_path.open()))
    assert [r["success"] for r in rows] == ["False", "False"]
    assert "2 draws, 0 within 1e-05 m of the end, 0 succeeded" in capsys.readouterr().out


def test_the_c_plus_plus_flown_plant_flies_like_the_leaf_systems(s1, monkeypatch):
    """The closed loop flies systems.symbolic_disturbed_flight (one SymbolicVectorSystem: no
    Python per derivative); the LeafSystems (FlownQuadrotor, RotorLimits, BldcMotors, the
    meter) are the reference.  A hard flight: gusts about a 3 m/s wind, 10 % heavier, an
    offset start and rotors capped at 940 rad/s, so the rotor limits act."""
    import functools

    import drake_energy.flight.harness as harness
    import drake_energy.flight.tracking as tracking
    r, _ = s1
    d = Disturbance(wind=(3.0, 0.0, 0.0), gust_sigma=1.0, mass_factor=1.1, seed=3,
                    initial_offset=(0.05, 0.0, 0.0))
    built = []
    symbolic = harness.symbolic_disturbed_flight
    monkeypatch.setattr(harness, "symbolic_disturbed_flight",
                        lambda *a, **k: built.append(1) or symbolic(*a, **k))
    fast = track(r, d, w_max=940.0)
    assert built == [1]  # track flies the C++ plant by default
    monkeypatch.setattr(tracking, "fly", functools.partial(tracking.fly, plant="leaf"))
    leaf = track(r, d, w_max=940.0)
    assert fast.extra["time_at_rotor_limit_s"] > 0.5  # the limits do act
    assert fast.extra["time_at_rotor_limit_s"] == pytest.approx(
        leaf.extra["time_at_rotor_limit_s"], abs=0.05)
    assert fast.energy_J == pytest.approx(leaf.energy_J, rel=1e-5)
    np.testing.assert_allclose(fast.x, leaf.x, atol=1e-4)  # m, m/s, rad, rad/s
    np.testing.assert_allclose(fast.u, leaf.u, atol=1e-2)  # rad/s^2, applied


def test_the_rotor_limit_hint_comes_with_the_failures_it_explains():
    """Scenario 3 rides the rotor-speed limit: tracked with its true limits it ends metres
    off, and the summary says why (the plan leaves the controller no room); the same flight
    failing only its tube (the end tolerance opened wide) gets no such hint."""
    r = solve(scenarios.scenario3(), SolveOptions(knots=61))
    flown = track(r)
    assert not flown.success and "leaving the controller no room" in summary(flown)
    tube_only = track(r, end_tol=1e4)
    assert not tube_only.success and not tube_only.extra["flown_tube_kept"]
    assert "controller no room" not in summary(tube_only)


def test_a_crazyflie_fast_hop_is_tracked_to_its_end_with_the_planned_energy():
    """The LQR horizon's hover past the end holds the end state with zero inputs from the end
    on (issue 38): the Crazyflie's 1.5 s hop ends with its rotors accelerating at ~1e4
    rad/s^2, and a hold that carried those rates into its cubic segment (or ramped the
    inputs down over it) swung the held rotor speeds by thousands of rad/s; the regulator's
    affine term followed that swing back into the flight, which ended 14.7 cm off (exit 1)
    with 6.6 % more energy at these 41 knots (now 0.16 cm, +0.05 %)."""
    from drake_energy.problems import FixedTime, Problem
    from drake_energy.vehicles.files import get_vehicle
    from drake_energy.flight.tracking import TrackingWeights, tvlqr_gains
    r = solve(Problem(vehicle=get_vehicle("crazyflie21"), goal=(2.0, 0.0, 1.0),
                      time=FixedTime(1.5)), SolveOptions(knots=41))
    assert r.success
    # the plan ends with its rotors accelerating hard: the case the hold must not carry on
    assert np.abs(r.u[-1]).max() > 0.5 * planned_vehicle(r).max_rotor_accel
    flown = track(r)
    e = flown.extra
    assert flown.success and e["terminal_error_m"] < 0.01
    assert abs(e["energy_change_pct"]) < 0.5
    # past the end the reference is a still hover: the affine term is nil there
    gains = tvlqr_gains(r, planned_vehicle(r))
    after = gains.t > r.t[-1] + 0.1
    assert after.any() and TrackingWeights().hold > 0
    assert np.abs(gains.k0[after]).max() < 1e-6


@pytest.mark.fast
def test_the_tracked_energy_line_says_what_the_meter_counts():
    """The meter integrates the motors' e*i and the avionics' draw: the line names both."""
    from types import SimpleNamespace

    from drake_energy.flight.tracking import _metered
    with_avionics = {"vehicle_params": {"energy": {"avionics_power": 0.687}}}
    assert _metered(SimpleNamespace(problem=with_avionics)) == "motors' e*i + 0.687 W avionics"
    without = {"vehicle_params": {"energy": {"avionics_power": 0.0}}}
    assert _metered(SimpleNamespace(problem=without)) == "motors' e*i"
