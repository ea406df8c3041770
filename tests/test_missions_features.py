"""Real missions (issue 13): drag and wind in the 3D model."""

import numpy as np
import pytest

from drake_energy import FreeTime, Problem, SolveOptions, phantom2, solve
from drake_energy.apps import scenarios
from drake_energy.models import get_model


def test_zero_drag_and_still_air_reproduce_the_model_exactly():
    x = np.random.default_rng(0).normal(size=16)
    x[12:16] += 900.0
    a = np.ones(4)
    model = get_model("quadrotor3d")
    plain = model.rhs(x, a, phantom2())
    assert np.array_equal(plain, model.rhs(x, a, phantom2().in_air(drag=(0, 0, 0),
                                                                      wind=(3, 0, 0))))
    dragged = model.rhs(x, a, phantom2().in_air(drag=(0.3, 0.3, 0.3)))
    assert not np.allclose(plain[[1, 3, 5]], dragged[[1, 3, 5]])
    # Isotropic drag is -d (v - wind) whatever the attitude.
    iso = model.rhs(x, a, phantom2().in_air(drag=(0.3, 0.3, 0.3), wind=(1.0, -2.0, 0.5)))
    np.testing.assert_allclose(iso[[1, 3, 5]] - plain[[1, 3, 5]],
                               -0.3 * (x[[1, 3, 5]] - [1.0, -2.0, 0.5]), atol=1e-12)
    # The paper's scenario 1 with explicit zero drag: the same optimum to the last digit.
    p = scenarios.scenario1()
    still = solve(p, SolveOptions(knots=21), verify=False)
    zero = solve(Problem(p.vehicle.in_air(drag=(0, 0, 0), wind=(0, 0, 0)), p.goal, p.time,
                         goal_yaw=p.goal_yaw, world=p.world), SolveOptions(knots=21),
                 verify=False)  # (the same world: the paper's empty space)
    assert zero.energy_J == still.energy_J


def test_a_headwind_costs_more_and_a_tailwind_less_on_a_long_flight():
    def fly(wind):
        v = phantom2().in_air(drag=(0.3, 0.3, 0.3), wind=wind)
        return solve(Problem(v, (40.0, 0.0, 0.0), FreeTime(1.0, 60.0), max_rotor_accel=1000.0),
                     SolveOptions(knots=61))
    still, head, tail = fly((0, 0, 0)), fly((-5, 0, 0)), fly((5, 0, 0))
    for r in (still, head, tail):
        assert r.success, r.verification.get("checks")
    assert head.energy_J > still.energy_J * 1.03 > still.energy_J > tail.energy_J
    assert head.tf_s > still.tf_s > tail.tf_s


@pytest.mark.fast
def test_body_drag_is_the_rotated_diagonal_for_any_coefficients():
    """-R diag(d) R' (v - wind) for isotropic, axisymmetric and three different coefficients
    (dynamics.body_drag rotates only the axes whose coefficient differs from the shared
    one), at random attitudes."""
    from drake_energy.models import dynamics as dyn
    rng = np.random.default_rng(3)
    wind = np.array([1.0, -2.0, 0.5])
    for drag in [(0.3, 0.3, 0.3), (0.3, 0.3, 0.0), (0.0, 0.0, 0.5), (0.1, 0.2, 0.3),
                 (0.2, 0.0, 0.2)]:
        v = phantom2().in_air(drag=drag, wind=tuple(wind))
        for x in rng.normal(size=(5, 16)):
            R = np.array(dyn.body_axes(x[6], x[8], x[10]), float)  # rows: the body axes
            want = -R.T @ np.diag(drag) @ R @ (x[[1, 3, 5]] - wind)
            np.testing.assert_allclose(dyn.body_drag(x, v), want, rtol=0, atol=1e-13)


@pytest.mark.fast
def test_drag_and_wind_input_is_checked():
    from drake_energy import InputError
    with pytest.raises(InputError, match=r"drag coefficients \(--drag\) must be >= 0"):
        phantom2().in_air(drag=(-0.1, 0, 0))
    with pytest.raises(InputError, match=r"wind \(--wind\) needs three finite numbers"):
        phantom2().in_air(wind=(1.0, 2.0))


def test_no_regeneration_costs_what_the_drive_draws():
    """morbidi2021 Case 1, free T: the regenerating optimum spins the rotors down and banks
    their energy; a drive that cannot regenerate pays each motor's e*i where positive.  The
    no-regeneration optimum draws more than the regenerating one nets, less than the
    regenerating trajectory would draw, and the replay's exact integral of max(0, e*i)
    agrees with it."""
    from dataclasses import replace
    p = scenarios.planar_case(1, "free")
    regen = solve(p, SolveOptions(knots=101))
    plain = solve(replace(p, regeneration=False), SolveOptions(knots=101))
    assert regen.success and plain.success, plain.verification.get("checks")
    v = plain.verification
    assert v["energy_accounting"].startswith("e*i > 0 per motor")
    assert plain.energy_J == pytest.approx(v["energy_drawn_resimulated_J"], rel=2e-3)
    from drake_energy.verification.verify import simulate
    regen_drawn = simulate(regen, p.vehicle, drawn=True)["drawn_energy_J"][-1]
    assert regen.energy_J < plain.energy_J < regen_drawn
    assert plain.extra["energy_net_J"] <= plain.energy_J + 1e-6  # regeneration would return


def test_a_waypoint_is_passed_at_a_free_time_and_costs_energy(tmp_path, capsys):
    """Phantom 2 from the origin to [4, 5, 6] through [2, 2, 3] in 20 s (the issue's case)."""
    import json

    from drake_energy.cli import main
    out = tmp_path / "via.json"
    assert main(["solve", "--via", "2", "2", "3", "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    v = d["verification"]
    assert d["success"] and v["checks"]["waypoints"]
    (w,) = d["waypoints"]
    assert w["position"] == [2.0, 2.0, 3.0] and 0.0 < w["time_s"] < 20.0
    assert max(v["waypoint_knot_error_m"]) < 1e-6  # the knot is on the waypoint
    assert max(v["waypoint_open_loop_error_m"]) < 0.01  # the replay passes within 1 cm
    direct = scenarios.MORBIDI2016["scenario1_energy"].value
    assert d["energy_J"] > 26237.247 and d["energy_J"] == pytest.approx(direct, rel=1e-3)
    # At rest there at 5 s: more energy again.
    assert main(["solve", "--via", "2", "2", "3", "--via-time", "5", "--via-stop", "--out",
                 str(out)]) == 0
    stop = json.loads(out.read_text())
    assert stop["waypoints"][0]["time_s"] == pytest.approx(5.0)
    assert stop["energy_J"] > d["energy_J"]
    j = stop["waypoints"][0]["knot"]
    assert np.abs(np.array(stop["x"])[j, [1, 3, 5]]).max() < 1e-9  # at rest at the knot


def test_a_planar_waypoint_with_free_end_time_verifies():
    from dataclasses import replace
    p = scenarios.planar_case(2, "free")
    direct = solve(p, SolveOptions(knots=101))
    via = solve(replace(p, via=((1.0, 6.0),)), SolveOptions(knots=101))
    assert via.success, via.verification.get("checks")
    assert via.energy_J > direct.energy_J
    assert 0.0 < via.extra["waypoints"][0]["time_s"] < via.tf_s


@pytest.mark.fast
def test_bad_waypoints_are_named(capsys):
    from drake_energy.cli import main
    for args, message in (
            (["--via", "1", "2"], "--via takes 3 coordinates X Y Z [m]"),
            (["--via", "1", "1", "1", "--via", "2", "2", "2", "--via-time", "5", "3"],
             "waypoint times (--via-time) must increase along the waypoints"),
            (["--via", "1", "1", "1", "--via-time", "30"], "is not before the end time"),
            (["--via", "1", "1", "1", "--via-time", "1", "2"], "--via-time needs one time "
                                                               "per --via"),
            (["--via-stop"], "--via-stop needs --via waypoints")):
        assert main(["solve", *args]) == 2
        assert message in capsys.readouterr().err


def test_no_regen_case3_starts_from_the_regenerating_flight():
    """morbidi2021 Case 3 at T = 2.5 s without regeneration: the 0.5 W smoothing of
    max(0, e*i) is not reached from the flatness guess (3000 iterations); from the
    regenerating flight's optimum (smooth, solved first) it is, at 0.5 W, no steps."""
    import dataclasses

    from drake_energy import SolveOptions, solve
    p = dataclasses.replace(scenarios.planar_case(3, "compare"), regeneration=False)
    r = solve(p, SolveOptions(knots=101))
    assert r.success, r.verification.get("checks")
    start = r.extra["regenerating_start"]  # the regenerating optimum, below this one
    assert start["iterations"] > 0 and start["energy_J"] < r.energy_J
    # the start's iterations are all its own solves', and the summary line says them
    assert start["iterations"] + r.iterations == r.extra["iterations_total"]
    from drake_energy.cli.report import _passes_note
    assert f"+ {start['iterations']} for the regenerating flight first" in _passes_note(r)
    assert r.extra["drawn_power_eps_W"] == 0.5 and "drawn_power_continuation" not in r.extra
    from drake_energy.verification.verify import Tolerances, verify_result
    regen = solve(scenarios.planar_case(3, "compare"), SolveOptions(knots=101))
    drawn_by_regen = verify_result(regen, p, Tolerances())["energy_drawn_resimulated_J"]
    # drawing only the positive e*i costs more than the net of the regenerating optimum,
    # and less than what that optimum would draw from a drive that cannot regenerate
    assert regen.energy_J < r.energy_J < drawn_by_regen
    assert abs(r.verification["energy_rel_error"]) < 2e-3


def test_no_regen_case3_is_reached_by_lowering_the_smoothing_in_steps():
    """The fallback when the 0.5 W solve fails (here forced: from the flatness guess, as
    before the regenerating start): lowering the smoothing from 20 W in steps, each solve
    warm from the last, converges and verifies at 1 W or less."""
    import dataclasses

    from drake_energy import SolveOptions
    from drake_energy.pipeline.planner import Planner, drawn_power_continuation
    p = dataclasses.replace(scenarios.planar_case(3, "compare"), regeneration=False)
    planner = Planner(p, SolveOptions(knots=101))
    failed = planner.solve(dataclasses.replace(p, regeneration=True), verify=False)
    failed.solver_converged = False  # (any Result: the steps only add to its time)
    with planner.token.running():
        r, used = drawn_power_continuation(planner, p, planner.options, None, failed)
    assert r.success, r.verification.get("checks")
    steps = r.extra["drawn_power_continuation"]
    assert [s["drawn_power_eps_W"] for s in steps][:4] == [20.0, 5.0, 2.0, 1.0]
    assert used.drawn_eps <= 1.0 and r.extra["drawn_power_eps_W"] <= 1.0
