"""Ctrl-C at any moment (issue 30): pressed during the imports (pydrake's extension half
loaded), during a solve, during a tracked flight and a sweep, every press ends with one
"drake-energy: interrupted", exit 130 and no traceback (before: 12 of 25 presses in the
first 1.3 s gave a traceback, two "ImportError: initialization failed" and exit 1).

The press goes to the process group, as a terminal's Ctrl-C does (a sweep's workers too).
No timing is asserted; the hang bound (``press``'s ``hang``, minutes: the imports alone
take tens of seconds with two CPU-bound jobs beside them on two cores) ends a stuck run."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/self/maps").exists(),
                                reason="the moments are read from /proc/PID/maps")
ROOT = Path(__file__).resolve().parents[1]


def _maps(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:  # ended
        return ""


def press(argv, moment, *, hang=300):
    """Run ``drake-energy argv``, press Ctrl-C when ``moment(pid, stderr so far)`` is true,
    return (exit code, stderr)."""
    proc = subprocess.Popen([sys.executable, "-m", "drake_energy.cli", *argv], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    err = []
    reader = threading.Thread(target=lambda: err.extend(iter(proc.stderr.readline, "")),
                              daemon=True)
    reader.start()
    deadline = time.monotonic() + hang
    while proc.poll() is None and not moment(proc.pid, "".join(err)):
        assert time.monotonic() < deadline, "the moment never came: " + "".join(err)
        time.sleep(0.005)
    assert proc.poll() is None, "ended before the press: " + "".join(err)
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=hang)
    reader.join(timeout=hang)
    return proc.returncode, "".join(err)


def loading(library):
    """The moment ``library``'s shared object is mapped: its import is under way."""
    return lambda pid, err: library in _maps(pid)


def said(text, then=0.0):
    """``then`` seconds after ``text`` appeared on stderr."""
    seen = []

    def moment(pid, err):
        if text in err and not seen:
            seen.append(time.monotonic())
        return bool(seen) and time.monotonic() - seen[0] >= then
    return moment


def assert_interrupted(code, err):
    assert code == 130, err
    assert "Traceback" not in err and "ImportError" not in err, err
    assert err.count("drake-energy: interrupted") == 1, err


SOLVE = ["solve", "--goal", "2", "1", "1", "--tf", "5", "--knots", "41"]


@pytest.mark.parametrize("library", ["_multiarray_umath", "pydrake", "casadi"])
def test_ctrl_c_during_the_imports_is_an_interrupt(library):
    assert_interrupted(*press(SOLVE, loading(library)))


def test_ctrl_c_during_a_solve_is_an_interrupt(tmp_path):
    # the README's poles flight: route screens, then the chosen route's solve and its mesh
    # (~10 s on a quiet machine); a 241-knot hop became a 2.5 s solve that ended before its
    # first heartbeat line ("ended before the press")
    out = tmp_path / "r.json"
    code, err = press(["solve", "--scene", "poles", "--goal", "10", "0", "2", "--free-time",
                       "--max-rotor-accel", "1000", "--out", str(out)],
                      said("drake-energy solve >"))
    assert_interrupted(code, err)


def test_ctrl_c_during_a_track_is_an_interrupt(scenario1_file):
    _, plan = scenario1_file
    # a flight re-planned every 0.1 s: 14 s on a quiet machine (a TVLQR flight ended in 2 s,
    # before a stage line was printed, and so did one re-planned every 0.5 s once its
    # re-plans were cheaper: "ended before the press")
    track = ["track", str(plan), "--wind", "2", "0", "0", "--controller", "mpc",
             "--replan-period", "0.1"]
    for moment in (loading("pydrake"), said("drake-energy track >"),
                   said("the closed-loop flight", then=0.5)):  # in flight
        assert_interrupted(*press(track, moment))


def test_ctrl_c_during_a_sweep_says_interrupted_once(tmp_path):
    out = tmp_path / "s.csv"
    sweep = ["sweep", "--vehicle", "q2", "--goal", "0", "0", "25", "--param",
             "max-rotor-speed", "--values", *map(str, range(450, 1050, 50)),
             "--knots", "61", "--workers", "2", "--out", str(out)]
    # while the rows are solved: 1.5 s after its first word on stderr (its progress bar
    # reaches a pipe only at the end of a line, so a row's line is no moment to wait for;
    # the 12 rows of 61 knots took 3.5 s on a quiet machine, longer on a busy one)
    for moment in (said("", then=1.5),):
        code, err = press(sweep, moment)
        assert_interrupted(code, err)
        assert out.exists()  # the rows done (none, or some) are written


@pytest.mark.fast
def test_ctrl_c_before_a_result_exists_says_nothing_was_written(tmp_path, monkeypatch, capsys):
    """Ctrl-C while a planar no-regeneration solve built its program (before any iterate)
    ended with no --out and nothing said about it; now the line says so."""
    import drake_energy.pipeline as pipeline
    from drake_energy.cli import main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "solve", interrupted)
    out = tmp_path / "r.json"
    assert main(["solve", "--vehicle", "planar-morbidi2021", "--no-regen", "--free-time",
                 "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert err.strip() == (f"drake-energy: interrupted (no result yet: nothing written to "
                           f"--out {out})")
    assert not out.exists()


@pytest.mark.fast
def test_ctrl_c_during_the_verification_says_the_optimum_exists(tmp_path, monkeypatch, capsys):
    """Ctrl-C while the optimum's verification replayed it said "no result yet" though the
    optimum existed; now the line says it was found and not verified, and nothing called
    verified is written.  The press is the replay's KeyboardInterrupt (what the handler
    raises outside IPOPT's iterations), so no timing is involved."""
    import drake_energy.pipeline.steps as steps
    from drake_energy.cli import main
    solved = []

    def interrupted(result, problem, tol):
        solved.append(result)
        raise KeyboardInterrupt

    monkeypatch.setattr(steps, "verify_result", interrupted)
    out = tmp_path / "r.json"
    assert main(["solve", "--goal", "1", "0", "1", "--tf", "3", "--knots", "21",
                 "--max-knots", "21", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip()
    r = solved[0]
    assert r.solver_converged
    assert err.splitlines()[-1] == (
        f"drake-energy: interrupted (the optimum was found: {r.energy_J:.2f} J on 21 knots in "
        f"{r.iterations} iterations; its verification was interrupted, so it is not verified; "
        f"nothing written to --out {out})")
    assert "no result yet" not in err and "Traceback" not in err
    assert not out.exists()


PROBE = '''
import ctypes
import sys

import drake_energy.cli.app as app
from drake_energy.cli import main


def run(argv, main_thread):  # a press while C code runs Python source (PyRun_String)
    f = ctypes.pythonapi.PyRun_String
    f.restype = ctypes.py_object
    f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
    f(b"import signal; signal.raise_signal(signal.SIGINT)", 257, {}, {})  # Py_file_input
    return 0


app.run = run
sys.exit(main())
'''


def test_an_interrupt_through_c_code_running_python_still_exits_130(tmp_path):
    """Issue 40: 3 of 30 presses in replay's first second printed "interrupted" and died
    by the signal (-2): the KeyboardInterrupt had passed through PyRun_String (pybind11's
    py::exec), which sets CPython's _Py_UnhandledKeyboardInterrupt, and ``python -m``
    re-raises SIGINT at exit when it is set.  Deterministic here: the press is raised inside
    PyRun_String; ``main`` clears the flag it handled."""
    (tmp_path / "probe").mkdir()
    (tmp_path / "probe" / "__init__.py").write_text("")
    (tmp_path / "probe" / "__main__.py").write_text(PROBE)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tmp_path), str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-m", "probe", "solve"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert_interrupted(out.returncode, out.stderr)


def _swallowed_press():
    """What Ctrl-C does when C code swallows the KeyboardInterrupt it raised: the press is
    recorded and the tokens cancelled, and the command's Python code goes on."""
    from drake_energy.cli import signals
    from drake_energy.core import session
    signals._PRESSED.set()
    session.cancel_all()


class _Meshcat:
    def web_url(self):
        return "http://localhost:0"


@pytest.mark.fast
@pytest.mark.parametrize("where", ["imports", "playback"])
def test_a_press_that_c_code_swallowed_still_ends_replay(where, tmp_path, monkeypatch, capsys):
    """Issue 40: presses in replay's first second (pydrake's imports) were lost: the flight
    played, then the page was served until a second press.  Swallowed during the imports
    (before start_meshcat returns), the playback's stage raises it; swallowed during the
    playback (C++), the wait for Ctrl-C ends on it; either way 130."""
    from drake_energy.cli import main
    import drake_energy.outputs.replay as replay

    def start():
        if where == "imports":
            _swallowed_press()
        return _Meshcat()

    played = []

    def play(*args, **kwargs):
        played.append(where)
        _swallowed_press()

    monkeypatch.setattr(replay, "start_meshcat", start)
    monkeypatch.setattr(replay, "replay", play)
    served = []  # the wait for Ctrl-C's sleeps (without the fix: forever; ended at 25)
    sleep = time.sleep

    def counted(seconds):
        if threading.current_thread() is not threading.main_thread():  # the heartbeat's
            return sleep(seconds)
        served.append(seconds)
        if len(served) >= 25:
            raise KeyboardInterrupt
        sleep(min(seconds, 0.01))
    plan = tmp_path / "r.json"
    assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                 str(plan)]) == 0
    capsys.readouterr()
    monkeypatch.setattr(time, "sleep", counted)
    assert main(["replay", str(plan)]) == 130
    err = capsys.readouterr().err
    assert err.count("drake-energy: interrupted") == 1 and "Traceback" not in err, err
    assert played == ([] if where == "imports" else ["playback"])  # not after the press
    assert len(served) < 25  # the wait ended on the press, not on a second one


def _press_in_ipopt(monkeypatch, solve: int, iteration: int) -> list:
    """Ctrl-C pressed inside IPOPT's iteration callback, at ``iteration`` of the
    ``solve``-th solve of the command (counted from 1): the handler installed for commands
    that are not stoppable (``signals._interrupt_now``) runs there, as a real press's does
    (its KeyboardInterrupt raised inside CasADi's callback, which swallows it).  No timing:
    the press lands at a known iteration.  Returns, per solve, the iterations its callback
    saw (the press's solve: how many came after the press)."""
    import signal

    from drake_energy.cli import signals
    from drake_energy.solvers import ipopt
    watcher = ipopt._watcher
    seen: list = []

    def pressing(*args, **kwargs):
        watch = watcher(*args, **kwargs)
        seen.append(0)
        k = len(seen)

        def counted(x, f, g):
            seen[k - 1] += 1
            if k == solve and seen[k - 1] == iteration:
                signals._interrupt_now(signal.SIGINT, None)
            return watch(x, f, g)
        return counted

    monkeypatch.setattr(ipopt, "_watcher", pressing)
    return seen


@pytest.mark.fast
def test_ctrl_c_in_a_reproduce_solve_stops_it_and_writes_nothing(tmp_path, monkeypatch,
                                                                   capsys):
    """Issue 40: a press during `reproduce rehberg2023 --only flip`'s solve was swallowed by
    CasADi (its WARNING("KeyboardInterruptException") alone); the run went on 11 s, wrote
    report.md and flip.json (the interrupted start's worse cost, looking valid) and then
    said "interrupted".  Now the benchmark's solve runs in a cancel token the press
    cancels: IPOPT stops at its next iteration, nothing is written, one line says what
    was stopped, 130."""
    from drake_energy.cli import main
    seen = _press_in_ipopt(monkeypatch, solve=1, iteration=3)
    out = tmp_path / "reh"
    assert main(["reproduce", "rehberg2023", "--out", str(out), "--only",
                 "simple_flight"]) == 130
    err = capsys.readouterr().err
    assert seen[0] <= 3 + 1, seen  # the press's iteration and at most the one in flight
    assert len(seen) == 1  # no other start or problem solved after it
    assert "Traceback" not in err and err.count("drake-energy: interrupted") == 1, err
    assert err.strip().splitlines()[-1] == (
        "drake-energy: interrupted (rehberg2023 simple_flight: its solve was stopped after "
        f"{seen[0] - 1} IPOPT iterations, unconverged; nothing written to --out {out})")
    assert not out.exists() or not any(out.iterdir())  # no report.md, no simple_flight.json


@pytest.mark.fast
def test_ctrl_c_in_a_paper_case_stops_the_reproduction(tmp_path, monkeypatch, capsys):
    """The papers' reproductions too: a press in morbidi2016's first case stops its IPOPT
    (the planner's token), no later case is solved and no report or figure is written."""
    from drake_energy.cli import main
    seen = _press_in_ipopt(monkeypatch, solve=1, iteration=2)
    out = tmp_path / "m16"
    assert main(["reproduce", "morbidi2016", "--quick", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert len(seen) == 1 and seen[0] <= 3, seen
    assert "Traceback" not in err and err.count("drake-energy: interrupted") == 1, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("drake-energy: interrupted (scenario 1 [4,5,6]: its solve was "
                           "stopped after "), last
    assert last.endswith(f"; nothing written to --out {out})"), last
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.fast
@pytest.mark.parametrize("solve, where", [
    (1, "during the MPC flight's first re-plan, before the flight: the re-plan at t = 0.00 s"),
    (3, "during re-plan 2 of the MPC flight, at t = 1.00 s of 3.00 s: the re-plan at t = "
        "1.00 s")])
def test_ctrl_c_in_an_mpc_re_plan_stops_the_flight(solve, where, tmp_path, monkeypatch,
                                                   capsys):
    """Issue 40: a press during `track --controller mpc` turned into "not converged"
    re-plans (each stopped by the cancelled planner), the flight flew on and printed a
    summary ending "success True" before exit 130.  Now the stopped re-plan stops the
    flight: no summary, nothing written to --out, one line naming the re-plan, 130."""
    from drake_energy.cli import main
    plan = tmp_path / "plan.json"
    assert main(["solve", "--goal", "1", "0", "1", "--tf", "3", "--knots", "21",
                 "--max-knots", "21", "--out", str(plan)]) == 0
    capsys.readouterr()
    # solve 1: the first re-plan (the solver's build), before the flight; 3: re-plan 2
    seen = _press_in_ipopt(monkeypatch, solve=solve, iteration=2)
    out = tmp_path / "flown.json"
    assert main(["track", str(plan), "--controller", "mpc", "--replan-period", "0.5",
                 "--out", str(out)]) == 130
    captured = capsys.readouterr()
    assert len(seen) == solve and seen[-1] <= 3, seen  # no re-plan after the press
    err = captured.err
    assert "Traceback" not in err and err.count("drake-energy: interrupted") == 1, err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"drake-energy: interrupted ({where} was stopped after "), last
    assert last.endswith(f"; nothing written to --out {out})"), last
    assert "success" not in captured.out  # no flight summary
    assert not out.exists()
