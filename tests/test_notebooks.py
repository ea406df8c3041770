"""Notebooks run top to bottom (quick mode) with outputs cleared."""

import json
import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_top_to_bottom(path, monkeypatch):
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, "a notebook without code"
    for cell in code:
        assert cell.get("outputs") == [] and cell.get("execution_count") is None, \
            f"{path.name}: outputs are not cleared"
    monkeypatch.setenv("DRAKE_ENERGY_QUICK", "1")
    namespace = {"__name__": "__notebook__"}
    for i, cell in enumerate(code):
        source = "".join(cell["source"])
        exec(compile(source, f"{path.name}[cell {i}]", "exec"), namespace)  # noqa: S102
    import matplotlib.pyplot as plt
    plt.close("all")
    assert os.environ["DRAKE_ENERGY_QUICK"] == "1"
