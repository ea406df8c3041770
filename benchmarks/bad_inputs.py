"""The bad-input catalogue (issue 40, Why 8: a new user's trial of 144 bad inputs, 131 clean;
the trial's own set was never kept): whole command lines as a user types them, each run in
a fresh interpreter (``python3 -m drake_energy.cli``), and judged.

A case is clean when the run ends with exit 2 (a user's error; 1 only where a case allows
it: a solver that honestly fails and says so with its status), exactly one message line
on stderr (the rule of ``tests/conftest.py``'s ``message_lines``: the indented progress
lines do not count), no "Traceback", and within the hang guard (``--timeout``, 60 s: a
guard, not the criterion; the wall and CPU time are printed beside each case, with the
load, so that a refusal that does heavy work shows).

Every case of issue 40 item 8 is in the table, and across every command: nan, inf, 1e300,
negative, zero and word values of the numeric flags, wrong arity, missing, empty, corrupt
and wrong-kind files (a vehicle TOML with a bad section, a truncated result JSON, a log
with no current column, a directory where a file is expected), unknown vehicle and scene
names, contradictory flags, an unwritable --out.  The files the cases name are made first
in a scratch folder (``make_files``; a 3D and a planar plan are solved for them).

    python3 benchmarks/bad_inputs.py              # every case; exit 1 if any is unclean
    python3 benchmarks/bad_inputs.py --only track # the cases whose line holds 'track'
    python3 benchmarks/bad_inputs.py --list       # the cases, not run

``tests/test_bad_inputs.py`` runs a slice of the table in process in the default suite and
the whole table in process in the slow tier.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
CF_LOG = DATA / "bitcraze2021-cf2.1-stock-prop-trimmed.csv"
RCB_LOG = DATA / "rcbenchmark-StepsTest_2020-05-22_102946.csv"
M100_LOG = DATA / "m100-cmu" / "114.csv"
VEHICLES = ROOT / "drake_energy" / "vehicles"
SCENES = ROOT / "drake_energy" / "scenes"
UNWRITABLE = "/proc/forbidden"  # no one may create a file under /proc, root included


@dataclass(frozen=True)
class Case:
    """A command line (``{name}`` fields are files of ``make_files``) and the exit codes
    that are clean for it."""

    line: str
    codes: tuple = (2,)

    def argv(self, files: dict) -> list:
        return [word.format(**files) for word in shlex.split(self.line)]


def C(line: str, *codes: int) -> Case:
    return Case(line, codes or (2,))


PLAN = "{plan}"
STAND = "--base crazyflie21 --out {d}/v.toml"
GOAL = "--goal 1 1 1"  # a sweep's mission
CASES = [
    # -- issue 40, item 8: what the trial met ---------------------------------------------
    C("endurance --drag nan 0 0"),
    C("solve --max-range --heading 1e300"),
    C("solve --knots 2"),
    C("solve --knots 3"),
    C(f"track {PLAN} --start-offset 1 2"),
    C(f"identify {{cell_1e300}} {STAND}"),
    C("solve --max-knots 2"),
    C("solve --wind 1e300 0 0"),
    C(f"identify {{rpm_negative}} {STAND}"),
    C("identify {cf_log} --mass 0.03 --out {d}/v.toml"),
    C("identify {cf_log} --out {d}/v.toml"),
    # -- solve: numbers ----------------------------------------------------------------------
    C("solve --knots 0"), C("solve --knots -5"), C("solve --knots 1e3"), C("solve --knots x"),
    C("solve --knots 100000"), C("solve --knots 21 --max-knots 11"),
    C("solve --max-range --heading nan"), C("solve --wind inf 0 0"), C("solve --wind 1 2"),
    C("solve --drag nan 0 0"), C("solve --drag -1 0 0"), C("solve --drag 1e300 0 0"),
    C("solve --mass nan"), C("solve --mass 0"), C("solve --mass -1"), C("solve --mass 1e300"),
    C("solve --mass heavy"),
    C("solve --tf 0"), C("solve --tf nan"), C("solve --tf -1"), C("solve --tf inf"),
    C("solve --free-time --tf-min 10 --tf-max 5"), C("solve --free-time --tf-min nan"),
    C("solve --free-time --tf-min -1"),
    C("solve --energy-budget 0"), C("solve --energy-budget nan"), C("solve --energy-budget -1"),
    C("solve --energy-budget 22000"), C("solve --energy-budget 22000 --eta nan"),
    C("solve --energy-budget 22000 --effort-weight -1"),
    C("solve --goal 1 2"), C("solve --goal 1 2 3 4"), C("solve --goal nan 0 0"),
    C("solve --goal 1e300 0 0"), C("solve --start 1 2"), C("solve --start inf 0 0"),
    C("solve --via 1 2"), C("solve --via-time 5"), C("solve --via 1 1 1 --via-time 30"),
    C("solve --via 100 100 100 --via-time 1"),  # out of reach by its time (was 77 s, exit 1)
    C("solve --via 1 1 1 --via-time nan"), C("solve --via 1 1 1 --via-time 1 2"),
    C("solve --start-yaw 1e300"), C("solve --goal-yaw nan"),
    C("solve --defect-tol 0"), C("solve --end-tol nan"),
    C("solve --max-rotor-accel 0"), C("solve --max-rotor-accel -1"),
    C("solve --max-rotor-accel nan"),
    C("solve --max-rotor-speed 0"), C("solve --max-rotor-speed 1"),
    C("solve --max-rotor-speed nan"),
    C("solve --headroom 100"), C("solve --headroom -5"), C("solve --headroom nan"),
    C("solve --state-bound vx 1 -1"), C("solve --state-bound nope 0 1"),
    C("solve --state-bound vx 0"),
    C("solve --reserve 100"), C("solve --reserve -1"), C("solve --reserve nan"),
    C("solve --min-voltage -1"), C("solve --min-voltage 1e300"), C("solve --min-voltage 100"),
    C("solve --battery"),  # the 3S pack under the motors' 14.11 V: the study refused alike
    C("solve --battery-soc 0"), C("solve --battery-soc 150"), C("solve --battery-soc nan"),
    C("solve --floor x"), C("solve --floor nan"), C("solve --floor 10"),
    C("solve --geofence 0 1 0 1"), C("solve --geofence 1 0 0 1 0 1"),
    C("solve --geofence 0 1 0 1 0 1"),
    C("solve --obstacle sphere 1 1"), C("solve --obstacle sphere 0 0 0 1"),
    C("solve --obstacle blob 1 2 3"), C("solve --obstacle sphere 2 2 2 -1"),
    C("solve --obstacle box 1 1 1 0 1 1"), C("solve --obstacle cylinder 2 2 1 5 1"),
    C("solve --clearance nan"), C("solve --clearance 1e300"),
    C("solve --routes 0"), C("solve --routes -1"), C("solve --workers 0"),
    C("solve --max-iter -1"), C("solve --time-limit 0"), C("solve --time-limit -1"),
    C("solve --vehicle planar-morbidi2021 --terminal-weight nan"),
    C("solve --vehicle planar-morbidi2021 --hard-terminal --terminal-weight 1000"),
    C("solve --vehicle planar-morbidi2021 --method indirect --indirect-steps 0"),
    C("solve --vehicle crazyflie21 --mass 1"),
    # -- solve: contradictory flags -----------------------------------------------------------
    C("solve --tf 10 --free-time"), C("solve --max-range --tf 10"),
    C("solve --tf-min 5"), C("solve --tf 10 --tf-max 30"), C("solve --max-range --tf-max 100"),
    C("solve --free-time --eta 2"), C("solve --min-time --effort-weight 1"),
    C("solve --heading 0"),
    C("solve --max-range --reserve 100"), C("solve --heading 90"),
    C("solve --terminal-weight 1000"), C("solve --hard-terminal"),
    C("solve --method indirect"), C("solve --method transcription --free-time"),
    C("solve --method rk4"), C("solve --inputs thrust-torque"),
    C("solve --inputs thrust-torque --free-time --knots 3"),
    C("solve --max-range --vehicle planar-morbidi2021"),
    # -- solve: vehicles, scenes, files -------------------------------------------------------
    C("solve --vehicle nope"), C("solve --vehicle {toml_syntax}"),
    C("solve --vehicle {toml_no_motor}"), C("solve --vehicle {toml_motor_not_table}"),
    C("solve --vehicle {toml_negative_mass}"), C("solve --vehicle {toml_nan_mass}"),
    C("solve --vehicle {toml_unknown_section}"), C("solve --vehicle {empty_toml}"),
    C("solve --vehicle {d}"), C("solve --vehicle {scene_poles}"), C(f"solve --vehicle {PLAN}"),
    C("solve --scene nope"), C("solve --scene {scene_syntax}"),
    C("solve --scene {scene_negative_radius}"), C("solve --scene {scene_short_geofence}"),
    C("solve --scene {d}"), C("solve --scene {sdf_broken}"),
    C("solve --scene {vehicle_phantom2}"),
    C(f"solve --out {UNWRITABLE}/x.json"), C("solve --out {d}"), C(f"solve --out {PLAN}/x.json"),
    # -- track ---------------------------------------------------------------------------------
    C(f"track {PLAN} --start-offset 1e300 0 0"), C(f"track {PLAN} --wind 1e300 0 0"),
    C(f"track {PLAN} --wind 1 2"), C(f"track {PLAN} --gusts nan"),
    C(f"track {PLAN} --gust-bandwidth 0"), C(f"track {PLAN} --seed x"),
    C(f"track {PLAN} --drag -1 0 0"), C(f"track {PLAN} --mass-error 0"),
    C(f"track {PLAN} --inertia-error nan"), C(f"track {PLAN} --thrust-error -1"),
    C(f"track {PLAN} --resistance-error 1e300"), C(f"track {PLAN} --max-rotor-speed 0"),
    C(f"track {PLAN} --max-rotor-accel nan"),
    C(f"track {PLAN} --controller mpc --replan-period 0"),
    C(f"track {PLAN} --controller mpc --replan-knots 2"),
    C(f"track {PLAN} --controller mpc --replan-budget -1"),
    C(f"track {PLAN} --controller mpc --replan-latency nan"),
    C(f"track {PLAN} --controller mpc --replan-iteration-cost -1"),
    C(f"track {PLAN} --controller mpc --replan-margin nan"),
    C(f"track {PLAN} --controller mpc --replan-rti 0"),
    C(f"track {PLAN} --replan-period 0.5"), C(f"track {PLAN} --estimate-wind"),
    C(f"track {PLAN} --end-tol 0"), C(f"track {PLAN} --tube nan"),
    C(f"track {PLAN} --monte-carlo -1"), C(f"track {PLAN} --mass-spread 0.1"),
    C(f"track {PLAN} --monte-carlo 2 --mass-spread -1"),
    C(f"track {PLAN} --monte-carlo 2 --thrust-spread nan"),
    C(f"track {PLAN} --csv {{d}}/mc.csv"), C(f"track {PLAN} --workers 2"),
    C(f"track {PLAN} --thrust-spread 0.1"), C(f"track {PLAN} --monte-carlo 2 --workers 0"),
    C("track {truncated_json}"), C("track {empty_json}"), C("track {list_json}"),
    C("track {binary_json}"), C("track {d}"), C("track /nonexistent.json"),
    C(f"track {PLAN} --vehicle nope"), C(f"track {PLAN} --vehicle planar-morbidi2021"),
    C("track {planar} --baseline"), C(f"track {PLAN} --out {UNWRITABLE}/x.json"),
    C(f"track {PLAN} --figure {{d}}"),
    # -- replay, plot ----------------------------------------------------------------------------
    C("replay {truncated_json} --html {d}/r.html"), C("replay /nonexistent.json"),
    C(f"replay {PLAN} --spin-scale nan --html {{d}}/r.html"),
    C(f"replay {PLAN} --spin-scale -1 --html {{d}}/r.html"),
    C(f"replay {PLAN} --html {UNWRITABLE}/x.html"), C(f"replay {PLAN} --html {{d}}"),
    C("replay {d}"), C("replay"),
    C("plot {truncated_json}"), C(f"plot {PLAN} --out {UNWRITABLE}"),
    C(f"plot {PLAN} --out {PLAN}"), C("plot {empty_json}"), C("plot {kind_json}"),
    C("plot {vehicle_phantom2}"),
    # -- export ---------------------------------------------------------------------------------
    C(f"export {PLAN} --rate 0 --out {{d}}/x.csv"),
    C(f"export {PLAN} --rate nan --out {{d}}/x.csv"),
    C(f"export {PLAN} --rate -1 --out {{d}}/x.csv"),
    C(f"export {PLAN} --rate 1e300 --out {{d}}/x.csv"),
    C(f"export {PLAN} --format mission --acceptance-radius 0 --out {{d}}/x.txt"),
    C(f"export {PLAN} --format plan --acceptance-radius nan --out {{d}}/x.plan"),
    C(f"export {PLAN} --format plan --home 1 2 --out {{d}}/x.plan"),
    C(f"export {PLAN} --format bogus --out {{d}}/x.csv"),
    C(f"export {PLAN} --out {UNWRITABLE}/x.csv"), C(f"export {PLAN} --out {{d}}"),
    C("export {truncated_json} --out {d}/x.csv"), C(f"export {PLAN}"),
    C("export {nan_energy_json} --out {d}/x.csv"),
    # -- identify -------------------------------------------------------------------------------
    C(f"identify {{cf_no_current}} {STAND}"), C(f"identify {{empty_csv}} {STAND}"),
    C(f"identify {{header_only_csv}} {STAND}"), C(f"identify {{binary_csv}} {STAND}"),
    C(f"identify {{d}} {STAND}"), C(f"identify /nonexistent.csv {STAND}"),
    C("identify {cf_log} --base nope --out {d}/v.toml"),
    C("identify {cf_log} --base {toml_syntax} --out {d}/v.toml"),
    C(f"identify {{cf_log}} --base crazyflie21 --out {UNWRITABLE}/v.toml"),
    C("identify {cf_log} --base crazyflie21 --out {d}"),
    C(f"identify {{cf_log}} {STAND} --folds 1"), C(f"identify {{cf_log}} {STAND} --folds -3"),
    C(f"identify {{cf_log}} {STAND} --mass nan"), C(f"identify {{cf_log}} {STAND} --mass -1"),
    C(f"identify {{cf_log}} {STAND} --inertia 1 2"), C(f"identify {{cf_log}} {STAND} --arm 0"),
    C(f"identify {{rcb_log}} {STAND} --poles 0"),
    C(f"identify {{cf_log}} {STAND} --format rcbenchmark"),
    C(f"identify {{cf_log}} {STAND} --format generic --columns thrust=nope:g"),
    C(f"identify {{cf_log}} {STAND} --format generic --columns garbage"),
    C(f"identify {{cf_log}} {STAND} --format generic --columns thrust=weight[g]:furlongs"),
    C(f"identify {{rcb_no_thrust}} {STAND}"), C(f"identify {{cf_log}} {{rcb_log}} {STAND}"),
    C(f"identify {{cf_log}} {STAND} --capacity-mAh 0"),
    C(f"identify {{cf_log}} {STAND} --battery-voltage nan"),
    C(f"identify {{cf_log}} {STAND} --figure {UNWRITABLE}/x.png"),
    C("identify {m100_log} --format m100 --base m100 --payload -1 --out {d}/v.toml"),
    C("identify {ulog_garbage} --format ulog --base m100 --out {d}/v.toml"),
    # -- predict ----------------------------------------------------------------------------------
    C("predict /nonexistent.csv"), C("predict {m100_log} --payload -1"),
    C("predict {m100_log} --payload nan"),
    C("predict {m100_log} --vehicle {toml_no_forward_flight}"),
    C("predict {m100_log} --vehicle nope"), C("predict {empty_csv}"),
    C("predict {ulog_garbage}"), C("predict {d}"), C("predict {m100_log} --format ulog"),
    C("predict {m100_log} --columns garbage"), C("predict {m100_header_only}"),
    C("predict {m100_no_position}"),
    # -- endurance --------------------------------------------------------------------------------
    C("endurance --drag -1 0 0"), C("endurance --drag 1 2"), C("endurance --reserve 100"),
    C("endurance --reserve nan"), C("endurance --payload -1"), C("endurance --payload 1e300"),
    C("endurance --payload 100"), C("endurance --vehicle planar-morbidi2021"),
    C("endurance --vehicle nope"),
    C("endurance --vehicle {toml_no_forward_flight} --power-model forward-flight"),
    C("endurance --vehicle {toml_no_motor}"),
    # -- reproduce, vehicles -------------------------------------------------------------------
    C("reproduce nopaper --out {d}/r"), C("reproduce morbidi2016"),
    C(f"reproduce morbidi2016 --out {UNWRITABLE}"), C(f"reproduce morbidi2016 --out {PLAN}"),
    C("reproduce rehberg2023 --only nope --out {d}/r"),
    C("reproduce morbidi2016 --only simple_flight --out {d}/r"),
    C("reproduce rehberg2023 --out '' --only flip"), C("solve --out ''"),
    C("solve --compile --solver drake-ipopt"), C(f"track {PLAN} --replan-compile"),
    C("reproduce rehberg2023 --quick --out {d}/r"),
    C("reproduce rehberg2023 --only flip lop --out {d}/r"),
    C("vehicles show nope"), C("vehicles show {toml_syntax}"), C("vehicles show {toml_no_motor}"),
    C("vehicles show {d}"), C("vehicles bogus"), C("vehicles show"), C("vehicles list phantom2"),
    C(f"vehicles show {PLAN}"),
    # -- sweep ----------------------------------------------------------------------------------
    C("sweep --param mass --values 1 --out {d}/s.csv"),  # no mission
    C(f"sweep {GOAL} --param mass --values nan --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values -1 --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 0 --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param nope --values 1 --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1"),
    C(f"sweep {GOAL} --param mass --values x --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1 --knots 2 --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param max-rotor-speed --values 1e300 --out {{d}}/s.csv"),
    C("sweep --param mass --values 1 --goal 1 2 --out {d}/s.csv"),
    C("sweep --param mass --values 1 --goal nan 0 0 --out {d}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1 --out {UNWRITABLE}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1 --workers 0 --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1 --vehicle nope --out {{d}}/s.csv"),
    C(f"sweep {GOAL} --param mass --values 1 --out {{d}}"),
    C(f"sweep {GOAL} --param mass --values 100 --out {{d}}/s.csv"),
    # -- studio (a run it accepts serves until Ctrl-C: the hang guard ends it, unclean) -----
    C("studio --knots 2"), C("studio --knots x"), C("studio --port -1"),
    C("studio --port 70000"), C("studio --scene nope"), C("studio {truncated_json}"),
    C("studio /nonexistent.json"), C("studio --vehicle nope"),
    C(f"studio --save-dir {UNWRITABLE}"), C(f"studio --save-dir {PLAN}"),
    C("studio --scene {scene_syntax}"),
    # -- baseline --------------------------------------------------------------------------------
    C("baseline --goal 1 2"), C("baseline --tf 0"), C("baseline --tf nan"),
    C("baseline --tf 1e9"), C("baseline --mass -1"), C("baseline --vehicle planar-morbidi2021"),
    C(f"baseline --out {UNWRITABLE}/x.json"), C("baseline --wind 1e300 0 0"),
    # -- the command itself -------------------------------------------------------------------
    C(""), C("bogus"), C("--bogus"),
]


def make_files(d: Path) -> dict:
    """The files the cases name, made in ``d``: {name: path}."""
    import contextlib
    import io
    import tomllib

    from drake_energy.cli import main
    d = Path(d)
    f = dict(d=str(d), cf_log=str(CF_LOG), rcb_log=str(RCB_LOG), m100_log=str(M100_LOG),
             vehicle_phantom2=str(VEHICLES / "phantom2.toml"),
             scene_poles=str(SCENES / "poles.toml"))

    def put(name, text, suffix):
        path = d / f"{name}{suffix}"
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        f[name] = str(path)

    for name, argv in (("plan", ["--goal", "1", "1", "1", "--tf", "4", "--knots", "11"]),
                       ("planar", ["--vehicle", "planar-morbidi2021", "--knots", "11"])):
        path = d / f"{name}.json"
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            assert main(["solve", *argv, "--out", str(path)]) == 0, name
        f[name] = str(path)
    plan = Path(f["plan"]).read_text()
    put("truncated_json", plan[:len(plan) // 2], ".json")
    put("empty_json", "", ".json")
    put("list_json", "[1, 2]", ".json")
    put("binary_json", b"\x00\xff\xfe\x89PNG garbage\x00", ".json")
    put("kind_json", plan.replace('"fixed_time"', '"garbage"'), ".json")
    doc = json.loads(plan)
    doc["energy_J"] = float("nan")
    put("nan_energy_json", json.dumps(doc), ".json")
    # vehicle files: the Phantom 2 preset, each broken one way
    text = (VEHICLES / "phantom2.toml").read_text()
    preset = tomllib.loads(text)
    assert "motor" in preset and "m" in preset["airframe"]
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("[motor]"))
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("["))
    put("toml_syntax", "[airframe\nm = 1.3\n", ".toml")
    put("toml_no_motor", "\n".join(lines[:start] + lines[end:]) + "\n", ".toml")
    put("toml_motor_not_table", "\n".join(["motor = 3"] + lines[:start] + lines[end:]) + "\n",
        ".toml")  # (a top-level key: before the first table)
    put("toml_negative_mass", _replace_key(text, "airframe", "m", "-1.3"), ".toml")
    put("toml_nan_mass", _replace_key(text, "airframe", "m", "nan"), ".toml")
    ff = next(i for i, line in enumerate(lines) if line.startswith("[forward_flight]"))
    ff_end = next((i for i in range(ff + 1, len(lines)) if lines[i].startswith("[")),
                  len(lines))
    put("toml_no_forward_flight", "\n".join(lines[:ff] + lines[ff_end:]) + "\n", ".toml")
    put("toml_unknown_section", text + "\n[turbo]\nboost = 2.0\n", ".toml")
    put("empty_toml", "", ".toml")
    # scene files
    put("scene_syntax", "[[sphere]\ncenter = [1, 2, 3]\n", ".toml")
    put("scene_negative_radius", "[[sphere]]\ncentre = [2.0, 2.5, 3.0]\nradius = -1.0\n",
        ".toml")
    put("scene_short_geofence", "geofence = [0.0, 1.0]\n", ".toml")
    put("sdf_broken", "<?xml version='1.0'?><sdf version='1.7'><model name='m'><link",
        ".sdf")
    # logs
    cf = CF_LOG.read_text().splitlines()
    head = cf[0].split(",")
    put("cell_1e300", _cell(cf, 40, head.index("weight[g]"), "1e300"), ".csv")
    put("rpm_negative", _cell(cf, 300, head.index("rpm3"), "-15000"), ".csv")
    keep = [i for i, h in enumerate(head) if h not in ("i[A]", "p[W]")]
    put("cf_no_current", "\n".join(",".join(row.split(",")[i] for i in keep) for row in cf)
        + "\n", ".csv")
    put("empty_csv", "", ".csv")
    put("header_only_csv", cf[0] + "\n", ".csv")
    put("binary_csv", b"\x00\x01\x02\xff\xfe\xfd" * 50, ".csv")
    rcb = RCB_LOG.read_text(encoding="utf-8-sig").splitlines()
    rhead = rcb[0].split(",")
    drop = rhead.index("Thrust (gf)")
    put("rcb_no_thrust", "\n".join(",".join(c for i, c in enumerate(row.split(",")) if i != drop)
                                   for row in rcb) + "\n", ".csv")
    m100 = M100_LOG.read_text().splitlines()
    mhead = m100[0].split(",")
    put("m100_header_only", m100[0] + "\n", ".csv")
    keep = [i for i, h in enumerate(mhead) if not h.startswith("position_")]
    put("m100_no_position", "\n".join(",".join(row.split(",")[i] for i in keep)
                                      for row in m100) + "\n", ".csv")
    put("ulog_garbage", b"ULog\x01\x12\x35" + bytes(range(256)) * 4, ".ulg")
    return f


def _replace_key(text: str, section: str, key: str, value: str) -> str:
    """``text`` (TOML) with ``key = ...`` of ``[section]`` set to ``value``."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("["):
            inside = line.split("#")[0].strip() == f"[{section}]"
        elif inside and line.split("=")[0].strip() == key:
            line = f"{key} = {value}"
        out.append(line)
    return "\n".join(out) + "\n"


def _cell(lines: list, line: int, column: int, value: str) -> str:
    """The CSV ``lines`` with the cell at (1-based) ``line`` and ``column`` set."""
    edited = list(lines)
    cells = edited[line - 1].split(",")
    cells[column] = value
    edited[line - 1] = ",".join(cells)
    return "\n".join(edited) + "\n"


def message_lines(err: str) -> list:
    """What a user is told on stderr: tests/conftest.py's rule (indented lines are the
    solver's iterations and the heartbeat)."""
    return [line for line in err.splitlines() if line.strip() and not line.startswith("  ")]


def verdict(case: Case, code, err: str) -> str:
    """'' if clean, else what is wrong."""
    if code is None:
        return "hang"
    wrong = []
    if code not in case.codes:
        wrong.append(f"exit {code}")
    if "Traceback" in err:
        wrong.append("traceback")
    n = len(message_lines(err))
    if n != 1:
        wrong.append(f"{n} lines")
    return ", ".join(wrong)


def run_case(case: Case, files: dict, cwd: Path, timeout: float) -> dict:
    """One whole run in a fresh interpreter: exit code (None: stopped by the hang guard),
    stderr, wall and CPU time (the child's user + system)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    argv = [sys.executable, "-m", "drake_energy.cli", *case.argv(files)]
    start = time.perf_counter()
    p = subprocess.Popen(argv, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
        code = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, 9)  # the case's own process group (its workers too)
        _, err = p.communicate()
        code = None
    wall = time.perf_counter() - start
    return dict(code=code, err=err, wall=wall)


def load() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default=None, help="only the cases whose line holds SUBSTR")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("--timeout", type=float, default=60.0, help="hang guard per case [s]")
    ap.add_argument("--json", default=None, help="also write every case's outcome here")
    a = ap.parse_args(argv)
    cases = [c for c in CASES if a.only is None or a.only in c.line]
    if a.list:
        for c in cases:
            print(f"drake-energy {c.line}")
        print(f"{len(cases)} cases")
        return 0
    loads, rows = [load()], []
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "files"
        d.mkdir()
        files = make_files(d)
        work = Path(tmp) / "cwd"  # the cases' working folder (plot's default --out is .)
        work.mkdir()
        print(f"load {loads[0]}; {len(cases)} cases; files in {d}")
        for c in cases:
            before = os.times()
            r = run_case(c, files, work, a.timeout)
            after = os.times()
            cpu = (after.children_user - before.children_user
                   + after.children_system - before.children_system)
            bad = verdict(c, r["code"], r["err"])
            first = (message_lines(r["err"]) or [""])[0]
            rows.append(dict(line=c.line, code=r["code"], wall=r["wall"], cpu=cpu,
                             load=load(), first=first, verdict=bad,
                             err=r["err"] if bad else ""))
            print(f"{'ok   ' if not bad else 'BAD  '} exit {str(r['code']):>4} "
                  f"{r['wall']:6.2f} s wall {cpu:5.2f} s cpu  load {rows[-1]['load']:<15} "
                  f"drake-energy {c.line}\n      {first[:160]}"
                  + (f"\n      UNCLEAN: {bad}" if bad else ""), flush=True)
    loads.append(load())
    clean = [r for r in rows if not r["verdict"]]
    walls = [r["wall"] for r in rows]
    cpus = [r["cpu"] for r in rows]
    print(f"\n{len(clean)} of {len(rows)} clean")
    if rows:
        print(f"wall per case: median {statistics.median(walls):.2f} s, max {max(walls):.2f} s "
              f"({rows[walls.index(max(walls))]['line']}); cpu per case: median "
              f"{statistics.median(cpus):.2f} s, max {max(cpus):.2f} s; load "
              f"{loads[0]} at the start, {loads[1]} at the end")
    for r in rows:
        if r["verdict"]:
            print(f"UNCLEAN ({r['verdict']}): drake-energy {r['line']}")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0 if len(clean) == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
