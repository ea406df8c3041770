"""The bad-input catalogue, ``benchmarks/bad_inputs.py`` (issue 40, Why 8: a new user's
trial of 144 bad inputs; the table holds every case it named and more, across every
command): a slice in process in the default suite, with the line each must say (the cases
the catalogue found unclean, and a few of each kind of file), and the whole table, each in
a fresh interpreter as a user runs it, in the slow tier.  The item-8 cases themselves are
``test_bounds.py``'s ISSUE40 table; the benchmark prints the wall times."""

import importlib
import sys
from pathlib import Path

import pytest

from drake_energy.cli import main
from conftest import fresh_cli_codes, message_lines

ROOT = Path(__file__).resolve().parents[1]


def _catalogue():
    """benchmarks/bad_inputs.py, imported as the script it is (from its folder)."""
    folder = str(ROOT / "benchmarks")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return importlib.import_module("bad_inputs")


CATALOGUE = _catalogue()
BY_LINE = {c.line: c for c in CATALOGUE.CASES}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return CATALOGUE.make_files(tmp_path_factory.mktemp("bad_inputs"))


def clean(case, code, err) -> None:
    """The catalogue's rule, with the suite's own count of message lines."""
    assert code in case.codes, (case.line, code, err)
    assert "Traceback" not in err and len(message_lines(err)) == 1, (case.line, err)


@pytest.mark.fast
def test_the_catalogue_holds_the_trials_cases_and_every_command():
    from drake_energy.cli.app import BY_NAME
    lines = [c.line for c in CATALOGUE.CASES]
    assert len(lines) >= 144 and len(set(lines)) == len(lines)
    for named in ("endurance --drag nan 0 0", "solve --max-range --heading 1e300",
                  "solve --knots 2", "solve --knots 3", "track {plan} --start-offset 1 2",
                  "identify {cell_1e300}", "solve --max-knots 2", "solve --wind 1e300 0 0",
                  "identify {rpm_negative}", "identify {cf_log} --mass 0.03"):
        assert any(line.startswith(named) for line in lines), named
    commands = {line.split()[0] for line in lines if line and not line.startswith("-")}
    assert set(BY_NAME) <= commands, set(BY_NAME) - commands


# (the catalogue's line, what the refusal must say): first the cases the catalogue found
# accepted (a flag without effect, exit 0), run to a failure (exit 1) or refused for a
# wrong reason ("does not exist" for a folder); then a few of each kind of bad file
SLICE = [
    ("solve --via 100 100 100 --via-time 1",
     "waypoint 1 (100 100 100) cannot be reached by its --via-time 1 s: it needs at least "
     "3.90 s"),
    ("solve --energy-budget 22000", "--energy-budget needs --max-rotor-accel"),
    ("solve --tf-min 5", "--tf-min is for --free-time, --min-time or --energy-budget"),
    ("solve --max-range --tf-max 100", "it does not apply to --max-range"),
    ("solve --battery", "a pack of at least 4 cells, or a motor of higher K_V, is needed: "
                        "--vehicle docs/examples/phantom2-4s.toml"),
    ("solve --workers 0", "--workers must be an integer from 1 to 1024, got 0"),
    ("solve --terminal-weight 1000", "--terminal-weight are for the planar vehicle"),
    ("solve --vehicle planar-morbidi2021 --hard-terminal --terminal-weight 1000",
     "--terminal-weight weighs the terminal penalty, which --hard-terminal replaces"),
    ("track {plan} --mass-spread 0.1", "--mass-spread is for --monte-carlo N"),
    ("track {plan} --thrust-spread 0.1", "--thrust-spread is for --monte-carlo N"),
    ("track {plan} --csv {d}/mc.csv", "--csv is for --monte-carlo N"),
    ("track {plan} --workers 2", "--workers is for --monte-carlo N"),
    ("sweep --goal 1 1 1 --param mass --values 1 --knots 2 --out {d}/s.csv",
     "--knots must be an integer from 5 to 2001, got 2 (the end fixes 16 rows"),
    ("track {d}", "result file {d} is a folder, not a file"),
    ("replay {d}", "result file {d} is a folder, not a file"),
    ("solve --scene {d}", "scene file {d} is a folder, not a file"),
    ("solve --vehicle {d}", "vehicle file {d} is a folder, not a file"),
    ("predict {d}", "flight log {d} is a folder, not a file"),
    ("solve --vehicle {toml_motor_not_table}", "[motor] must be a table"),
    ("solve --scene {scene_negative_radius}", "radius must be a finite number > 0 [m], got -1"),
    ("track {truncated_json}", "truncated_json.json is not valid JSON"),
    ("export {nan_energy_json} --out {d}/x.csv", "field 'energy_J' must be a finite number"),
    ("identify {cf_no_current} --base crazyflie21 --out {d}/v.toml",
     "no power: neither 'p[W]' nor voltage and current"),
    ("identify {cf_log} {rcb_log} --base crazyflie21 --out {d}/v.toml",
     "files from different set-ups mixed"),
    ("predict {m100_no_position}", "missing column(s) position_x, position_y, position_z"),
    ("endurance --vehicle {toml_no_forward_flight} --power-model forward-flight",
     "has no forward-flight parameters"),
    ("solve --out {plan}/x.json", "is a file, not a folder"),
    ("track {plan} --gust-bandwidth 0",
     "the gust bandwidth (--gust-bandwidth) must be a positive number of Hz, got 0.0"),
    ("track {plan} --drag -1 0 0", "drag coefficients (--drag) must be >= 0 [1/s], got -1 0 0"),
    ("track {plan} --mass-error 0",
     "the mass error factor (--mass-error) must be a positive number, got 0.0"),
]


@pytest.mark.fast
@pytest.mark.parametrize("line, message", SLICE, ids=[line for line, _ in SLICE])
def test_a_slice_of_the_catalogue_is_refused_in_one_line(files, line, message, capsys):
    case = BY_LINE[line]
    try:
        code = main(case.argv(files))
    except SystemExit as e:  # the parser's refusals
        code = e.code
    err = capsys.readouterr().err
    clean(case, code, err)
    assert message.format(**files) in err, err


# refused before pydrake loads (they took 2.4-4 s at load 9, the others about 1 s): the
# studio's (it had no check()), track's re-plan and tube numbers (said by modules that import
# it), solve's flags that do not apply to the flight asked (said in build_problem), and the
# unwritable outputs, --routes and --via-time's count (said in the commands' run)
LIGHT = ["solve --heading 90", "solve --tf-min 5", "solve --free-time --eta 2",
         "solve --hard-terminal", "solve --terminal-weight 1000",
         "solve --max-range --vehicle planar-morbidi2021",
         "solve --vehicle planar-morbidi2021 --hard-terminal --terminal-weight 1000",
         "solve --routes 0", "solve --via-time 5", "solve --out {plan}/x.json",
         "solve --out /proc/forbidden/x.json", "track {plan} --out /proc/forbidden/x.json",
         "track {plan} --figure {d}", "plot {plan} --out {plan}",
         "studio --knots 2", "studio --port 70000", "studio --vehicle nope",
         "studio {truncated_json}", "studio --scene {scene_syntax}", "studio --save-dir {plan}",
         "track {plan} --controller mpc --replan-latency nan",
         "track {plan} --controller mpc --replan-iteration-cost -1",
         "track {plan} --controller mpc --replan-margin nan",
         "track {plan} --controller mpc --replan-rti 0", "track {plan} --tube nan",
         "track {plan} --estimate-wind", "track {plan} --replan-period 0.5",
         "track {plan} --mass-spread 0.1"]


@pytest.mark.fast
def test_the_refusals_said_late_load_no_heavy_module_now(files):
    cases = [BY_LINE[line].argv(files) for line in LIGHT]
    report = fresh_cli_codes(cases)
    assert report["heavy"] == [] and report["codes"] == [2] * len(cases), report


@pytest.mark.slow
def test_the_whole_catalogue_is_clean_in_fresh_interpreters(files, tmp_path):
    """Every case as a user runs it (``python3 -m drake_energy.cli``); the benchmark's
    60 s bound is a hang guard only (a run it stops is unclean), no time is asserted."""
    unclean = []
    for case in CATALOGUE.CASES:
        r = CATALOGUE.run_case(case, files, tmp_path, timeout=60.0)
        try:
            assert r["code"] is not None, (case.line, "still running after 60 s")
            clean(case, r["code"], r["err"])
        except AssertionError as e:
            unclean.append(str(e))
    assert not unclean, "\n".join(unclean)
