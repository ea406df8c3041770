"""Property-based fuzzing (Hypothesis) of the CLI's argument space and of the result,
vehicle and scene file formats (issue 30): every generated input is accepted or refused
with one line (``InputError``, or the parser's exit 2), never another exception.

The argument vectors are drawn from each command's own parser (its flags, their number
of values, their choices), with numbers that include nan, inf, 1e300, negatives and
words; the files are the shipped ones and a solved plan, mutated (keys dropped, values of
the wrong type, nan, huge, arrays cut short).  To be fast the validation layer runs in
process (parse, the command's ``check``, the file readers), ``export`` and ``vehicles``
run whole in process, and a handful of whole runs go through a subprocess.

A slice runs in the default suite (a few examples per test); the long run is the ``fuzz``
tier, ``pytest -m fuzz``: 10,000 generated inputs in all (``FUZZ_SCALE`` multiplies them).
"""

import argparse
import contextlib
import functools
import io
import json
import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from drake_energy.core.errors import InputError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCALE = float(os.environ.get("FUZZ_SCALE", "1"))


def tiers(slice_examples: int, long_examples: int) -> list:
    """The examples of a test: a slice in the default suite, more in the fuzz tier (the
    long counts add up to 10,000)."""
    return [pytest.param(slice_examples, id="slice"),
            pytest.param(max(1, round(long_examples * SCALE)), id="long",
                         marks=pytest.mark.fuzz)]


RAN = []  # one entry per generated input tried (the long tier prints the total)


def run_property(test, strategy, examples: int) -> None:
    """``test(example)`` for ``examples`` draws of ``strategy`` (no deadline: the machine
    is shared; the bound on a run is the subprocess timeout or the suite's)."""
    def counted(example):
        RAN.append(1)
        test(example)
    settings(max_examples=examples, deadline=None, database=None,
             suppress_health_check=list(HealthCheck))(given(strategy)(counted))()


# -- values --------------------------------------------------------------------------------
WORDS = ["nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-0", "-1", "1",
         "2", "3", "0.5", "10", "101", "1e6", "1e9", "x", "", "none", "True", "[1]",
         "--", "-"]
NUMBER = st.one_of(st.sampled_from(WORDS),
                   st.floats(allow_nan=True, allow_infinity=True).map(repr),
                   st.integers(-10**7, 10**7).map(str))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Paths the generated arguments pick from: a solved plan, bad files, a missing one,
    the shipped vehicle and scene names, outputs in a scratch folder."""
    from drake_energy.cli import main
    d = tmp_path_factory.mktemp("fuzz")
    plan = d / "plan.json"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["solve", "--goal", "1", "1", "1", "--tf", "4", "--knots", "11", "--out",
                     str(plan)]) == 0
    (d / "empty.json").write_text("")
    (d / "list.json").write_text("[1, 2]")
    (d / "garbage.json").write_text(plan.read_text().replace('"fixed_time"', '"garbage"'))
    (d / "bad.toml").write_text("[airframe\n")
    inputs = [str(plan), str(d / "empty.json"), str(d / "list.json"),
              str(d / "garbage.json"), str(d / "missing.json"), str(d / "bad.toml"),
              "phantom2", "q1", "planar-morbidi2021", "courtyard", "poles", str(d)]
    outputs = [str(d / "out.csv"), str(d / "o" / "x.json"), str(d / "x.plan"), str(d),
               "/proc/forbidden/x.csv"]
    return dict(plan=plan, inputs=inputs, outputs=outputs, dir=d)


def _values(action, files) -> st.SearchStrategy:
    """One value for ``action``: its choices, a path, an obstacle word, or a number."""
    dest = action.dest
    pools = []
    if action.choices:
        pools.append(st.sampled_from(list(action.choices)))
    if dest in ("out", "csv", "figure", "html"):
        pools.append(st.sampled_from(files["outputs"]))
    elif dest in ("result", "vehicle", "scene"):
        pools.append(st.sampled_from(files["inputs"]))
    elif dest == "obstacle":
        pools.append(st.sampled_from(["sphere", "box", "cylinder", "cone"]))
    elif dest == "state_bound":
        pools.append(st.sampled_from(["vx", "z", "psi", "w1", "nope"]))
    elif dest == "param":
        pools.append(st.sampled_from(["mass", "max-rotor-speed", "max-rotor-accel", "x"]))
    elif dest == "paper":
        pools.append(st.sampled_from(["morbidi2016", "morbidi2021", "ganchaudhuri", "x"]))
    pools.append(NUMBER)
    return st.one_of(*pools)


def _count(action) -> st.SearchStrategy:
    """How many values: the action's nargs, and sometimes one too few or too many."""
    n = action.nargs
    if n == 0:
        return st.just(0)
    if n is None:
        base = 1
    elif isinstance(n, int):
        base = n
    elif n == "?":
        return st.integers(0, 1)
    else:  # "+" or "*"
        return st.integers(0 if n == "*" else 1, 7) | st.just(0)
    return st.sampled_from([base, base, base, base - 1, base + 1])


@functools.lru_cache(maxsize=None)
def _subparsers():
    from drake_energy.cli.app import _parser
    parser = _parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, sub.choices


@st.composite
def _argv(draw, command, files):
    """A command line for ``command`` drawn from its parser."""
    _, subs = _subparsers()
    actions = [a for a in subs[command]._actions
               if not isinstance(a, (argparse._HelpAction, argparse._VersionAction))]
    argv = [command]
    for a in actions:
        if not a.option_strings:  # positional: (nearly) always given
            k = draw(_count(a)) if draw(st.integers(0, 9)) == 0 else max(
                1 if a.nargs in (None, "+") else 0, 1 if a.nargs == "?" else 0)
            argv += [draw(_values(a, files)) for _ in range(k)]
    options = [a for a in actions if a.option_strings]
    chosen = draw(st.lists(st.sampled_from(options), max_size=6, unique_by=id)) if options else []
    for a in chosen:
        for _ in range(2 if a.dest in ("via", "obstacle") and draw(st.booleans()) else 1):
            argv.append(a.option_strings[-1])
            argv += [draw(_values(a, files)) for _ in range(draw(_count(a)))]
    return argv


def _one_line(text: str) -> bool:
    lines = [line for line in text.splitlines() if line.strip() and not line.startswith("  ")]
    return len(lines) == 1


def accepted_or_refused(argv, *, run: bool = False) -> int:
    """Parse ``argv`` and check it (and, with ``run``, run it in process): the exit code,
    after asserting that a refusal is one line and nothing else escaped."""
    from drake_energy.cli import main
    from drake_energy.cli.app import BY_NAME
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        if run:
            try:
                code = main(argv)
            except SystemExit as e:
                code = e.code
        else:
            try:
                args = _subparsers()[0].parse_args(argv)
                BY_NAME[args.command].module.check(args)
                code = 0
            except SystemExit as e:
                code = e.code
            except InputError as e:  # as cli.main says it
                from drake_energy.cli.signals import one_line
                print(f"drake-energy: error: {one_line(str(e))}", file=sys.stderr)
                code = 2
    assert code in (0, 1, 2), (argv, code, err.getvalue())
    if code == 2:
        assert _one_line(err.getvalue()), (argv, err.getvalue())
    assert "Traceback" not in err.getvalue(), (argv, err.getvalue())
    return code


CHECKED = ["solve", "track", "export", "replay", "plot", "baseline", "sweep", "reproduce"]


@pytest.mark.parametrize("examples", tiers(10, 600))
@pytest.mark.parametrize("command", CHECKED)
def test_generated_arguments_are_accepted_or_refused_in_one_line(files, command, examples):
    run_property(lambda argv: accepted_or_refused(argv), _argv(command, files), examples)


@pytest.mark.parametrize("examples", tiers(5, 300))
@pytest.mark.parametrize("command", ["export", "vehicles"])
def test_generated_quick_commands_run_whole_to_0_or_2(files, command, examples):
    """``export`` and ``vehicles`` are quick: run whole, in process."""
    run_property(lambda argv: accepted_or_refused(argv, run=True), _argv(command, files),
                 examples)


@pytest.mark.parametrize("examples", tiers(2, 20))
def test_a_handful_of_generated_command_lines_in_a_real_process(files, examples):
    """Whole runs as a user starts them (the bound: 120 s each): exit 0, 1 or 2, one line
    for 2, never a traceback."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))

    def whole(argv):  # (in the scratch folder: plot's default --out is ".")
        out = subprocess.run([sys.executable, "-m", "drake_energy.cli", *argv],
                             cwd=files["dir"], env=env, capture_output=True, text=True,
                             timeout=300)
        assert out.returncode in (0, 1, 2), (argv, out.returncode, out.stderr)
        assert "Traceback" not in out.stderr, (argv, out.stderr)
        if out.returncode == 2:
            assert _one_line(out.stderr), (argv, out.stderr)

    commands = st.sampled_from(["export", "vehicles", "track", "solve", "plot"])
    # solve and track refused up front only (a --knots 0 among them): no solve is run
    strategy = commands.flatmap(lambda c: _argv(c, files).map(
        lambda a: a + (["--knots", "0"] if c == "solve" else ["--end-tol", "-1"]
                       if c == "track" else [])))
    run_property(whole, strategy, examples)


# -- files ---------------------------------------------------------------------------------
JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                 st.floats(allow_nan=True, allow_infinity=True),
                 st.sampled_from([1e300, -1e300, -1.0, 0.0, "", "x", "nan", [], {}, [1, 2],
                                  [math.nan, 0, 0], {"a": 1}]),
                 st.text(max_size=8), st.lists(st.floats(allow_nan=True), max_size=4))


def _paths(d, prefix=()):
    """Every key path into nested dicts (and lists of dicts) of ``d``."""
    if isinstance(d, dict):
        for k, v in d.items():
            yield (*prefix, k)
            yield from _paths(v, (*prefix, k))
    elif isinstance(d, list) and d and isinstance(d[0], (dict, list)):
        for i, v in enumerate(d[:3]):
            yield (*prefix, i)
            yield from _paths(v, (*prefix, i))


@st.composite
def _mutated(draw, doc):
    """``doc`` (a JSON/TOML document as dicts) with 1-3 mutations: a key dropped, a value
    replaced by junk, a list cut short or one of its entries junk."""
    d = json.loads(json.dumps(doc))
    paths = list(_paths(d))
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(paths))
        parent = d
        try:
            for p in path[:-1]:
                parent = parent[p]
            key = path[-1]
            value = parent[key]
        except (KeyError, IndexError, TypeError):
            continue
        op = draw(st.sampled_from(["drop", "junk", "junk", "cut", "entry"]))
        if op == "drop" and isinstance(parent, dict):
            del parent[key]
        elif op == "cut" and isinstance(value, list) and value:
            parent[key] = value[:draw(st.integers(0, len(value) - 1))]
        elif op == "entry" and isinstance(value, list) and value:
            i = draw(st.integers(0, len(value) - 1))
            value[i] = draw(JUNK)
        else:
            parent[key] = draw(JUNK)
    return d


def refused_with_input_error(read, doc) -> None:
    """``read(doc)`` accepts ``doc`` or raises InputError, which the CLI says in one line."""
    from drake_energy.cli.signals import one_line
    try:
        read(doc)
    except InputError as e:
        assert _one_line(f"drake-energy: error: {one_line(str(e))}"), str(e)


@pytest.mark.parametrize("examples", tiers(15, 1560))
def test_mutated_result_files_load_or_are_refused_and_export(files, examples):
    """A mutated result is refused naming a field, or loads and exports (0 or 2)."""
    from drake_energy.outputs.results import Result
    plan = json.loads(files["plan"].read_text())
    path, out = files["dir"] / "mutated.json", files["dir"] / "mutated.csv"

    def read(doc):
        path.write_text(json.dumps(doc))
        Result.load(path)  # InputError, or it loaded: then every command takes it
        accepted_or_refused(["export", str(path), "--out", str(out)], run=True)
        accepted_or_refused(["track", str(path), "--end-tol", "0.1"])

    run_property(lambda doc: refused_with_input_error(read, doc), _mutated(plan), examples)


def _toml(path) -> dict:
    return tomllib.loads(Path(path).read_text())


@pytest.mark.parametrize("examples", tiers(15, 1500))
def test_mutated_vehicle_files_load_or_are_refused(examples):
    from drake_energy.vehicles.files import (PRESETS, describe_vehicle, preset_path,
                                            vehicle_from_dict)
    docs = st.sampled_from([_toml(preset_path(p)) for p in PRESETS]).flatmap(_mutated)

    def read(doc):
        describe_vehicle(vehicle_from_dict(doc, file="fuzz.toml"))

    run_property(lambda doc: refused_with_input_error(read, doc), docs, examples)


@pytest.mark.parametrize("examples", tiers(15, 1520))
def test_mutated_scene_files_load_or_are_refused(examples):
    from drake_energy.problems.scene_files import _from_toml, scene_path
    docs = st.sampled_from([_toml(scene_path(s)) for s in ("courtyard", "poles")]).flatmap(
        _mutated)

    def read(doc):
        _from_toml(doc, "fuzz.toml").describe()

    run_property(lambda doc: refused_with_input_error(read, doc), docs, examples)


@pytest.mark.fuzz
def test_zz_the_fuzz_tier_says_how_many_inputs_it_tried(capsys):
    """(Runs last in the tier: the total of generated inputs tried.)"""
    with capsys.disabled():
        print(f"\nfuzz tier: {len(RAN)} generated inputs tried")
