"""Numbers for people (issue 40's trial): an obstacle moved by a studio slider was named
with its centre to 5 decimals, a max-range flight's goal printed unrounded, and a
``--minimize battery-charge`` summary did not say what was minimised."""

from types import SimpleNamespace

import pytest

from drake_energy.cli import main
from drake_energy.cli.report import _goal, _objective_lines
from drake_energy.problems.shapes import Box, Cylinder, Sphere


@pytest.mark.fast
def test_obstacles_are_named_to_the_millimetre():
    assert Sphere((2.345678, -0.0001, 3.0), 0.5).label() == "sphere at (2.346, 0, 3) r 0.5"
    assert (Box((1.23456, 2.0, 0.5), (1.0, 0.33333, 1.0), 0.785398).label()
            == "box at (1.235, 2, 0.5) size (1, 0.333, 1) yaw 0.785")
    assert (Cylinder(5.0, 0.0, 0.15, 0.0, 6.0).label()
            == "cylinder at (5, 0) r 0.15 z 0..6")  # the shipped scenes' labels unchanged


@pytest.mark.fast
def test_a_computed_goal_is_printed_to_the_millimetre():
    assert _goal([3421.0734129871, -1e-12, 0.0]) == [3421.073, 0.0, 0.0]
    assert str(_goal([4.0, 5.0, 6.0])) == "[4.0, 5.0, 6.0]"  # scenario 1's line as before
    assert _goal(None) is None


@pytest.mark.fast
def test_the_summary_says_what_was_minimised():
    def result(objective, battery=None):
        return SimpleNamespace(problem=dict(battery=dict(objective=objective)),
                               battery=battery)
    assert _objective_lines(result("energy")) == []
    assert _objective_lines(SimpleNamespace(problem={}, battery=None)) == []
    assert _objective_lines(result("battery-charge", dict(charge_drawn_As=7.0912))) == [
        "minimised      the charge drawn from the pack (--minimize battery-charge), 7.1 A s; "
        "the energy above is that flight's, not the objective"]


def test_a_minimum_charge_solve_says_so(capsys):
    assert main(["solve", "--vehicle", "crazyflie21", "--goal", "1", "0.5", "1", "--tf", "4",
                 "--knots", "11", "--minimize", "battery-charge"]) == 0
    lines = capsys.readouterr().out.splitlines()
    said = [s for s in lines if s.startswith("minimised ")]
    drawn = [s for s in lines if s.startswith("battery ")][0]
    charge = said[0].split("battery-charge), ")[1].split(" A s")[0]
    assert len(said) == 1 and f"({charge} A s drawn)" in drawn


@pytest.mark.fast
def test_the_studios_added_obstacle_sits_on_the_centimetre():
    import numpy as np

    from drake_energy.apps.scenarios import scenario1
    from drake_energy.apps.studio.controls import Controls, with_press
    base = scenario1()
    path = np.array([[0.0, 1.23456789, 4.0], [0.0, 2.3456789, 5.0], [0.0, -0.0012, 6.0]])
    c = with_press(Controls.of(base, "phantom2"), "add", ["phantom2"], path=path)
    assert c.obstacles[-1].centre == (1.23, 2.35, 0.0)
    assert c.obstacles[-1].label() == "sphere at (1.23, 2.35, 0) r 0.5"


@pytest.mark.fast
def test_a_stopped_solve_says_it_verified_its_last_iterate_not_a_result(capsys):
    """--max-iter 3 printed "verification   PASSED" beside "limit reached ... before a
    verified result" and "success False"; a --time-limit stop blamed the machine's load.
    Now the verification line says what it checked, and the time stop names the user's
    limit."""
    assert main(["solve", "--knots", "21", "--max-iter", "3"]) == 1
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("verification"))
    assert line.startswith("verification   of the last iterate only (stopped before it "
                           "converged, not a result), its checks ")
    assert "PASSED" not in out and "success        False" in out
    assert main(["solve", "--knots", "21", "--time-limit", "1e-9"]) == 1
    captured = capsys.readouterr()
    assert ("stopped by time the time limit you set (--time-limit) ran out before the solve "
            "converged: your limit stopped it, not the problem") in captured.out
    assert "machine's load" not in captured.out
    assert "of the last iterate only" in captured.out and "PASSED" not in captured.out
    assert "your time limit (--time-limit) ran out" in captured.err
    assert main(["solve", "--knots", "21"]) == 0  # a solve no budget stopped: as before
    assert "verification   PASSED: re-simulated energy" in capsys.readouterr().out
