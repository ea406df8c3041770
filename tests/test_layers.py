"""The package's layers (DESIGN.md): every module imports only modules of its own layer or
below, so nothing reaches back up the chain, and the verification imports no solver."""

import ast
import importlib
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.fast

PACKAGE = Path(__file__).resolve().parents[1] / "drake_energy"
LAYERS = [
    {"core"},  # errors, progress, the lazy names: plain Python, no Drake
    {"vehicles"},  # parameters (frozen dataclasses), vehicle files and presets
    {"models"},  # the shared equations, the expression walker, models, LeafSystems
    {"performance"},  # steady flight (endurance, range); identification from stands
    {"problems"},  # declarations: boundary states, time modes, terms, the world
    {"outputs", "solvers"},  # results, replay, figures, exports; program solvers
    {"transcription"},  # programs from problems
    {"verification"},  # the independent checks
    {"methods"},  # other methods (indirect, thrust-torque)
    {"pipeline"},  # solve orchestration: the planner
    {"flight"},  # flying it (the MPC's re-plans hold a planner)
    {"apps"},  # studio, studies, routes, the papers' scenarios and reports
    {"cli", "__init__", "__main__"},  # the top
]
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}


def _package_of(path: Path) -> str:
    """The top-level name a file belongs to: its module, or the folder below the package
    it sits in (``solvers/translation.py`` is ``solvers``)."""
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else path.stem


def _imports(path: Path) -> set:
    """Top-level package modules (or folders) that ``path`` imports, by relative imports;
    imports within its own folder are its own business."""
    depth = len(path.relative_to(PACKAGE).parts) - 1  # folders below the package
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom) or not node.level:
            continue
        up = node.level - depth
        if up <= 0:  # within its own folder
            continue
        if node.module:
            out.add(node.module.split(".")[0])
        else:
            out.update(alias.name for alias in node.names)
    return out


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        yield _package_of(path), path


def test_every_module_has_a_layer():
    assert {name for name, _ in _modules()} <= set(LAYER)


@pytest.mark.parametrize("name, path", list(_modules()), ids=lambda v: str(v))
def test_imports_go_down_the_layers(name, path):
    for target in _imports(path):
        assert LAYER[target] <= LAYER[name], f"{path.name} imports {target} (a higher layer)"


def test_verification_imports_no_solver():
    paths = [p for name, p in _modules() if name == "verification"]
    assert paths
    for path in paths:
        assert not _imports(path) & {"solvers", "transcription", "methods", "pipeline"}


# What a problem term may use of the transcription: its placement vocabulary and the
# read-only facts the vocabulary is placed with (Transcription's docstring), never the
# Drake program (``prog``, ``mt``) or a private name.
PLACEMENT_FORBIDDEN = {"prog", "mt", "plant", "context", "templates"}


def _problem_files():
    return [p for name, p in _modules() if name == "problems"]


@pytest.mark.parametrize("path", _problem_files(), ids=lambda p: p.name)
def test_problems_import_no_transcription_machinery(path):
    """``problems/`` declares: nothing from Drake's planning or solver modules, nor from the
    transcription, even inside a function."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
            relative = node.level > 0
        elif isinstance(node, ast.Import):
            names, relative = [a.name for a in node.names], False
        else:
            continue
        for name in names:
            assert not name.startswith(("pydrake.planning", "pydrake.solvers")), (
                f"{path.name} imports {name}")
            assert not (relative and name.split(".")[0] in {"transcription", "solvers"}), (
                f"{path.name} imports the {name} machinery")


@pytest.mark.parametrize("path", _problem_files(), ids=lambda p: p.name)
def test_terms_place_rows_through_the_vocabulary(path):
    """Every ``tr.<name>`` in ``problems/`` is public and not the Drake program itself."""
    for node in ast.walk(ast.parse(path.read_text())):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id == "tr"):
            assert not node.attr.startswith("_") and node.attr not in PLACEMENT_FORBIDDEN, (
                f"{path.name}:{node.lineno} uses tr.{node.attr}")


def test_the_layer_checks_catch_a_term_writing_drake_rows(tmp_path):
    """The two checks above fail on the shape they forbid (a term reaching into the
    transcription), so they are not vacuous."""
    bad = tmp_path / "bad.py"
    bad.write_text("from pydrake.planning import DirectCollocation\n"
                   "def add_to(tr):\n    tr.prog.AddCost(tr._scale(1.0))\n")
    with pytest.raises(AssertionError):
        test_problems_import_no_transcription_machinery(bad)
    with pytest.raises(AssertionError):
        test_terms_place_rows_through_the_vocabulary(bad)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph() -> dict:
    """Module -> the package's modules it imports, anywhere in the file (function-local
    imports included), within its folder or not; ``from . import x`` imports module x."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        out = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1]
                                + ([node.module] if node.module else []))
            elif (node.module or "").startswith("drake_energy"):
                base = node.module
            else:
                continue
            subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules]
            targets = subs if node.module is None and subs else [base] + subs
            out.update(t for t in targets if t in modules and t != name)
        graph[name] = out
    return graph


def _cycles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle_not_even_inside_a_folder():
    """No two modules import each other, directly or round a loop, counting the imports
    inside functions (which the layer test above lets through within a folder)."""
    assert _cycles(_import_graph()) == []


def test_the_cycle_check_finds_a_cycle():
    graph = dict(_import_graph())
    graph["drake_energy.flight.lqr"] = graph["drake_energy.flight.lqr"] | {
        "drake_energy.flight.mpc"}  # mpc imports lqr: a loop
    assert ["drake_energy.flight.lqr", "drake_energy.flight.mpc"] in _cycles(graph)


@pytest.mark.parametrize("importer, imported", [("outputs/plots", "apps"),
                                               ("outputs/exports", "methods")])
def test_shared_names_live_below_their_users(importer, imported):
    """The sweep's parameter labels (params.SWEEP_PARAMETERS) and OCP-II's input units
    (models.quadrotor3d) sit below both their users, so a figure or an export does not
    import a study or a formulation for a table."""
    assert imported not in _imports(PACKAGE / f"{importer}.py")


def test_every_module_lives_in_a_folder():
    """The top floor holds only the package's front door (``__init__``, ``__main__``):
    every other module is in the folder of its layer."""
    loose = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert loose == ["__init__.py", "__main__.py"]


@pytest.mark.parametrize("folder", sorted({n for n, _ in _modules()} - {"__init__", "__main__"}))
def test_every_folder_says_what_it_may_import(folder):
    """Each folder's docstring opens with what it holds and, in brackets, its layer and what
    it may import; the layer named is the one this test enforces."""
    doc = ast.get_docstring(ast.parse((PACKAGE / folder / "__init__.py").read_text())) or ""
    first = doc.split("\n\n")[0]
    assert f"layer {LAYER[folder]}" in first, (folder, first)


def _problem_path():
    folder = str(PACKAGE.parent / "benchmarks")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return importlib.import_module("problem_path")


def test_the_problems_way_down_is_narrower_than_at_issue_39():
    """benchmarks/problem_path.py follows the problem from ``solve()`` down: at the commit
    issue 39 was filed against (8dfb92b) it passed 52 functions with 66 value returns; the
    issue asks for fewer returns, and a change that widens the way again fails here."""
    m = _problem_path().measure(PACKAGE.parent)
    assert m["stops"] <= 52 and m["value_returns"] < 66, m


def test_the_problem_path_walk_follows_a_call():
    """The walk itself: a function that hands the problem on is followed, one that does not
    is not (so the counts above can move)."""
    names = _problem_path().measure(PACKAGE.parent)["names"]
    assert "pipeline/planner.py:Planner.solve" in names
    assert "problems/routing.py:route" in names  # reached through the guesses
    assert not any(n.startswith("problems/routing.py:_search") for n in names)  # a query


MODULE_LINES, CLASS_LINES = 600, 250  # issue 39's limits


def test_no_module_over_600_lines_and_no_class_over_250():
    """A module is a room one reads whole, a class one idea: the sizes issue 39 set."""
    big = []
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text()
        if text.count("\n") > MODULE_LINES:
            big.append(f"{path.relative_to(PACKAGE)}: {text.count(chr(10))} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef) and node.end_lineno - node.lineno + 1 > CLASS_LINES:
                big.append(f"{path.relative_to(PACKAGE)}:{node.name}: "
                           f"{node.end_lineno - node.lineno + 1} lines")
    assert not big, big
