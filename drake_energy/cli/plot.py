"""``drake-energy plot``: a result's figures as PNG files."""

from __future__ import annotations

from .common import _writable, save_figure


def add_arguments(p) -> None:
    """The ``plot`` command's arguments."""
    p.add_argument("result", help="result JSON written by drake-energy solve --out")
    p.add_argument("--out", default=".", help="directory for the PNG files")


def check(args) -> None:
    """The result file, before matplotlib and pydrake load."""
    from ..outputs.results import Result
    Result.load(args.result)
    _writable(args.out, "--out", directory=True)


def run(args) -> int:
    from pathlib import Path

    from ..outputs.plots import (has_world, plot_convergence, plot_histories, plot_path,
                         plot_top_view)
    from ..outputs.results import Result
    r = Result.load(args.result)
    out = _writable(args.out, "--out", directory=True)
    stem = Path(args.result).stem
    figures = [(f"{stem}_states.png", plot_histories(r)), (f"{stem}_path.png", plot_path([r]))]
    if has_world(r) and "y" in r.state_names:  # a 3D flight among obstacles: from above
        figures.append((f"{stem}_top.png", plot_top_view([r])))
    if r.extra.get("history_J"):  # an indirect solve: its convergence (morbidi2021 Fig. 4a)
        figures.append((f"{stem}_convergence.png", plot_convergence(r)))
    if isinstance(r.extra.get("planned"), dict):  # a tracked flight: planned vs flown
        from ..outputs.plots import plot_tracking
        figures.append((f"{stem}_tracking.png", plot_tracking(r)))
    for name, fig in figures:
        save_figure(fig, out / name)
    return 0
