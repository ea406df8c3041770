"""Every number bounded, every file checked field by field, before the heavy parts load
(issue 30, Why 3, 4, 6): each case below once hung, ran on, ended in a traceback or wrote a
silently wrong file; now it is one line naming the input, exit 2."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from drake_energy.cli import main
from conftest import fresh_cli_codes, message_lines

pytestmark = pytest.mark.fast
ROOT = Path(__file__).resolve().parents[1]


def refused(argv, capsys) -> str:
    """The one line ``drake-energy argv`` is refused with (exit 2)."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(message_lines(err)) == 1, err
    return err


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """A small verified 3D plan, as a dict and its file."""
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(path)]) == 0
    return json.loads(path.read_text()), path


@pytest.mark.parametrize("args, message", [
    (["--goal-yaw", "1e300"], "--goal-yaw must be a finite yaw within +-4 pi rad (+-12.57"),
    (["--goal-yaw", "1e6"], "--goal-yaw must be a finite yaw within +-4 pi rad"),
    (["--start-yaw", "nan"], "--start-yaw must be a finite yaw within +-4 pi rad"),
    (["--via", "1e7", "0", "0"], "--via takes finite coordinates within +-1e+06 m"),
    (["--via", "nan", "0", "0"], "--via takes finite coordinates"),
    (["--goal", "inf", "0", "0"], "--goal takes finite coordinates"),
    (["--obstacle", "sphere", "2", "2.5", "nan", "1"],
     "a sphere's centre needs finite numbers, got 2 2.5 nan"),
    (["--end-tol", "-1"], "--end-tol must be a positive number of metres (at most 1e+06), "
                           "got -1"),
    (["--defect-tol", "nan"], "--defect-tol must be a positive number of metres"),
    (["--wind", "nan", "0", "0"], "--wind must be finite components [m/s]"),
    (["--max-iter", "0"], "--max-iter must be an integer from 1 to 1000000, got 0"),
    (["--time-limit", "inf"], "--time-limit must be a positive number of seconds, got inf"),
    (["--state-bound", "vx", "nan", "1"], "--state-bound vx nan 1: needs numbers LO < HI"),
    (["--clearance", "-1"], "--clearance must be a finite number in [0, 1e+06] m, got -1"),
])
def test_absurd_solve_numbers_are_refused_up_front(args, message, capsys):
    err = refused(["solve", *args], capsys)
    assert message in err, err
    assert "None" not in err and "[-inf, inf]" not in err, err


def test_a_waypoint_beyond_reach_is_refused_by_the_rest_to_rest_bound(capsys):
    """--via 1e6 0 0 iterated past 60 s; the goal's rest-to-rest bound now runs through the
    waypoints."""
    err = refused(["solve", "--via", "1e6", "0", "0"], capsys)
    assert "m from rest to rest through the waypoints" in err and "--tf is 20 s" in err, err


@pytest.mark.parametrize("args, message", [
    (["--start-offset", "1e6", "0", "0"], "--start-offset must be a finite initial error of "
                                          "at most 100 m"),
    (["--start-offset", "nan", "0", "0"], "--start-offset must be a finite initial error"),
    (["--end-tol", "-1"], "--end-tol must be a positive number of metres (at most 1e+06), "
                          "got -1"),
    (["--monte-carlo", "0", "--csv", "x.csv"], "--monte-carlo must be an integer from 1"),
    (["--gusts", "-1"], "gusts (--gusts) must be a standard deviation >= 0 [m/s]"),
    (["--mass-error", "1e9"], "--mass-error must be a positive number (at most 100)"),
    (["--replan-period", "nan", "--controller", "mpc"], "--replan-period must be a positive"),
    (["--seed", "-1"], "--seed must be an integer from 0 to 4294967295"),
])
def test_absurd_track_numbers_are_refused_before_the_flight(plan, args, message, capsys):
    err = refused(["track", str(plan[1]), *args], capsys)
    assert message in err, err


@pytest.mark.parametrize("home, message", [
    (["48.86", "2.29", "nan"], "--home ALT must be a finite altitude within +-100000 m"),
    (["91", "2.29", "35"], "--home needs a latitude in [-90, 90] and a longitude in [-180, "
                           "180] degrees, got 91 2.29"),
    (["48.86", "-181", "35"], "--home needs a latitude in [-90, 90] and a longitude"),
])
def test_a_home_off_the_earth_is_refused_and_no_nan_written(plan, tmp_path, home, message,
                                                            capsys):
    out = tmp_path / "m.plan"
    err = refused(["export", str(plan[1]), "--format", "plan", "--home", *home, "--out",
                   str(out)], capsys)
    assert message in err and not out.exists(), err


def test_track_baseline_of_a_planar_result_is_refused_before_flying(tmp_path, monkeypatch,
                                                                     capsys):
    planar = tmp_path / "c2.json"
    assert main(["solve", "--vehicle", "planar-morbidi2021", "--knots", "21", "--out",
                 str(planar)]) == 0
    capsys.readouterr()
    import drake_energy.flight.tracking as tracking

    def no_flight(*args, **kwargs):
        raise AssertionError("flew before refusing --baseline")

    monkeypatch.setattr(tracking, "track", no_flight)
    err = refused(["track", str(planar), "--baseline"], capsys)
    assert "--baseline is morbidi2016's 3D quadrotor controller" in err, err


def _mutated(plan, tmp_path, change) -> Path:
    d = json.loads(json.dumps(plan[0]))
    change(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    return path


def _set(key, value):
    def change(d):
        target = d
        *parts, last = key.split(".")
        for part in parts:
            target = target[part]
        target[last] = value
    return change


@pytest.mark.parametrize("key, value, message", [
    ("problem.kind", "garbage", "field 'problem.kind' must be one of fixed_time"),
    ("energy_J", -5.0, "field 'energy_J' must be an energy >= 0 [J]"),
    ("tf_s", -1.0, "field 'tf_s' must be a positive end time [s]"),
    ("tf_s", 99.0, "field 'tf_s' (99.0 s) is not the span of the knot times"),
    ("success", "yes", "field 'success' must be true or false"),
    ("iterations", -3, "field 'iterations' must be an integer >= 0 or null"),
    ("knots", 1.5, "field 'knots' must be an integer >= 2 or null"),
    ("solver_status", 7, "field 'solver_status' must be a string"),
    ("input_interpolation", "cubic", "field 'input_interpolation' must be first_order_hold"),
    ("problem.goal", [1, "a", 1], "field 'problem.goal' must be a list of 2 or 3 finite"),
    ("problem.goal_yaw", None, None),  # null is allowed (absent)
    ("problem.mass_kg", -1.3, "field 'problem.mass_kg' must be a positive finite number"),
    ("problem", [], "field 'problem' must be an object"),
    ("verification", "passed", "field 'verification' must be an object"),
])
@pytest.mark.parametrize("command", ["export", "replay", "track", "plot"])
def test_a_result_file_is_checked_field_by_field_by_every_command(plan, tmp_path, key, value,
                                                                   message, command, capsys):
    path = _mutated(plan, tmp_path, _set(key, value))
    if message is None:
        from drake_energy.outputs.results import Result
        Result.load(path)
        return
    argv = {"export": ["export", str(path), "--out", str(tmp_path / "x.csv")],
            "replay": ["replay", str(path), "--html", str(tmp_path / "x.html")],
            "track": ["track", str(path)], "plot": ["plot", str(path), "--out",
                                                    str(tmp_path)]}[command]
    err = refused(argv, capsys)
    assert message in err and str(path) in err, err


def test_a_renamed_vehicle_key_is_named_with_the_known_one(tmp_path, capsys):
    from drake_energy.vehicles.files import preset_path
    text = Path(preset_path("phantom2")).read_text()
    renamed = tmp_path / "v.toml"
    renamed.write_text(text.replace("\nK_V =", "\nKV ="))
    err = refused(["vehicles", "show", str(renamed)], capsys)
    assert "[motor] K_V is missing; is 'KV' it, renamed?" in err, err
    extra = tmp_path / "w.toml"
    extra.write_text(text.replace("\nw_max =", "\nmax_rotor_acel = 5.0\nw_max ="))
    err = refused(["solve", "--vehicle", str(extra)], capsys)
    assert "unknown key 'max_rotor_acel' in [limits]; did you mean 'max_rotor_accel'?" in err


def test_the_light_copies_of_the_registries_match_them():
    """The names the parser and the checks hold so as not to import the heavy modules."""
    from drake_energy.cli import checks, reproduce, solve
    from drake_energy.models.planar import STATE_NAMES as PLANAR
    from drake_energy.models.quadrotor3d import STATE_NAMES as QUAD
    from drake_energy.apps.reports import PAPERS
    from drake_energy.solvers import SOLVERS
    from drake_energy.transcription.options import MAX_KNOTS
    from drake_energy.vehicles.files import STATE_NAMES
    assert tuple(solve.SOLVER_HELP) == tuple(SOLVERS)
    assert checks.MAX_KNOTS == MAX_KNOTS
    assert set(reproduce.PAPERS) == set(PAPERS)
    assert STATE_NAMES == {"quadrotor3d": tuple(QUAD), "planar": tuple(PLANAR)}


# refusals that must not load pydrake, CasADi or matplotlib: run in a fresh interpreter
LIGHT = [
    ["--version"], ["--help"], ["solve", "--help"], ["track", "--help"],
    ["solve", "--knots", "0"], ["solve", "--goal-yaw", "1e300"], ["solve", "--via", "1e7", "0",
                                                                   "0"],
    ["solve", "--tf", "-1"], ["solve", "--scene", "/nonexistent.toml"],
    ["solve", "--obstacle", "sphere", "2", "2.5", "nan", "1"], ["solve", "--vehicle", "nope"],
    ["track", "/nonexistent.json"], ["export", "/nonexistent.json", "--out", "x.csv"],
    ["reproduce", "nopaper", "--out", "d"], ["baseline", "--goal-yaw", "inf"],
    ["sweep", "--param", "mass", "--values", "nan", "--out", "x.csv"],
    ["solve", "--knots", "x"],
]


def test_refusals_and_help_load_no_heavy_module(plan, tmp_path):
    """A bad --knots refusal (and --version, --help, a bad file) imports no pydrake: the
    checks run before the heavy parts (a refusal took 0.8-4.2 s for pydrake's import)."""
    cases = LIGHT + [["track", str(plan[1]), "--end-tol", "-1"],
                     ["export", str(plan[1]), "--format", "plan", "--home", "48.86", "2.29",
                      "nan", "--out", str(tmp_path / "m.plan")],
                     ["plot", str(_mutated(plan, tmp_path, _set("problem.kind", "x")))]]
    report = fresh_cli_codes(cases)
    assert report["heavy"] == [], report
    expected = [0, 0, 0, 0] + [2] * (len(cases) - 4)
    assert report["codes"] == expected, list(zip(cases, report["codes"]))


def test_python_m_drake_energy_is_the_command():
    """`python -m drake_energy` failed with "No module named drake_energy.__main__" (issue
    29, item 8); it is `drake-energy`."""
    out = subprocess.run([sys.executable, "-m", "drake_energy", "--version"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.startswith("drake-energy "), out.stderr
    out = subprocess.run([sys.executable, "-m", "drake_energy", "solve", "--knots", "0"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "knots (--knots) must be an integer" in out.stderr


def test_the_files_the_fuzz_tier_broke_are_refused_in_one_line(plan, tmp_path, capsys):
    """What the fuzz tier found: a scene whose [[box]] is not a table (TypeError), a
    vehicle whose finite numbers overflow its derived figures (OverflowError), a result
    with problem: null (AttributeError in export), a field holding a line break."""
    import tomllib

    from drake_energy.problems.scene_files import _from_toml
    from drake_energy.vehicles.files import preset_path, vehicle_from_dict
    from drake_energy.core.errors import InputError
    with pytest.raises(InputError, match="box must be tables"):
        _from_toml({"box": None}, "s.toml")
    with pytest.raises(InputError, match="box must be tables"):
        _from_toml({"box": [None]}, "s.toml")
    doc = tomllib.loads(Path(preset_path("q1")).read_text())
    doc["airframe"]["m"] = 1e150
    with pytest.raises(InputError, match=r"m = 1e\+150 \[kg\] is no physical magnitude"):
        vehicle_from_dict(doc, file="v.toml")
    doc["airframe"]["m"] = 1.3
    doc["energy"]["c5"] = 1e300  # (the coefficients are read as they are)
    with pytest.raises(InputError, match="its numbers give no finite vehicle"):
        vehicle_from_dict(doc, file="v.toml")
    path = _mutated(plan, tmp_path, _set("problem", None))
    assert main(["export", str(path), "--out", str(tmp_path / "x.csv")]) == 0
    capsys.readouterr()
    path = _mutated(plan, tmp_path, _set("schema_version", "1\n2"))
    err = refused(["export", str(path), "--out", str(tmp_path / "x.csv")], capsys)
    assert "field 'schema_version' must be a positive integer, got '1\\n2'" in err, err


# issue 40, Why 8: what a new user's trial of 144 bad inputs met (a traceback, a hang, a
# refusal text that allowed what then failed, a silent padding, a fit moved without a
# word, an ignored flag, "inf" said for 1e300, a wrong reason, the flags asked one run at
# a time); {plan}, {planar}, {cell}, {rpm} are files made by the test
DATA = ROOT / "tests" / "data"
CF_LOG = DATA / "bitcraze2021-cf2.1-stock-prop-trimmed.csv"
ISSUE40 = [
    (["endurance", "--drag", "nan", "0", "0"],
     "--drag must be a finite number in [0, 1000] 1/s, got nan"),
    (["endurance", "--reserve", "1e300"], "the reserve (--reserve) must be a percentage in "
                                          "[0, 100), got 1e+300"),
    (["solve", "--max-range", "--heading", "1e300"],
     "--heading must be a finite angle within +-360 deg, got 1e+300"),
    (["solve", "--knots", "2"], "knots (--knots) must be an integer from 5 to 2001, got 2 (the "
                                "end fixes 16 rows (hover: every state), which the 4 inputs"),
    (["solve", "--knots", "4"], "knots (--knots) must be an integer from 5 to 2001, got 4"),
    (["solve", "--inputs", "thrust-torque", "--free-time", "--knots", "3"],
     "must be an integer from 4 to 2001, got 3 (the end fixes 12 rows"),
    (["solve", "--vehicle", "planar-morbidi2021", "--hard-terminal", "--knots", "2"],
     "must be an integer from 3 to 2001, got 2 (the end fixes 5 rows (position, velocity, "
     "pitch rate)"),
    (["solve", "--max-knots", "2"], "--max-knots must be an integer from 5 to 2001, got 2"),
    (["solve", "--knots", "21", "--max-knots", "11"],
     "--max-knots (11) must be at least --knots (21)"),
    (["solve", "--wind", "1e300", "0", "0"],
     "--wind must be a wind of at most 150 m/s (beyond any measured on Earth), got 1e+300 0 0"),
    (["solve", "--goal", "1", "2"],
     "--goal takes 3 coordinates X Y Z [m] for vehicle 'phantom2', got 2: 1 2"),
    (["solve", "--vehicle", "planar-morbidi2021", "--start", "0", "0", "0"],
     "--start takes 2 coordinates X Z [m] for vehicle 'planar-morbidi2021', got 3"),
    (["solve", "--via", "1", "2"], "--via takes 3 coordinates X Y Z [m] for vehicle 'phantom2'"),
    (["track", "{plan}", "--start-offset", "1", "2"],
     "--start-offset takes DX DY DZ [m] for this 3D flight, got 2 numbers: 1 2"),
    (["track", "{planar}", "--start-offset", "1", "2", "3"],
     "--start-offset takes DX DZ [m] for this 2D flight, got 3 numbers"),
    (["track", "{plan}", "--wind", "1e300", "0", "0"], "--wind must be a wind of at most 150"),
    (["baseline", "--start-offset", "1"], "--start-offset takes DX DY DZ [m] for this 3D "
                                          "flight, got 1 number: 1"),
    (["baseline", "--gusts", "1e300"], "--gusts must be a finite standard deviation in [0, 50]"),
    (["identify", "{cell}", "--base", "crazyflie21", "--out", "{tmp}/v.toml"],
     "line 40, column 'weight[g]': '1e300' is no measurement"),
    (["identify", "{rpm}", "--base", "crazyflie21", "--out", "{tmp}/v.toml"],
     "line 300: 'rpm3' is -15000, a negative speed"),
    (["identify", str(CF_LOG), "--mass", "0.03", "--out", "{tmp}/v.toml"],
     "the vehicle needs --arm, --inertia, --kappa-tau (no torque measured), --rotor-inertia "
     "and --c7: give them, or --base VEHICLE"),
]


@pytest.fixture(scope="module")
def issue40_files(plan, tmp_path_factory):
    """The files the table's commands name: a 3D and a planar plan, two corrupt logs."""
    tmp = tmp_path_factory.mktemp("issue40")
    planar = tmp / "planar.json"
    assert main(["solve", "--vehicle", "planar-morbidi2021", "--knots", "11", "--out",
                 str(planar)]) == 0
    lines = CF_LOG.read_text().splitlines()
    head = lines[0].split(",")
    logs = {}
    for name, line, column, value in (("cell", 40, "weight[g]", "1e300"),
                                      ("rpm", 300, "rpm3", "-15000")):
        edited = list(lines)
        cells = edited[line - 1].split(",")
        cells[head.index(column)] = value
        edited[line - 1] = ",".join(cells)
        logs[name] = tmp / f"{name}.csv"
        logs[name].write_text("\n".join(edited) + "\n")
    return dict(plan=str(plan[1]), planar=str(planar), tmp=str(tmp),
                **{k: str(v) for k, v in logs.items()})


def _filled(argv, files) -> list:
    return [a.format(**files) for a in argv]


@pytest.mark.parametrize("argv, message", ISSUE40, ids=[" ".join(a[:3]) for a, _ in ISSUE40])
def test_the_new_users_bad_inputs_are_refused_in_one_line(issue40_files, argv, message,
                                                          capsys):
    err = refused(_filled(argv, issue40_files), capsys)
    assert message in err, err
    assert " inf " not in err and "Traceback" not in err, err


def test_the_new_users_bad_inputs_load_no_heavy_module(issue40_files):
    """Every refusal of the table in a fresh interpreter: exit 2 and neither pydrake,
    CasADi, matplotlib nor scipy loaded (each runs in its command's check())."""
    cases = [_filled(argv, issue40_files) for argv, _ in ISSUE40]
    report = fresh_cli_codes(cases)
    assert report["heavy"] == [] and report["codes"] == [2] * len(cases), report


@pytest.mark.parametrize("argv", [
    ["--knots", "5"],  # scenario 1 from the least knot count: refined to 23, verified
    ["--vehicle", "planar-morbidi2021", "--hard-terminal", "--knots", "3"],
    ["--vehicle", "planar-morbidi2021", "--knots", "2"],
])
def test_the_least_knot_count_the_refusal_names_solves(argv, capsys):
    assert main(["solve", *argv]) == 0
    assert "success        True" in capsys.readouterr().out


@pytest.mark.fast
def test_a_model_error_below_a_half_is_flown_with_a_warning_that_it_is_a_factor(capsys):
    """--mass-error 0.03 (meant as +3 %) flies 3 % of the planned mass: one warning line
    saying the flag is a factor; 1.1 (+10 %) and 0.5 say nothing."""
    from drake_energy.cli.checks import _factor_warning
    _factor_warning("mass", 0.03)
    err = capsys.readouterr().err
    assert err.strip() == ("warning: --mass-error is a factor of the planned mass "
                           "(1.1 = +10 %): 0.03 flies 3 % of it")
    for ok in (1.1, 0.5, None):
        _factor_warning("thrust", ok)
    assert capsys.readouterr().err == ""


@pytest.mark.fast
def test_a_compile_that_fell_back_is_said_in_the_summary(monkeypatch):
    """--compile / --replan-compile whose blocks stayed in CasADi's virtual machine: one
    note naming the flag and why; none when they compiled or nobody asked."""
    from drake_energy.cli.common import compile_note
    from drake_energy.solvers import compiled
    monkeypatch.setattr(compiled, "_FALLBACK", ["not compiled (OSError: no C compiler 'x')"])
    note = compile_note("--compile", True)
    assert note.startswith("note           --compile: the blocks stayed in CasADi's")
    assert "no C compiler 'x'" in note
    assert compile_note("--compile", False) is None
    monkeypatch.setattr(compiled, "_FALLBACK", [None])
    assert compile_note("--replan-compile", True) is None
