"""Re-planning in flight: the receding-horizon controller (flight.mpc) against TVLQR tracking
of the same plan under the same disturbance, its report, its failures and its ghosts."""

import dataclasses

import numpy as np
import pytest

from drake_energy import Result, SolveOptions, solve
from drake_energy.apps import scenarios
from drake_energy.cli import main
from drake_energy.core.errors import InputError
from drake_energy.flight.replan import ReplanSettings, Replanner
from drake_energy.flight.tracking import planned_vehicle, summary, track
from drake_energy.transcription import placement
from drake_energy.vehicles.params import Disturbance
from conftest import NO_COMPILER, message_lines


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
    # one re-plan every 0.5 s while more than 1 s remains: t = 0.5 .. 19.0; the budget is
    # in simulated time, so none misses it however busy the machine is
    assert e["replans"] == 38 - 1 and e["replan_failures"] == 0
    # each flown from its modelled delay on (25 ms + 5 ms per iteration, at 200 Hz steps)
    for t0, n, t_adopted in zip(np.arange(1, 38) * 0.5, e["replan_iterations"],
                                e["replan_adopted_at_s"]):
        assert t0 + 0.025 + 0.005 * n - 1e-9 <= t_adopted < t0 + 0.025 + 0.005 * n + 5e-3
    # the tracking error is measured to the plan in force (a 31-knot re-plan differs from
    # the 101-knot plan by centimetres; the vehicle follows it to a fraction of a mm)
    assert e["max_tracking_error_m"] < 1e-3 < e["max_distance_from_original_plan_m"]
    assert 0 < e["replan_solve_time_median_s"] <= e["replan_solve_time_max_s"]
    assert 0 < e["replan_cpu_time_median_s"]
    assert len(e["replanned_paths"]) == e["replans"]
    # each re-plan ends at the goal at the plan's end time
    for p in e["replanned_paths"]:
        assert p["t"][-1] == pytest.approx(r.tf_s, abs=1e-9)
        assert np.allclose(p["position"][-1], r.problem["goal"], atol=1e-6)
    assert "re-plans       37: 37 adopted, 0 discarded" in summary(mpc)


def test_replans_that_miss_their_budget_are_counted_and_the_plan_is_kept(scenario1_file):
    """A re-plan that cannot converge within its budget is not adopted: the flight goes on
    with the last plan, so with none adopted it is the TVLQR flight to the last joule.  A
    simulated budget of 30 ms leaves one IPOPT iteration after the 25 ms latency (the
    re-plans need 3-5); a wall budget of 1 us is missed on any machine."""
    r, _ = scenario1_file
    tvlqr = track(r).energy_J
    for settings, why in ((ReplanSettings(period=4.0, time_budget_s=0.03), "not converged"),
                          (ReplanSettings(period=4.0, time_budget_s=1e-6, clock="wall"),
                           "stopped by time")):
        mpc = track(r, controller="mpc", replan=settings)
        e = mpc.extra
        assert e["replans"] == 4 and e["replan_failures"] == 4 and e["replanned_paths"] == []
        assert e["replans_adopted"] == 0 and sum(e["replan_discarded_why"].values()) == 4
        assert why in " ".join(e["replan_failure_reasons"])
        assert mpc.energy_J == pytest.approx(tvlqr, rel=1e-12)
    assert settings.clock == "wall" and "4 discarded, 4 stopped by time" in summary(mpc)


@pytest.mark.fast
def test_the_adoption_rule_and_its_budget():
    """Adopted iff converged and the delay within the budget; the simulated delay is the
    latency plus the iterations' cost, and IPOPT is capped at what fits in the budget."""
    from drake_energy.flight.mpc import adopted
    from drake_energy.flight.replan import Replan
    s = ReplanSettings()  # period 0.5 s, budget the period, 25 ms + 5 ms per iteration
    assert s.clock == "simulated" and s.budget_s == 0.5 and s.iteration_cap == 95
    assert s.delay_s(10, wall_seconds=99.0) == pytest.approx(0.075)  # the wall is ignored
    assert ReplanSettings(clock="wall").delay_s(10, wall_seconds=0.3) == 0.3
    assert ReplanSettings(clock="wall").iteration_cap == 200
    ok = Replan(1.0, None, True, 95, 0.1, delay_s=s.delay_s(95, 0.1))
    assert adopted(ok, s) == (True, "")
    late = Replan(1.0, None, True, 96, 0.1, delay_s=s.delay_s(96, 0.1))
    assert not adopted(late, s)[0] and "over the budget" in adopted(late, s)[1]
    failed = Replan(1.0, None, False, 95, 0.1, "not converged: Maximum_Iterations_Exceeded")
    assert adopted(failed, s) == (False, failed.why)
    for kwargs, message in (
            (dict(time_budget_s=0.6), "longer than the period"),
            (dict(time_budget_s=0.02), "leaves no IPOPT iteration"),
            (dict(clock="cpu"), "--replan-clock must be one of"),
            (dict(latency_s=-1.0), "--replan-latency"),
            (dict(iteration_cost_s=0.0), "--replan-iteration-cost")):
        with pytest.raises(InputError, match=message):
            ReplanSettings(**kwargs)


def _short_windy_flight():
    from drake_energy.problems import FixedTime, Problem, World
    from drake_energy.vehicles.files import get_vehicle
    p = Problem(get_vehicle("phantom2"), (2.0, 1.0, 1.5), FixedTime(4.0), world=World.empty())
    return solve(p, SolveOptions(knots=31))


def test_the_same_mpc_flight_twice_and_under_cpu_load_is_the_same_flight():
    """The re-plans' budget is simulated time: the same input gives the same adopted
    re-plans (iterations, adoption times) and the same energy to the last bit, also with two
    busy-loop processes competing for this machine's two cores."""
    import subprocess
    import sys
    r = _short_windy_flight()
    d = Disturbance(wind=(3.0, 0.0, 0.0), mass_factor=1.1)
    settings = ReplanSettings(period=0.25, estimate_wind=True)

    def fly():
        f = track(r, d, controller="mpc", replan=settings)
        e = f.extra
        return (e["replan_iterations"], e["replan_adopted_at_s"], e["replan_failures"],
                f.energy_J, e["terminal_error_m"], e["wind_estimate_m_s"])

    first = fly()
    assert len(first[1]) >= 10  # re-plans adopted (0.25 .. 2.75 s, each its own delay)
    busy = [subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(2)]
    try:
        again = fly()  # the same flight a second time, on a machine twice as busy
    finally:
        for b in busy:
            b.kill()
            b.wait()
    assert again == first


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
    from drake_energy.outputs.replay import hud_html, replanned_paths, with_ghosts
    paths = replanned_paths([flown])
    assert len(paths) == e["replans"] - e["replan_failures"]
    alphas = [a for _, _, a in paths]
    assert alphas == sorted(alphas) and alphas[0] < alphas[-1]
    assert "re-planned paths" in hud_html(with_ghosts(flown), 1.0)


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


def test_the_replans_of_a_flight_hold_one_scaling_and_walk_the_dynamics_once(scenario1_file):
    """A re-plan's horizon shrinks, and the units from the problem (its energy unit: the
    hover energy of a mean interval) would change every plant constant with it: the re-plans
    of one flight hold the first one's units, so the second re-plan walks no expression
    (its dynamics and rows are looked up by their numbers) and its CPU time is reported."""
    from drake_energy.solvers import expressions
    r, _ = scenario1_file
    rp = Replanner(r, planned_vehicle(r))
    first = rp.replan(0.0, r.x[0, :16], r, 0.0)
    units = rp.scaling
    assert first.ok and units is not None and units.time_s == pytest.approx(r.tf_s)
    walked = len(expressions._WALKED)
    x = r.sample([4.0])[0][0][:16]
    later = rp.replan(4.0, x, first.plan, 0.0)
    assert later.ok and rp.scaling is units
    assert len(expressions._WALKED) == walked
    assert 0 < later.cpu_seconds and 0 < later.seconds
    assert later.plan.t[-1] == pytest.approx(r.tf_s - 4.0)


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--controller", "mpc", "--replan-period", "0"], "--replan-period must be a positive"),
    (["--controller", "mpc", "--replan-knots", "2"],
     "re-plan knots (--replan-knots) must be an integer"),
    (["--controller", "mpc", "--replan-budget", "-1"], "--replan-budget must be a positive"),
    (["--estimate-wind"], "--estimate-wind is for --controller mpc"),
    (["--replan-period", "1"], "--replan-period is for --controller mpc"),
    (["--controller", "mpc", "--replan-margin", "-0.1"], "--replan-margin must be a number"),
    (["--replan-margin", "0.05"], "--replan-margin is for --controller mpc"),
    (["--controller", "mpc", "--replan-rti", "0"], "--replan-rti must be a number of IPOPT"),
])
def test_bad_replan_input_is_one_line(tmp_path, args, message, capsys):
    from drake_energy.problems import FixedTime, Problem, World
    from drake_energy.vehicles.files import get_vehicle
    p = Problem(get_vehicle("phantom2"), (1.0, 0.0, 1.0), FixedTime(3.0), world=World.empty())
    path = tmp_path / "r.json"
    solve(p, SolveOptions(knots=11), verify=False).save(path)
    assert main(["track", str(path), *args]) == 2
    lines = message_lines(capsys.readouterr().err)
    assert len(lines) == 1 and message in lines[0], lines


@pytest.mark.fast
def test_a_replan_whose_path_cuts_the_world_between_knots_is_not_adopted():
    """The adoption rule's world check (mpc.cuts_world) on the collocation's interpolant:
    a path kept clear says nothing; the same path in a world with a sphere on its way is
    refused with the sphere named."""
    import copy

    from drake_energy.flight.mpc import cuts_world
    from drake_energy.models import model_of
    from drake_energy.problems import Sphere, World
    plan = solve(scenarios.scenario1(), SolveOptions(knots=31), verify=False)
    vehicle = planned_vehicle(plan)
    model = model_of(vehicle)
    assert cuts_world(plan, plan.problem, vehicle, model) == ""
    mid = plan.state_trajectory().value(10.0).ravel()[list(model.position)]
    problem = copy.deepcopy(plan.problem)
    problem["world"] = World(floor=None, obstacles=(Sphere(tuple(mid), 0.2),)).describe()
    why = cuts_world(plan, problem, vehicle, model)
    assert why.startswith("cuts the world between its knots") and "sphere" in why, why
    # the tube check: its reason is counted in the summary ("3 out of the 1 m tube round the
    # plan"), so it reads for one and for many (it said "3 leaves the 1 m tube")
    from drake_energy.flight.mpc import _positions, leaves_tube
    path = _positions(plan, model)
    assert leaves_tube(plan, path, 1.0, model) == ""
    why = leaves_tube(plan, path + np.array([0.0, 0.0, 5.0]), 1.0, model)
    assert why.startswith("out of the 1 m tube round the plan: "), why
    assert float(why.split(": ")[1].split(" m")[0]) > 1.0, why


def test_a_replan_keeps_the_world_inside_its_intervals():
    """A coarse mesh constrained at its knots only cuts a sphere's clearance between them;
    with interior points (a re-plan's: every interval but the first, whose start is given)
    the path keeps it there too, to the depth left between the points, and each point is
    the collocation's own interpolant."""
    from drake_energy.flight.replan import INTERIOR_POINTS
    from drake_energy.problems import Sphere, World
    from drake_energy.transcription import Transcription
    p = scenarios.scenario1()
    p = dataclasses.replace(p, world=World(obstacles=(Sphere((2.0, 2.5, 3.0), 1.5),)))
    clearance = p.world.clearance_for(p.vehicle)

    def cut(interior):
        tr = Transcription(p, SolveOptions(knots=11), interior_points=interior)
        tr.set_initial_guess(*p.model.flat_guess(p, p.tf_guess()))
        out = tr.solve()
        r = tr.extract(out)
        assert r.solver_converged, r.solver_status
        ts = np.linspace(r.t[1], r.t[-1], 2001)  # the first interval starts as given
        X = np.asarray(r.state_trajectory().vector_values(ts)).T
        d = np.linalg.norm(X[:, list(p.model.position)] - (2.0, 2.5, 3.0), axis=1)
        for k, s, q in placement.interior_positions(tr):  # the interpolant at its points
            t = r.t[k] + s * (r.t[k + 1] - r.t[k])
            at = r.state_trajectory().value(t).ravel()[list(p.model.position)]
            assert np.allclose(out.GetSolution(q), at, atol=1e-9)
        return float(np.max(1.5 + clearance - d))

    knots_only, quarters = cut(()), cut(INTERIOR_POINTS)
    assert knots_only > 0.02  # 2 s intervals, knots only: cut between them by centimetres
    # the quarter points: a quarter of the interval, a cut 1/16 as deep (h^2) in principle
    assert quarters < 0.25 * knots_only and quarters < 0.01, (knots_only, quarters)


def test_mpc_through_the_poles_in_wind_keeps_their_clearance(tmp_path, capsys):
    """The README's poles flight, re-planned in a 2 m/s wind with the wind estimate: every
    re-plan keeps the world at its interior points with the re-plans' margin, and the flown
    path keeps the floor and every pole's clearance (it entered one by 7 mm when the
    re-plans were constrained at their knots only and discarded for cutting it between
    them)."""
    plan = tmp_path / "poles.json"
    assert main(["solve", "--scene", "poles", "--goal", "10", "0", "2", "--free-time",
                 "--max-rotor-accel", "1000", "--routes", "1", "--out", str(plan)]) == 0
    flown = tmp_path / "flown.json"
    code = main(["track", str(plan), "--controller", "mpc", "--wind", "2", "0", "0",
                 "--estimate-wind", "--out", str(flown)])
    out = capsys.readouterr().out
    assert code == 0, out
    e = Result.load(flown).extra
    assert e["flown_world_kept"] and e["flown_min_clearance_m"] >= 0.395 - 1e-3, out
    assert e["replans_adopted"] >= e["replans"] - 1, out  # discarded: at most one
    assert "cuts the world" not in " ".join(e["replan_failure_reasons"])
    # the margin is said, and kept in the JSON
    assert e["replan_world_margin_m"] == 0.02
    assert "keeps the world 0.02 m further than the plan (--replan-margin)" in out


def test_real_time_iterations_cap_each_replan_and_adopt_only_feasible_iterates(
        scenario1_file):
    """--replan-rti N: no re-plan runs more than N IPOPT iterations; an iterate is adopted
    when it keeps every row to RTI_FEASIBILITY, converged or not, and a discarded one says
    by how much it missed."""
    from drake_energy.flight.replan import RTI_FEASIBILITY
    r, _ = scenario1_file
    f = track(r, controller="mpc", replan=ReplanSettings(rti_iterations=3))
    e = f.extra
    assert e["replan_rti_iterations"] == 3 and e["replans_adopted"] >= 1
    assert e["replan_failures"] >= 1  # IPOPT's iterates: often not feasible yet
    assert max(i for i in e["replan_iterations"] if i is not None) <= 3
    reasons = e["replan_failure_reasons"]
    assert all("real-time iterations" in why for why in reasons), reasons
    for why in reasons:  # "... a row violated by 0.00234 > 0.0001"
        assert float(why.split("violated by ")[1].split(" >")[0]) >= RTI_FEASIBILITY
    assert "real-time iterations" in summary(f)


def test_interior_floor_rows_are_the_hermite_of_the_knots():
    """A linear world term (the floor) inside the intervals of a fixed-step re-plan is one
    block of linear rows on the knots' states: at any point, each row is the height of the
    collocation's cubic Hermite at its fraction of its interval."""
    from pydrake.solvers import LinearConstraint
    from drake_energy.flight.replan import INTERIOR_POINTS
    from drake_energy.problems import World
    from drake_energy.transcription import Transcription
    p = dataclasses.replace(scenarios.scenario1(), world=World(floor=0.0))
    N = 11
    tr = Transcription(p, SolveOptions(knots=N), interior_points=INTERIOR_POINTS)
    prog, mt = tr.prog, tr.mt
    rows = (N - 2) * len(INTERIOR_POINTS)
    floors = [b for b in prog.GetAllConstraints() if isinstance(b.evaluator(), LinearConstraint)
              and b.evaluator().num_constraints() == rows]
    assert len(floors) == 1
    x = np.random.default_rng(3).normal(size=prog.num_vars())
    b = floors[0]
    got = b.evaluator().Eval(x[prog.FindDecisionVariableIndices(b.variables())])
    z, vz = p.model.position[-1], p.model.velocity[-1]
    want = []
    for k in range(1, N - 1):
        s0 = x[prog.FindDecisionVariableIndices(mt.state(k))]
        s1 = x[prog.FindDecisionVariableIndices(mt.state(k + 1))]
        h = float(tr.fixed_steps[k])
        for s in INTERIOR_POINTS:
            h00, h10, h01, h11 = placement.hermite(s)
            want.append(h00 * s0[z] + h10 * h * s0[vz] + h01 * s1[z] + h11 * h * s1[vz])
    assert np.allclose(got, want, atol=1e-12)


def _plan_31(scene):
    """Scenario 1 round a sphere on its way, or with its end time free within 20 % of
    the paper's, planned on 31 knots."""
    from drake_energy.problems import FreeTime, Sphere, World
    p = scenarios.scenario1()
    if scene == "sphere":
        p = dataclasses.replace(p, world=World(obstacles=(Sphere((2.0, 2.5, 3.0), 1.5),)))
    else:
        tf = p.time.fixed_tf
        p = dataclasses.replace(p, time=FreeTime(0.8 * tf, 1.2 * tf))
    plan = solve(p, SolveOptions(knots=31), verify=False)
    assert plan.solver_converged, plan.solver_status
    return plan


@pytest.mark.parametrize("scene", ["scenario 1", "sphere", "free time"])
def test_a_cached_replan_is_the_replan_of_a_fresh_program(scenario1_file, scene):
    """The flight's re-plans restart one kept program (its start and its end time, or a
    free end time's bounds, set again as bounds, the solver's translation kept): a later
    re-plan transcribes nothing and is, within IPOPT's tolerance, the re-plan of a program
    transcribed afresh for the same problem (a fixed end time's steps constants in its
    rows, as before the cache), from the same guess."""
    from drake_energy.flight.replan import INTERIOR_POINTS
    from drake_energy.transcription import Transcription
    r = scenario1_file[0] if scene == "scenario 1" else _plan_31(scene)
    rp = Replanner(r, planned_vehicle(r))
    first = rp.replan(0.0, r.x[0, :16], r, 0.0)
    assert first.ok, first.why
    kept = rp.program
    translation = kept._kept["translation"]
    t, m = 4.0, rp.planned.model
    x = r.sample([t])[0][0][:m.n_x].copy()
    x[m.velocity[0]] += 0.1  # off the plan
    later = rp.replan(t, x, first.plan, 0.0)
    assert later.ok, later.why
    assert rp.program is kept and kept._kept["translation"] is translation  # restarted
    problem = rp.problem(t, x, None, float(first.plan.t[-1]))
    fresh = Transcription(problem, rp.planner.options, between_knots="all",
                          interior_points=INTERIOR_POINTS,
                          world_margin=rp.settings.world_margin_m, scaling=rp.scaling)
    assert (fresh.fixed_steps is not None) == (scene != "free time")  # constants
    rp.guess(fresh, t, float(first.plan.t[-1]) - t, first.plan, 0.0)
    want = fresh.extract(rp.planner.run(fresh), costates=False)
    got = later.plan
    assert want.solver_converged, want.solver_status
    if scene != "free time":
        assert got.t[-1] == pytest.approx(r.tf_s - t, rel=1e-12)
    else:  # re-optimised within what remains of the bounds
        bounds = r.problem["time"]
        assert bounds["tf_min"] - t - 1e-9 <= got.t[-1] <= bounds["tf_max"] - t + 1e-9
    np.testing.assert_allclose(got.t, want.t, rtol=0, atol=1e-6)
    np.testing.assert_allclose(got.x[0, :m.n_x], x, rtol=0, atol=1e-9)  # measured
    # positions [m], velocities [m/s], angles [rad], rotor speeds [rad/s]: IPOPT's 1e-6
    np.testing.assert_allclose(got.x, want.x, rtol=0, atol=1e-4)
    assert got.energy_J == pytest.approx(want.energy_J, rel=1e-8)


def test_a_kept_program_restarts_only_for_another_start_and_end_time(scenario1_file):
    """Transcription.restart takes another start and fixed end time; another vehicle (a
    wind estimate's), world or time mode is refused, the program left as it was."""
    from drake_energy.flight.replan import in_wind
    from drake_energy.problems import FreeTime, World
    r, _ = scenario1_file
    rp = Replanner(r, planned_vehicle(r))
    x = r.x[0, :16]
    tr = rp.transcription(rp.problem(0.0, x))
    assert tr.variable_steps and tr.fixed_steps is None
    before = tr.problem
    windy = rp.problem(1.0, x, wind=(2.0, 0.0, 0.0))
    assert windy.vehicle == in_wind(rp.vehicle, (2.0, 0.0, 0.0))
    for other in (windy, dataclasses.replace(before, world=World(floor=-1.0)),
                  dataclasses.replace(before, time=FreeTime(1.0, 20.0))):
        assert not tr.restart(other) and tr.problem is before
    again = rp.problem(2.0, r.sample([2.0])[0][0][:16])
    assert tr.restart(again) and tr.problem is again
    lo = np.concatenate([b.evaluator().lower_bound() for b in tr._step_boxes])
    assert np.allclose(lo, (r.tf_s - 2.0) / (tr.options.knots - 1), rtol=1e-12)
    assert rp.transcription(again) is tr  # the replanner keeps it
    assert rp.transcription(windy) is not tr  # a new one for the wind's vehicle


def test_interior_floor_rows_with_variable_steps_are_the_hermite_of_the_knots():
    """The floor inside the intervals of a re-plan whose time steps stay variables
    (``variable_steps``): one bilinear row per interior point, the height of the
    collocation's cubic Hermite there, in the knots' states and the interval's step."""
    from pydrake.solvers import QuadraticConstraint
    from drake_energy.flight.replan import INTERIOR_POINTS
    from drake_energy.problems import World
    from drake_energy.transcription import Transcription
    p = dataclasses.replace(scenarios.scenario1(), world=World(floor=0.0))
    N = 11
    tr = Transcription(p, SolveOptions(knots=N), interior_points=INTERIOR_POINTS,
                       variable_steps=True)
    prog, mt = tr.prog, tr.mt
    rows = [b for b in prog.GetAllConstraints()
            if isinstance(b.evaluator(), QuadraticConstraint)
            and mt.time_step(1)[0].get_id() in {v.get_id() for v in b.variables()}
            and b.evaluator().num_constraints() == 1 and len(b.variables()) == 5]
    assert len(rows) == len(INTERIOR_POINTS)  # the floor's in interval 1
    x = np.random.default_rng(3).normal(size=prog.num_vars())
    s0 = x[prog.FindDecisionVariableIndices(mt.state(1))]
    s1 = x[prog.FindDecisionVariableIndices(mt.state(2))]
    h = x[prog.FindDecisionVariableIndices(mt.time_step(1))][0]
    z, vz = p.model.position[-1], p.model.velocity[-1]
    got = sorted(float(b.evaluator().Eval(x[prog.FindDecisionVariableIndices(b.variables())])[0])
                 for b in rows)
    want = sorted(h00 * s0[z] + h10 * h * s0[vz] + h01 * s1[z] + h11 * h * s1[vz]
                  for h00, h10, h01, h11 in map(placement.hermite, INTERIOR_POINTS))
    assert np.allclose(got, want, atol=1e-12)


@NO_COMPILER
def test_compiled_replans_fly_the_same_flight(scenario1_file, tmp_path, monkeypatch):
    """ReplanSettings(compiled=True) (track --replan-compile): the re-plans' blocks compiled
    into a fresh cache fly the same flight: the same re-plan iterations, the same energy."""
    monkeypatch.setenv("DRAKE_ENERGY_CACHE", str(tmp_path))
    r, _ = scenario1_file
    a = track(r, controller="mpc", replan=ReplanSettings(period=4.0))
    b = track(r, controller="mpc", replan=ReplanSettings(period=4.0, compiled=True))
    assert list((tmp_path / "compiled").glob("blocks_*.so"))
    assert b.extra["replan_iterations"] == a.extra["replan_iterations"]
    assert b.energy_J == pytest.approx(a.energy_J, rel=1e-9)
