"""``drake-energy plot``: a result's figures as PNG files in a folder."""

from __future__ import annotations

from .common import _writable, save_figure

# what an --out that names one image ends with: plot writes several, into a folder
IMAGE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def add_arguments(p) -> None:
    """The ``plot`` command's arguments."""
    p.add_argument("result", help="result JSON written by drake-energy solve --out")
    p.add_argument("--out", default=".", help="the folder the PNG files go to (made if "
                   "missing), named after RESULT: RESULT_states.png, RESULT_path.png, and "
                   "RESULT_top.png, _convergence.png, _tracking.png where they apply (RESULT "
                   "without .json, and without .result: X.result.json gives X_states.png)")


def figure_stem(result_file: str) -> str:
    """What a result file's figures are named after: its name without ``.json``, and without
    ``.result`` too (the benchmark's ``flip.result.json`` beside its ``flip.json`` gives
    ``flip_states.png``, not ``flip.result_states.png``)."""
    from pathlib import Path
    stem = Path(result_file).stem
    return stem[:-len(".result")] if stem.endswith(".result") and stem != ".result" else stem


def figure_names(r, stem: str) -> list:
    """The files ``plot`` writes for result ``r`` (whose file is ``stem``.json), as
    (file name, what), without matplotlib."""
    from ..outputs.results import has_world
    names = [(f"{stem}_states.png", "states"), (f"{stem}_path.png", "path")]
    if has_world(r) and "y" in r.state_names:  # a 3D flight among obstacles: from above
        names.append((f"{stem}_top.png", "top"))
    if r.extra.get("history_J"):  # an indirect solve: its convergence (morbidi2021 Fig. 4a)
        names.append((f"{stem}_convergence.png", "convergence"))
    if isinstance(r.extra.get("planned"), dict):  # a tracked flight: planned vs flown
        names.append((f"{stem}_tracking.png", "tracking"))
    return names


def _folder(args, r):
    """--out as the folder, made; an --out that reads as an image file refused in one line
    (``plot`` writes several figures, each named after the result)."""
    from pathlib import Path

    from ..core.errors import InputError
    out = Path(args.out)
    if out.suffix.lower() in IMAGE_SUFFIXES and not out.is_dir():
        names = [n for n, _ in figure_names(r, figure_stem(args.result))]
        raise InputError(f"--out is a folder, not an image file: got {args.out}; plot writes "
                         f"{len(names)} figures into it ({', '.join(names)}): give a folder, "
                         f"e.g. --out {out.parent}")
    return _writable(args.out, "--out", directory=True)


def check(args) -> None:
    """The result file and --out, before matplotlib and pydrake load."""
    from ..outputs.results import Result
    _folder(args, Result.load(args.result))


def run(args) -> int:
    from ..outputs import plots
    from ..outputs.results import Result
    r = Result.load(args.result)
    out = _folder(args, r)
    draw = dict(states=plots.plot_histories, path=lambda r: plots.plot_path([r]),
                top=lambda r: plots.plot_top_view([r]), convergence=plots.plot_convergence,
                tracking=plots.plot_tracking)
    for name, what in figure_names(r, figure_stem(args.result)):
        save_figure(draw[what](r), out / name)
    return 0
