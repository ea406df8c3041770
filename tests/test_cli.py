import json
import re
import subprocess
import sys

import numpy as np
import pytest

from drake_energy.cli import main
from conftest import message_lines


def _run(*args):
    return subprocess.run([sys.executable, "-m", "drake_energy.cli", *args],
                          capture_output=True, text=True, timeout=600)


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--vehicle", "falcon"],
     "unknown vehicle 'falcon'; presets: phantom2, q1, q2, planar-morbidi2021, crazyflie21, "
     "m100 (or give the path of a vehicle .toml file)"),
    (["--tf", "-3"], "end time tf (--tf) must be a positive finite number"),
    (["--tf", "0"], "end time tf (--tf) must be a positive finite number"),
    (["--free-time", "--tf-min", "9", "--tf-max", "3"], "tf_min (--tf-min, 9.0 s) is larger"),
    (["--knots", "1"], "knots (--knots) must be an integer from 5 to 2001"),
    (["--energy-budget", "-5"], "the energy budget (--energy-budget) must be a positive"),
    (["--mass", "0"], "mass must be a positive"),
    (["--goal", "1", "2", "30", "--state-bound", "z", "0", "10"],
     "goal state is outside the state bounds of phantom2: z = 30"),
    (["--vehicle", "q1", "--goal", "-5", "3", "2", "--free-time"],
     "goal state is outside the state bounds of q1: x = -5 not in [0, 60]"),
    (["--state-bound", "altitude", "0", "1"], "unknown state 'altitude'"),
    (["--free-time", "--method", "transcription"], "supports a fixed end time"),
])
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert len(message_lines(err)) == 1 and "Traceback" not in err


def test_solve_writes_the_schema(tmp_path):
    out = tmp_path / "s.json"
    proc = _run("solve", "--goal", "1", "1", "2", "--tf", "6", "--knots", "21", "--out",
                str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "verification   PASSED" in proc.stdout
    d = json.loads(out.read_text())
    assert d["state_names"][:16] == ("x vx y vy z vz phi phi_dot theta theta_dot psi psi_dot "
                                     "w1 w2 w3 w4").split()
    assert len(d["x"]) == len(d["t"]) == len(d["u"]) == 21
    assert d["input_interpolation"] == "first_order_hold"
    assert d["success"] is True and d["solver"] == "ipopt"
    assert d["tf_s"] == pytest.approx(6.0)
    assert d["verification"]["passed"] is True


@pytest.mark.fast
def test_infeasible_budget_is_refused_with_the_least_energy(tmp_path):
    out = tmp_path / "f.json"
    # Hovering alone needs ~1.3 kW; 500 J cannot carry the vehicle 5 m in any time >= 0.5 s.
    # The least energy of the flight (free end time) is computed first and named.
    # (--max-rotor-accel: without it and without an effort weight no fastest flight exists)
    proc = _run("solve", "--goal", "0", "0", "5", "--energy-budget", "500", "--knots", "21",
                "--max-rotor-accel", "1000", "--out", str(out))
    assert proc.returncode == 2
    needed = re.search(r"needs at least (\d+) J .*the energy budget is 500 J", proc.stderr)
    assert needed and 2000 < int(needed.group(1)) < 5000, proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_mesh_study_prints_the_energy_per_mesh(capsys):
    assert main(["solve", "--goal", "1", "1", "2", "--tf", "6", "--knots", "21",
                 "--mesh-study"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.split()[:1] in (["11"], ["21"],
                                                                               ["41"])]
    assert [r[0] for r in rows] == ["11", "21", "41"]
    energies = [float(r[1]) for r in rows]
    assert abs(energies[2] - energies[1]) < abs(energies[1] - energies[0])


def test_plot_writes_figures_and_names_a_missing_file(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["solve", "--goal", "1", "1", "2", "--tf", "6", "--knots", "21", "--out",
                 str(out)]) == 0
    assert main(["plot", str(out), "--out", str(tmp_path / "figs")]) == 0
    for name in ("r_states.png", "r_path.png"):
        assert (tmp_path / "figs" / name).stat().st_size > 20_000
    assert main(["plot", str(tmp_path / "missing.json")]) == 2
    assert "missing.json does not exist" in capsys.readouterr().err
    # --out is a folder: "--out loop.png" made a folder loop.png of r_states.png and
    # r_path.png without a word; an image-file name is refused, naming what plot writes
    for image in ("loop.png", "fig.PDF", "a/b.svg", "c.jpg"):
        capsys.readouterr()
        assert main(["plot", str(out), "--out", str(tmp_path / image)]) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and f"--out is a folder, not an image file: got {tmp_path / image}"\
            in err
        assert "writes 2 figures into it (r_states.png, r_path.png)" in err
        assert not (tmp_path / image).exists()
    (tmp_path / "old.png").mkdir()  # a folder that happens to end in .png is a folder
    assert main(["plot", str(out), "--out", str(tmp_path / "old.png")]) == 0
    assert sorted(p.name for p in (tmp_path / "old.png").iterdir()) == ["r_path.png",
                                                                       "r_states.png"]
    # the benchmark's X.result.json (beside its X.json) gives X_states.png, as plot's help says
    flip = tmp_path / "flip.result.json"
    flip.write_text(out.read_text())
    capsys.readouterr()
    assert main(["plot", str(flip), "--out", str(tmp_path / "f.png")]) == 2
    assert "(flip_states.png, flip_path.png)" in capsys.readouterr().err


@pytest.mark.fast
def test_figures_are_named_after_the_result_without_json_and_result():
    from drake_energy.cli.plot import figure_stem
    assert figure_stem("bench/flip.result.json") == "flip"
    assert figure_stem("r.json") == "r" and figure_stem("a.b/s3h.json") == "s3h"
    assert figure_stem("x.results.json") == "x.results" and figure_stem(".result.json") == (
        ".result")


def test_a_files_command_leaves_no_variable_for_later_child_processes(tmp_path, monkeypatch):
    """A files command called in-process (plot) set MPLBACKEND=Agg for the whole test
    process, which the notebooks' kernels started later inherited (issue 40, Why 3): the
    environment is as it was once the command returns."""
    import os
    out = tmp_path / "r.json"
    assert main(["solve", "--goal", "1", "0", "1", "--tf", "3", "--knots", "11", "--out",
                 str(out)]) == 0
    for before in (None, "svg"):
        if before is None:
            monkeypatch.delenv("MPLBACKEND", raising=False)
        else:
            monkeypatch.setenv("MPLBACKEND", before)
        environ = dict(os.environ)
        assert main(["plot", str(out), "--out", str(tmp_path / "figs")]) == 0
        assert (tmp_path / "figs" / "r_path.png").stat().st_size > 20_000
        assert dict(os.environ) == environ
        child = subprocess.run([sys.executable, "-c", "import os; print(os.environ.get("
                                "'MPLBACKEND'))"], capture_output=True, text=True, timeout=300)
        assert child.stdout.strip() == str(before)


def test_reproduce_writes_a_report_with_paper_and_ours(tmp_path, capsys):
    assert main(["reproduce", "morbidi2016", "--quick", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    assert "| scenario 1 [4,5,6] | 26.2372 kJ | 26237." in report
    assert report.count("passed (e*i energy") == 2
    assert (tmp_path / "paths.png").stat().st_size > 20_000
    assert (tmp_path / "xz.png").stat().st_size > 10_000
    assert "## Closed-loop baseline" in report and "vs the optimum" in report
    assert main(["reproduce", "morbidi2099", "--out", str(tmp_path)]) == 2
    assert "unknown paper 'morbidi2099'; known: morbidi2016, ganchaudhuri, morbidi2021" in \
        capsys.readouterr().err


def test_reproduce_morbidi2021_quick(tmp_path):
    assert main(["reproduce", "morbidi2021", "--quick", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    # Cases 1 and 4 at T_min, direct and indirect, each verified, next to Table II.
    assert "| Case 1: A -> B | t_min | 2.2000 s, 485.5764 J | 2.2000 s, 485.1" in report
    assert "| Case 4: B -> A | t_min | 3.2000 s, 518.2877 J | 3.2000 s, 517.5" in report
    assert report.count("| passed") == 4
    assert "| OpenOCL (paper) | 362.546 |" in report
    for name in ("planar.png", "convergence.png"):
        assert (tmp_path / name).stat().st_size > 10_000


@pytest.mark.fast
def test_battery_on_a_coefficient_vehicle_is_refused_before_solving(capsys, monkeypatch):
    import drake_energy.pipeline as pipeline

    def no_solve(*args, **kwargs):
        raise AssertionError("solved before refusing --battery")

    monkeypatch.setattr(pipeline, "solve", no_solve)
    assert main(["solve", "--vehicle", "q1", "--goal", "40", "30", "20", "--free-time",
                 "--battery"]) == 2
    assert "--battery needs motor constants; vehicle 'q1'" in capsys.readouterr().err


def test_ctrl_c_stops_the_solve_keeps_the_last_iterate_and_exits_130(tmp_path):
    import signal
    out = tmp_path / "int.json"
    proc = subprocess.Popen([sys.executable, "-m", "drake_energy.cli", "solve", "--goal", "4",
                             "5", "6", "--energy-budget", "22000", "--max-rotor-accel", "1000",
                             "--knots", "241", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()  # the first iteration line: IPOPT iterates
    for _ in range(50):  # (before it, under load, the heartbeat of the imports, the build)
        if "solving: iteration" in first or not first:
            break
        first = proc.stderr.readline()
    assert "solving: iteration" in first, first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)  # a hang guard, not a timing assertion
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    assert err.count("interrupted") == 1, err  # said once, with what was kept
    d = json.loads(out.read_text())
    assert d["success"] is False and d["interrupted"] is True
    assert "interrupted" in d["solver_status"]


@pytest.mark.fast
def test_ctrl_c_mangled_by_a_c_extension_is_still_an_interrupt(monkeypatch, capsys):
    """Ctrl-C's KeyboardInterrupt raised inside CasADi's wrappers came out as another error
    (track, during the gains: "Wrong number or type of arguments for function
    'Function_call'", a TypeError on None, an AttributeError on an SX; 3 of 8 presses).
    After a press any exception is the interrupt: exit 130, one line, no traceback; without
    one, an error stays an error."""
    import signal

    import drake_energy.cli.track as track_command

    def run(args):
        try:
            signal.getsignal(signal.SIGINT)(signal.SIGINT, None)  # main's handler: a press
        except KeyboardInterrupt:  # ... which the C extension swallows
            pass
        raise NotImplementedError("Wrong number or type of arguments for function "
                                  "'Function_call'")

    monkeypatch.setattr(track_command, "check", lambda args: None)  # no file to read
    monkeypatch.setattr(track_command, "run", run)
    assert main(["track", "plan.json"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "drake-energy: interrupted"

    def broken(args):
        raise NotImplementedError("a real bug")

    monkeypatch.setattr(track_command, "run", broken)
    with pytest.raises(NotImplementedError, match="a real bug"):
        main(["track", "plan.json"])


@pytest.mark.fast
def test_out_into_a_missing_folder_is_created_and_an_impossible_one_refused_first(
        tmp_path, capsys, monkeypatch):
    out = tmp_path / "new" / "deeper" / "r.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(out)]) == 0
    assert json.loads(out.read_text())["success"] is True
    import drake_energy.pipeline as pipeline

    def no_solve(*args, **kwargs):
        raise AssertionError("solved before refusing --out")

    monkeypatch.setattr(pipeline, "solve", no_solve)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    capsys.readouterr()
    assert main(["solve", "--knots", "11", "--out", str(blocker / "r.json")]) == 2
    assert f"cannot write --out {blocker / 'r.json'}: {blocker} is a file, not a folder" in \
        capsys.readouterr().err
    assert main(["plot", str(out), "--out", str(blocker / "figs")]) == 2


@pytest.mark.fast
@pytest.mark.parametrize("change, message", [
    (dict(x="abc"), "field 'x' must be a (11, 17) array of numbers"),
    (dict(state_names=["x", "vx"]), "field 'x' must be a (11, 2) array"),
    (dict(t=[0.0]), "field 't' must be at least two increasing finite times"),
    (dict(u=[[1.0]]), "field 'u' must be a (11, 4) array"),
    (dict(energy_J="lots"), "field 'energy_J' must be a finite number"),
    (dict(tf_s=float("inf")), "field 'tf_s' must be a finite number"),
    (dict(x=[[float("nan")] * 17] * 11), "field 'x' holds NaN or infinite values"),
    (dict(vehicle="q1"), "the result names two vehicles, 'q1' (field 'vehicle') and "
                         "'phantom2'"),
])
def test_corrupt_result_files_are_named_by_field(tmp_path, capsys, change, message):
    good = tmp_path / "r.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(good)]) == 0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(dict(json.loads(good.read_text()), **change)))
    capsys.readouterr()
    for command in (["plot", str(bad), "--out", str(tmp_path)], ["replay", str(bad), "--html",
                                                                  str(tmp_path / "p.html")]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert message.replace("(", "(") in err and "Traceback" not in err, err


@pytest.mark.fast
def test_an_impossible_end_time_is_refused_with_the_rigorous_bound(capsys):
    # 8.77 m rest to rest needs 2 sqrt(d / A) with A = full thrust / m + g: 1.24 s.
    assert main(["solve", "--tf", "0.6"]) == 2
    err = capsys.readouterr().err
    assert re.search(r"needs more than 1\.2\d s: 8\.77 m from rest to rest", err), err


def test_a_too_short_end_time_is_refused_with_the_fastest_flight(capsys):
    # Within the bound but beyond the rotor limits: the minimum-time flight says how fast.
    assert main(["solve", "--tf", "2", "--max-rotor-accel", "1000"]) == 2
    err = capsys.readouterr().err
    needed = re.search(r"this flight needs at least (\d+\.\d+) s within the rotor limits "
                       r"\(w_max 1047\.2 rad/s, \|rotor acceleration\| <= 1000 rad/s\^2\)", err)
    assert needed, err
    # ... and that time is the one --min-time finds, a verified flight.
    assert main(["solve", "--min-time", "--max-rotor-accel", "1000", "--knots", "101"]) == 0
    out = capsys.readouterr().out
    tf = float(re.search(r"end time\s+(\d+\.\d+) s", out).group(1))
    assert tf == pytest.approx(float(needed.group(1)), abs=0.01) and 4.0 < tf < 5.0


def test_the_mesh_is_refined_until_the_flight_verifies(tmp_path, capsys):
    out = tmp_path / "r.json"
    # 11 knots are far too coarse for this 8 s flight (1.1 cm interval defects).
    assert main(["solve", "--goal", "10", "0", "3", "--goal-yaw", "1.57", "--tf", "8",
                 "--knots", "11", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert re.search(r"mesh\s+11 -> \d+ .*knots, worst interval defect", text), text
    d = json.loads(out.read_text())
    history = d["mesh_history"]
    assert not history[0]["passed"] and history[0]["worst_defect_m"] > 1e-3
    assert history[-1]["passed"] and history[-1]["worst_defect_m"] <= 1e-3
    assert [r["knots"] for r in history] == sorted(r["knots"] for r in history)
    assert d["success"] and d["knots"] == history[-1]["knots"] == len(d["t"])
    steps = np.diff(d["t"])
    assert steps.max() > 1.5 * steps.min()  # the split intervals are shorter: uneven knots
    assert d["t"][-1] == pytest.approx(8.0)
    # A cap below the next mesh stops the refinement and says so (exit 1).
    assert main(["solve", "--goal", "10", "0", "3", "--goal-yaw", "1.57", "--tf", "8",
                 "--knots", "11", "--max-knots", "15"]) == 1
    assert "exceeds --max-knots 15 (raise --max-knots" in capsys.readouterr().err


@pytest.mark.fast
def test_refined_mesh_splits_only_the_coarse_intervals():
    from drake_energy.pipeline import refined_mesh
    mesh = refined_mesh(np.array([0.25, 0.25, 0.5]), [0.5, 3.0, 300.0])
    np.testing.assert_allclose(mesh, [0.25, 0.125, 0.125, 0.125, 0.125, 0.125, 0.125])
    assert mesh.sum() == pytest.approx(1.0)


@pytest.mark.fast
def test_help_documents_every_flag_once_with_its_default_and_lists_the_presets(capsys):
    import argparse

    from drake_energy.cli import _Help, _parser
    parser = _parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subs.choices.items():
        formatter = _Help(prog=name)
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            text = formatter._expand_help(action) if action.help else ""
            flag = "/".join(action.option_strings) or action.dest
            assert text.strip(), f"{name} {flag} has no help"
            assert text.lower().count("default") <= 1, f"{name} {flag}: {text}"
            d = action.default
            if (action.option_strings and isinstance(d, (int, float))
                    and not isinstance(d, bool)):  # a number default is always said
                assert "default" in text.lower(), f"{name} {flag} hides its default {d}"
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    out = " ".join(capsys.readouterr().out.split()).replace("planar- ", "planar-")
    assert "phantom2, q1, q2, planar-morbidi2021" in out
    assert "(default: 101)" in out  # --knots
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert re.match(r"drake-energy \d+\.\d+", capsys.readouterr().out)


@pytest.mark.fast
def test_summary_says_what_a_solver_did_not_report_and_judges_costates():
    from types import SimpleNamespace

    from drake_energy.cli.report import _costate_line, _iterations
    assert _iterations(SimpleNamespace(iterations=None)) == (
        "iterations not reported by the solver")  # SNOPT printed "None iterations"
    line = _costate_line(dict(x=0.2, z=0.01, w_r=0.03), dict(x=1e-9, z=5.0, w_r=2.0))
    assert line.startswith("costates       a diagnosis, not a check")
    assert "within 5 % for 2 of 2 states (z 1.0 %, w_r 3.0 %)" in line
    assert line.endswith("; adjoint ~0, not compared: x")
    # the trial's planar line said "2 of 4 states" and listed 8: the count is of the list
    rel = dict(x=0.1, vx=0.1, z=0.008, vz=0.011, w_r=0.182, w_l=0.182)
    line = _costate_line(rel, dict(x=1e-9, vx=1e-9, z=5.0, vz=3.0, w_r=2.0, w_l=2.0))
    assert ("for 2 of 4 states (z 0.8 %, vz 1.1 %, w_r 18.2 % (beyond), w_l 18.2 % "
            "(beyond));") in line
    assert line.endswith("not compared: x, vx")
    assert "(beyond)" in _costate_line(dict(z=0.3), dict(z=1.0))
    # a refinement whose last mesh did not converge has no defect there: "-", not a
    # TypeError traceback (a --via-stop flight that ran away printed one in an experiment)
    from drake_energy.cli.report import _defects
    assert _defects([dict(knots=101, worst_defect_m=3.1e-5),
                     dict(knots=187, worst_defect_m=None)]) == "3.1e-05 -> -"


@pytest.mark.fast
def test_a_distance_prints_in_metres_from_one_metre():
    """A strayed flight's end printed "13141.22 cm from the planned end": centimetres below
    1 m, metres from 1 m up (core.units.distance, which every such line uses)."""
    from drake_energy.core.units import distance
    assert distance(0.0037) == "0.37 cm" and distance(0.9999) == "99.99 cm"
    assert distance(1.0) == "1.00 m" and distance(131.4122) == "131.41 m"


@pytest.mark.fast
def test_the_routes_line_says_default_when_not_asked():
    """The routes line said "(asked 2 ...)" to a user who asked nothing: the CLI marks the
    choice made by the default."""
    from types import SimpleNamespace

    from drake_energy.cli.report import route_lines
    cands = [dict(index=1, route="right of 1", status="solved", energy_J=1.0, tf_s=2.0,
                  success=True, chosen=True)]

    def first(**choice):
        extra = dict(route_candidates=cands, route_choice=dict(
            asked=2, workers=2, wall_time_s=1.0, chosen=1, **choice))
        return route_lines(SimpleNamespace(extra=extra, success=True))[0]
    assert "(default 2; 2 workers" in first(default=True)
    assert "(asked 2; 2 workers" in first(default=False) == first()


def test_an_energy_budget_is_said_spent_exactly_with_the_fastest_flight(capsys):
    assert main(["solve", "--goal", "0", "0", "3", "--energy-budget", "6000", "--eta", "1",
                 "--max-rotor-accel", "1000", "--knots", "21"]) == 0
    out = capsys.readouterr().out
    assert "budget         6000 J spent exactly" in out
    assert "the fastest flight (--min-time) takes" in out


@pytest.mark.fast
def test_the_solver_line_names_a_failed_retry_with_the_objective_scaled():
    """A retry that did not converge either is said beside the result's own iterations
    (the trial's battery flight spent 1430 of its iterations there, unsaid)."""
    from types import SimpleNamespace

    from drake_energy.cli.report import _passes_note
    r = SimpleNamespace(extra=dict(scaled_retry=dict(iterations=1430, objective_scale=100.0)))
    assert _passes_note(r) == " (+ 1430 with the objective scaled by 100, not converged either)"
