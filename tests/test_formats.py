"""Every result the package writes, of every mode, reads back: its problem through
``Problem.from_dict`` (equal to the one solved), and the commands that read results --
plot, track, export, replay -- take it (issue 39).  A term defined outside the package is
found by its import path in a fresh interpreter, and refused in one line without it."""

import dataclasses
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from drake_energy import Result, SolveOptions, solve
from drake_energy.apps import scenarios
from drake_energy.cli import main
from drake_energy.problems import (FixedTime, FreeTime, MinimumTime, Problem, Sphere, World,
                                   max_range_problem)
from drake_energy.problems.battery import BatteryPlan
from drake_energy.vehicles.files import get_vehicle

from conftest import message_lines

OUTSIDE_TERM = '''
from dataclasses import dataclass

import numpy as np

from drake_energy.problems import Term


@dataclass(frozen=True)
class TopSpeed(Term):
    """|v_xy| <= speed [m/s] at every knot, checked on the dense interpolant."""

    speed: float

    def add_to(self, tr):
        vx, vy = tr.model.velocity[:2]
        tr.add_knot_constraint(lambda v: [self.speed**2 - v[0] * v[0] - v[1] * v[1]], [0.0],
                               knots="path", states=(vx, vy), key="top_speed")

    def check(self, flight, tol):
        axes = list(flight.model.velocity[:2])
        top = float(np.max(np.hypot(*flight.dense_x[:, axes].T)))
        return dict(top_speed_m_s=top), dict(top_speed=top <= self.speed + 0.02)
'''


def _problems(term_class):
    """Each mode the package writes, small: (problem, solve's method)."""
    v = get_vehicle("phantom2")
    near = (2.0, 1.0, 1.5)
    return {
        "fixed time": (scenarios.scenario1(), None),
        "free time": (Problem(v, near, FreeTime(1.0, 10.0)), None),
        "fixed energy": (scenarios.scenario3(), None),
        "minimum time": (Problem(v, near, MinimumTime()), None),
        # the whole pack, of 4 cells: the preset's 3S cannot give its motors' hover 14.11 V
        "max range": (max_range_problem(dataclasses.replace(v, battery=dataclasses.replace(
            v.battery, voltage=14.8, cells=4)), world=World.empty()), None),
        "planar": (scenarios.planar_case(1), None),
        "thrust-torque": (scenarios.mission("M1"), "thrust-torque"),
        "world": (Problem(v, (4.0, 5.0, 6.0), FixedTime(8.0),
                          world=World(obstacles=(Sphere((2.0, 2.5, 3.0), 1.0),))), None),
        "battery plan": (Problem(get_vehicle("crazyflie21"), (1.0, 0.5, 1.0), FixedTime(4.0),
                                 battery=BatteryPlan(reserve=0.5)), None),
        "extra term": (Problem(v, near, FixedTime(4.0), extra_terms=(term_class(0.8),)), None),
    }


@pytest.fixture(scope="session")
def outside(tmp_path_factory):
    """A module outside the package defining a term, importable from its folder."""
    folder = tmp_path_factory.mktemp("outside")
    (folder / "outside_terms.py").write_text(textwrap.dedent(OUTSIDE_TERM))
    sys.path.insert(0, str(folder))
    import outside_terms
    yield folder, outside_terms.TopSpeed
    sys.path.remove(str(folder))


@pytest.fixture(scope="session")
def written(tmp_path_factory, outside):
    """Each mode solved once on 31 knots and written as a result file: name -> (problem,
    path).  A flight the coarse mesh does not verify is written too (marked so)."""
    folder = tmp_path_factory.mktemp("results")
    out, problems = {}, _problems(outside[1])
    assert list(problems) == CASES
    for name, (problem, method) in problems.items():
        r = solve(problem, SolveOptions(knots=31, max_knots=31), method=method)
        path = folder / (name.replace(" ", "_") + ".json")
        r.save(path)
        out[name] = problem, path
    return out


CASES = ["fixed time", "free time", "fixed energy", "minimum time", "max range", "planar",
         "thrust-torque", "world", "battery plan", "extra term"]


@pytest.mark.parametrize("name", CASES)
def test_the_problem_reads_back(written, name):
    problem, path = written[name]
    r = Result.load(path)
    assert Problem.from_dict(r.problem) == problem
    assert r.problem["type"].startswith("drake_energy.problems.problem:")
    assert r.problem["time"]["type"] == (f"{type(problem.time).__module__}:"
                                         f"{type(problem.time).__qualname__}")


# What tracking a result of each mode gives: a flight (exit 0: it kept the plan; 1: it
# flew and missed a check), or one line refusing it.
TRACK_REFUSED = {
    "thrust-torque": "no rotor states to track",  # OCP-II flies thrust and torques
    # the Riccati equation of the gains does not integrate along a 2-minute cruise: an
    # open problem of flight/lqr.py, said in one line
    "max range": "the Riccati equation did not integrate",
}


@pytest.mark.parametrize("command", ["plot", "export", "replay", "track"])
@pytest.mark.parametrize("name", CASES)
def test_every_command_reads_every_mode(written, name, command, tmp_path, capsys):
    problem, path = written[name]
    args = {"plot": ["plot", str(path), "--out", str(tmp_path)],
            "export": ["export", str(path), "--format", "csv", "--out",
                       str(tmp_path / "r.csv")],
            "replay": ["replay", str(path), "--html", str(tmp_path / "r.html")],
            "track": ["track", str(path)]}[command]
    code = main(args)
    err = capsys.readouterr().err
    if command == "track" and name in TRACK_REFUSED:
        errors = [ln for ln in message_lines(err) if not ln.startswith("warning:")]
        assert code == 2 and TRACK_REFUSED[name] in err and len(errors) == 1, err
        return
    assert code in ((0, 1) if command == "track" else (0,)), err
    if command == "plot":
        import matplotlib.pyplot as plt
        plt.close("all")
        assert len(list(tmp_path.glob("*.png"))) >= 2
    elif command == "export":
        rows = (tmp_path / "r.csv").read_text().splitlines()
        assert len(rows) > 31
    elif command == "replay":
        page = (tmp_path / "r.html").read_text()
        assert ("obstacles" in page) == bool(problem.world.obstacles)  # its legend


def _fresh(code: str, path, extra_path=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (extra_path, env.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                          text=True, env=env, timeout=300)


def test_a_term_outside_the_package_reads_back_in_a_fresh_interpreter(written, outside):
    folder, _ = outside
    problem, path = written["extra term"]
    d = json.loads(path.read_text())
    assert d["problem"]["extra_terms"][0]["type"] == "outside_terms:TopSpeed"
    code = ("import sys; from drake_energy import Result; from drake_energy.problems import "
            "Problem; p = Problem.from_dict(Result.load(sys.argv[1]).problem); "
            "print(type(p.extra_terms[0]).__module__, p.extra_terms[0].speed)")
    run = _fresh(code, path, str(folder))
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["outside_terms", "0.8"]
    # without its module: one line naming the type and why, from every command
    run = subprocess.run([sys.executable, "-m", "drake_energy", "plot", str(path), "--out",
                          str(folder)], capture_output=True, text=True, timeout=300,
                         env={k: v for k, v in os.environ.items()})
    assert run.returncode == 2
    assert len(message_lines(run.stderr)) == 1
    assert "'outside_terms:TopSpeed' cannot be read" in run.stderr
    assert "No module named 'outside_terms'" in run.stderr


def test_a_type_naming_no_registered_class_is_refused(written, tmp_path):
    """A type key is found only among registered classes of the kind asked: a file cannot
    make the reader call another callable."""
    _, path = written["extra term"]
    d = json.loads(path.read_text())
    for name, message in (("os:system", "defines no registered class 'system'"),
                          ("drake_energy.problems.shapes:Sphere", "is not a problem term")):
        d["problem"]["extra_terms"][0]["type"] = name
        with pytest.raises(Exception, match=message):
            Problem.from_dict(d["problem"])


def test_a_result_written_before_the_type_keys_reads_back(tmp_path):
    """tests/data/result-before-type-keys.json (short names, the mode flat in the problem)
    reads back as the problem it was solved for, and every command takes it."""
    from drake_energy.problems import Box, Cylinder
    from test_new_term import MaxHorizontalSpeed
    path = Path(__file__).parent / "data" / "result-before-type-keys.json"
    d = json.loads(path.read_text())
    assert "time" not in d["problem"] and d["problem"]["world"]["obstacles"][0]["kind"]
    world = World(obstacles=(Sphere((0.5, 0.6, 0.3), 0.15),
                             Box((1.0, -0.5, 0.5), (0.2, 0.2, 1.0), 0.3),
                             Cylinder(-0.5, 0.5, 0.1, 0.0, 1.0)))
    # the preset as that commit shipped it (since then it carries Foerster's drag and a
    # derived forward-flight table, which a file written then cannot hold)
    then = dataclasses.replace(get_vehicle("crazyflie21"), reference_drag=(0.0, 0.0, 0.0),
                               forward_flight=None)
    solved = Problem(then, (1.0, 0.5, 1.0), FixedTime(4.0), world=world,
                     battery=BatteryPlan(reserve=0.5),
                     extra_terms=(MaxHorizontalSpeed(1.0),))
    assert Problem.from_dict(Result.load(path).problem) == solved
    for args in (["plot", str(path), "--out", str(tmp_path)],
                 ["export", str(path), "--format", "csv", "--out", str(tmp_path / "r.csv")],
                 ["replay", str(path), "--html", str(tmp_path / "r.html")]):
        assert main(args) == 0, args
