"""Impossible or absurd inputs are refused at once, in one line, with the number the user
needs (issue 19): exit 2, no traceback, no solver run to its limit."""

from pathlib import Path

import pytest

from drake_energy.cli import main
from conftest import message_lines

pytestmark = pytest.mark.fast


@pytest.mark.parametrize("args, message", [
    (["--free-time", "--tf-max", "1"], "needs more than 1.24 s: 8.77 m from rest to rest"),
    (["--goal", "1e6", "0", "0", "--free-time"], "needs more than 419.48 s"),
    (["--energy-budget", "1e5", "--tf-max", "20", "--max-rotor-accel", "1000"],
     "cannot be spent within --tf-max 20 s: at most"),
    # the Phantom 2 file's [battery]: 11.1 V x 18720 A s
    (["--energy-budget", "1e9", "--max-rotor-accel", "1000"],
     "the energy budget 1e+09 J is more than the battery of 'phantom2' holds: 207792 J "
     "(11.1 V x 18720 A s)"),
    (["--tf", "200"], "J (its least energy in 200.00 s), more than the battery of 'phantom2' "
                         "holds: 207792 J"),
    (["--tf", "1e9"], "longer than an hour"),
    (["--free-time", "--tf-max", "1e5"], "tf_max (--tf-max) 100000 s is longer than an hour"),
    (["--knots", "100000"], "knots (--knots) must be an integer from 5 to 2001"),
    (["--mass", "100"], "cannot hover: thrust/weight 0.02"),
    (["--mass", "1e308"], "cannot hover: thrust/weight 0.00"),
    (["--goal", "4", "5", "6", "--goal-yaw", "0.7853981634", "--energy-budget", "22000",
      "--eta", "1", "--knots", "61"], "--energy-budget needs --max-rotor-accel (e.g. 1000 "
                                      "rad/s^2, ganchaudhuri's for the Phantom 2's motor) or a "
                                      "positive --effort-weight: without either"),
])
def test_absurd_solves_are_refused_in_one_line(args, message, capsys):
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert len(message_lines(err)) == 1


def test_wind_without_drag_uses_the_reference_drag_and_says_so(tmp_path, capsys):
    # Before, --wind alone planned in still air (the wind acts through the drag).
    import json
    out = tmp_path / "w.json"
    code = main(["solve", "--goal", "2", "0", "1", "--tf", "4", "--knots", "11", "--wind", "3",
                 "0", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert "uses the vehicle's reference drag 0.3 0.3 0.3 1/s" in err
    assert code == 0, err
    problem = json.loads(out.read_text())["problem"]
    assert problem["drag"] == [0.3, 0.3, 0.3] and problem["wind"] == [3.0, 0.0, 0.0]
    assert main(["solve", "--vehicle", "q1", "--goal", "2", "0", "1", "--tf", "4", "--wind",
                 "3", "0", "0"]) == 2
    assert "--wind acts through drag: give --drag" in capsys.readouterr().err


def test_an_unwritable_out_is_refused_before_the_solve_and_a_failed_write_kept(
        tmp_path, capsys, monkeypatch):
    # /sys passes os.access for root; the path is now tried for real before any solve.
    assert main(["solve", "--out", "/sys/drake_energy_x.json"]) == 2
    assert "cannot write --out /sys/drake_energy_x.json" in capsys.readouterr().err
    # a write that fails after the solve (disk full) keeps the result in a temporary file
    from drake_energy.outputs.results import Result
    save, calls = Result.save, []

    def flaky(self, path):
        calls.append(path)
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        save(self, path)
    monkeypatch.setattr(Result, "save", flaky)
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(tmp_path / "r.json")]) == 0
    err = capsys.readouterr().err
    assert "No space left on device" in err and "the result is saved in" in err
    try:
        assert Result.load(calls[1]).success
    finally:
        Path(calls[1]).unlink(missing_ok=True)  # the package's temporary file, not tmp_path


def test_a_wind_no_flight_can_hold_against_is_refused(tmp_path, capsys):
    assert main(["solve", "--wind", "100", "0", "0", "--drag", "0.3", "0.3", "0.3"]) == 2
    assert "full thrust holds against at most 8.42 m/s^2" in capsys.readouterr().err
    plan = tmp_path / "p.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(plan)]) == 0
    capsys.readouterr()
    for args in (["--wind", "100", "0", "0"], ["--gusts", "40"]):
        assert main(["track", str(plan), *args]) == 2
        err = capsys.readouterr().err
        assert "no flight can hold its path" in err and len(message_lines(err)) == 1


def test_a_goal_out_of_reach_in_its_time_is_said_so(capsys):
    # The terminal-penalty optimum ends 5.24 m short: not "the verification disagrees".
    assert main(["solve", "--vehicle", "planar-morbidi2021", "--start", "1.603", "9.27",
                 "--goal", "2.354", "0.641", "--tf", "1.148", "--knots", "41"]) == 1
    err = capsys.readouterr().err
    assert "the goal is out of reach in T = 1.148 s: the best flight (terminal penalty) ends"\
        in err and "m short of it" in err and "--free-time" in err, err


def test_the_heartbeat_names_the_running_stage_when_nothing_else_was_said(capfd):
    import time

    from drake_energy.core import progress
    progress.enable(every=0.3)
    try:
        err = ""
        with progress.stage("outer"), progress.stage("verifying"):
            for _ in range(300):  # until it is said (at any load; 30 s: a hang)
                time.sleep(0.1)
                err += capfd.readouterr().err
                if "verifying" in err:
                    break
        assert "  outer > verifying: " in err  # after 0.3 s of silence, with the context
        progress.enable(every=30.0)
        progress._STATE["last"] -= 100.0  # silent for long: the heartbeat would speak now ...
        progress.said()  # ... but something was just said
        with progress.stage("quiet"):
            time.sleep(0.5)  # 2.5 heartbeat ticks
        assert "quiet" not in capfd.readouterr().err
    finally:
        progress.enable(every=2.0)


def test_a_flown_vehicle_that_cannot_hover_is_refused_before_the_flight(tmp_path, capsys):
    plan = tmp_path / "p.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(plan)]) == 0
    capsys.readouterr()
    assert main(["track", str(plan), "--mass-error", "100"]) == 2
    assert "the flown vehicle cannot hover: thrust/weight 0.01" in capsys.readouterr().err


def test_a_wrong_type_from_python_is_a_type_error_naming_the_value():
    """A Python caller's string or bool is a TypeError (and still an InputError, exit 2 in
    the CLI), its value shown with repr; before: InputError "got 101" for knots='101'."""
    from drake_energy import SolveOptions
    from drake_energy.core.errors import InputError
    from drake_energy.problems import FixedTime
    for make, text in ((lambda: SolveOptions(knots="101"), "got '101' (str)"),
                       (lambda: SolveOptions(knots=True), "got True (bool)"),
                       (lambda: FixedTime("20"), "tf (--tf) must be a number, got '20'")):
        with pytest.raises(TypeError, match=text.replace("(", r"\(").replace(")", r"\)")) as e:
            make()
        assert isinstance(e.value, InputError)


def test_the_battery_study_is_refused_on_a_pack_that_cannot_drive_the_motors(
        monkeypatch, capsys):
    """``solve --battery`` models the pack, so the rule of ``--reserve``, ``--max-range`` and
    ``endurance`` holds (issue 40: it flew the Phantom 2's 3S pack, whose 12.59 V is below
    the 14.11 V its motors need in hover, and said "verification PASSED"); the refusal
    names a file that has the pack, and that file is found from a checkout's root."""
    root = Path(__file__).resolve().parents[1]
    monkeypatch.chdir(root)
    for argv in (["solve", "--battery"], ["endurance", "--vehicle", "phantom2"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(message_lines(err)) == 1 and "Traceback" not in err, err
        assert "motors need 14.11 V in hover" in err and "at least 4 cells" in err, err
        assert "--vehicle docs/examples/phantom2-4s.toml" in err, err
    assert main(["endurance", "--vehicle", "docs/examples/phantom2-4s.toml"]) == 0
    capsys.readouterr()


def test_the_pack_refusal_of_another_vehicle_says_how_to_get_the_cells(tmp_path):
    from drake_energy.core.errors import InputError
    from drake_energy.performance.endurance import check_pack_hovers
    from drake_energy.vehicles.files import load_vehicle
    src = (Path(__file__).resolve().parents[1] / "drake_energy" / "vehicles" / "phantom2.toml")
    mine = tmp_path / "mine.toml"
    mine.write_text(src.read_text().replace('name = "phantom2"', 'name = "mine"', 1))
    with pytest.raises(InputError, match=r"copy the vehicle file and set \[battery\] cells = 4"):
        check_pack_hovers(load_vehicle(mine))


@pytest.mark.parametrize("args, message", [
    (["--tf-min", "5"], "--tf-min is for --free-time, --min-time or --energy-budget: it does "
                        "not apply to a fixed end time"),
    (["--tf", "10", "--tf-max", "30"], "--tf-max is for --free-time, --min-time or "
                                       "--energy-budget"),
    (["--max-range", "--tf-max", "100"], "--tf-max is for --free-time, --min-time or "
                                         "--energy-budget: it does not apply to --max-range"),
    (["--free-time", "--eta", "2"], "--eta is for --energy-budget: it does not apply to "
                                    "--free-time"),
    (["--min-time", "--effort-weight", "1"], "--effort-weight is for --energy-budget"),
    (["--vehicle", "planar-morbidi2021", "--tf-min", "1"], "--tf-min is for --free-time"),
    (["--heading", "0"], "--heading is for --max-range"),  # 0, the default, typed
])
def test_a_time_flag_the_time_mode_does_not_use_is_refused(args, message, capsys):
    """issue 40: ``solve --tf-min 5`` without ``--free-time`` was ignored (exit 0), where
    ``--heading`` without ``--max-range`` was refused; now every time-mode flag alike."""
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(message_lines(err)) == 1, err


def test_the_budget_refusal_names_only_flags_the_user_can_type(capsys):
    """issue 40: it said "an energy budget with --effort-weight 0", a flag never typed."""
    assert main(["solve", "--energy-budget", "22000"]) == 2
    err = capsys.readouterr().err
    assert "--effort-weight 0" not in err and "--energy-budget needs --max-rotor-accel" in err


def test_a_waypoint_out_of_reach_by_its_time_is_refused_naming_the_least_time(capsys):
    """issue 40: ``--via 100 100 100 --via-time 1`` ran 77 s to kInfeasibleConstraints.
    From rest the speed grows at most at A (full thrust / m + g), so 173 m need
    sqrt(2 d / A) s whatever the waypoint's velocity."""
    import math

    from drake_energy.problems import FixedTime, Problem
    from drake_energy.problems.problem import Waypoint
    from drake_energy.pipeline.feasibility import check_time_bounds, speed_growth_bound
    from drake_energy.pipeline.feasibility import waypoint_time_bounds as bounds
    from drake_energy.vehicles.files import phantom2
    from drake_energy.core.errors import InputError
    assert main(["solve", "--via", "100", "100", "100", "--via-time", "1"]) == 2
    err = capsys.readouterr().err
    assert len(message_lines(err)) == 1, err
    assert ("waypoint 1 (100 100 100) cannot be reached by its --via-time 1 s: it needs at "
            "least 3.90 s, 173 m from the start (at rest)") in err, err
    # the bound is thrust plus gravity, said so (a thrust/weight of 1.32 is 12.9 m/s^2 of
    # thrust: "the 22.7 m/s^2 the rotors' full thrust can give" misled)
    assert ("growing at most at 22.7 m/s^2 (a bound: the rotors' full thrust over the mass, "
            "12.9 m/s^2, plus gravity's 9.81)") in err, err
    v = phantom2()
    A = 4 * v.kappa_b * v.w_max**2 / v.m + v.g
    d = math.sqrt(3) * 100

    def problem(*via, wind=(0.0, 0.0, 0.0)):
        return Problem(vehicle=v.in_air(drag=(0.3, 0.3, 0.3), wind=wind), goal=(4, 5, 6),
                       time=FixedTime(40.0), via=via)

    def waypoint_time_bounds(p):
        return bounds(p.start, p.via, speed_growth_bound(p.vehicle))
    # the bound is the formula's, and a time just above it is not refused
    (_, _, least, length, a, _), = waypoint_time_bounds(problem(Waypoint((100, 100, 100), 5)))
    assert least == pytest.approx(math.sqrt(2 * d / A), rel=1e-12) and a == A
    check_time_bounds(problem(Waypoint((100, 100, 100), least * 1.001)))
    # the second waypoint: the untimed one between counts its leg; from a timed pass at
    # t_j the speed may already be A t_j; from a stop it starts again from rest
    mid, far = Waypoint((100, 0, 0)), Waypoint((100, 100, 0), 12.0)
    first = Waypoint((50, 0, 0), 5.0)
    rows = waypoint_time_bounds(problem(first, mid, far))
    assert rows[1][2] == pytest.approx(math.sqrt(25 + 2 * 150 / A), rel=1e-12)
    rows = waypoint_time_bounds(problem(Waypoint((50, 0, 0), 5.0, True), mid, far))
    assert rows[1][2] == pytest.approx(5 + math.sqrt(2 * 150 / A), rel=1e-12)
    with pytest.raises(InputError, match=r"waypoint 3 \(100 100 0\) .* from waypoint 1 at 5 s "
                                         r"\(at rest\)"):
        check_time_bounds(problem(Waypoint((50, 0, 0), 5.0, True), mid,
                                  Waypoint((100, 100, 0), 6.0)))
    # a wind pushes through the drag: the bound allows for it (smaller least time)
    windy = waypoint_time_bounds(problem(Waypoint((100, 100, 100), 5), wind=(10, 0, 0)))
    assert windy[0][4] == pytest.approx(A + 0.3 * 10) and windy[0][2] < least
