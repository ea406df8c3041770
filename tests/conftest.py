import os
import shutil

import pytest

from drake_energy.apps import scenarios
from drake_energy.pipeline import SolveOptions, solve


@pytest.fixture(scope="session")
def scenario1_result():
    """Scenario 1, [4, 5, 6], psi_f = pi/4, 101 knots, IPOPT (shared by several tests)."""
    return solve(scenarios.scenario1(), SolveOptions(knots=101))


@pytest.fixture(scope="session")
def scenario1_file(scenario1_result, tmp_path_factory):
    """:func:`scenario1_result` saved and loaded back: ``(result, path)``."""
    from drake_energy import Result
    assert scenario1_result.success
    path = tmp_path_factory.mktemp("scenario1") / "s1.json"
    scenario1_result.save(path)
    return Result.load(path), path


def message_lines(err: str) -> list:
    """stderr without the progress lines (indented: the solver's iterations and the
    heartbeat that names the running stage after 2 s of silence): what a user is told."""
    return [line for line in err.splitlines() if line.strip() and not line.startswith("  ")]


HEAVY_MODULES = ("pydrake", "casadi", "matplotlib", "scipy", "meshcat")

# a machine without a C compiler keeps the blocks uncompiled (solvers.compiled's fallback,
# tested on its own): the tests that compare compiled with uncompiled need one
NO_COMPILER = pytest.mark.skipif(
    shutil.which(os.environ.get("CC") or "cc") is None, reason="no C compiler ($CC, else cc)")


def fresh_cli_codes(cases: list) -> dict:
    """Each argument vector of ``cases`` through ``drake_energy.cli.main`` in one fresh
    interpreter (the repository's root as its folder): ``{"codes": [...], "heavy": [...]}``,
    each run's exit code (a parser's SystemExit included) and which of
    :data:`HEAVY_MODULES` the runs loaded."""
    import json
    import subprocess
    import sys
    from pathlib import Path
    script = f"""
import contextlib, io, json, sys
from drake_energy.cli import main
codes = []
for argv in {cases!r}:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            codes.append(main(argv))
        except SystemExit as e:
            codes.append(e.code)
heavy = [m for m in {HEAVY_MODULES!r} if m in sys.modules]
print(json.dumps(dict(codes=codes, heavy=heavy)))
"""
    out = subprocess.run([sys.executable, "-c", script], cwd=Path(__file__).resolve().parents[1],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])
