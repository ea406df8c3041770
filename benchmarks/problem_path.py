"""The problem's way from ``solve()`` down (issue 39): which functions a problem passes
through, in how many modules, with how many value returns.

A static walk of the package's source (no import, no solve): start at
``pipeline/solve.py:solve`` with its ``problem`` parameter; in each function reached,
every call that passes the tracked name (or ``self.problem`` inside a method reached from
a constructor) as an argument is followed to the function it names (a method's call
``self.f(...)`` that passes no problem to its class's ``f``, which holds ``self.problem``
too; a call ``Cls.f(...)`` to ``Cls``'s own ``f``, a class call to its ``__init__`` and
then its ``solve``; a bare name preferably to ``pipeline/`` or ``methods/``, never to
``cli/``, ``apps/`` or ``flight/``). A *stop* is each function reached; its *value
returns* are its ``return`` statements that return a value. Fewer stops and returns: a
narrower way down.

    python3 benchmarks/problem_path.py [REPO] [--list]

REPO defaults to this checkout (a checkout of an older commit measures that commit, e.g.
``git archive COMMIT drake_energy | tar -x -C /tmp/old``).
"""

from __future__ import annotations

import argparse
import ast
from pathlib import Path

EXCLUDED = ("cli", "apps", "flight")
PREFERRED = ("pipeline", "methods")


def _index(root: Path):
    defs, classes = {}, set()
    for p in sorted(root.rglob("*.py")):
        tree = ast.parse(p.read_text())
        mod = str(p.relative_to(root))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                classes.add(node.name)
                for f in node.body:
                    if isinstance(f, ast.FunctionDef):
                        defs.setdefault(f.name, []).append((mod, f, node.name))
        for f in tree.body:
            if isinstance(f, ast.FunctionDef):
                defs.setdefault(f.name, []).append((mod, f, None))
    return defs, classes


def _aliases(f: ast.FunctionDef, pname: str) -> set:
    """The names that hold the problem in ``f``: ``pname``, and ``x = self.problem``."""
    names = {pname}
    if pname != "self.problem":
        return names
    for node in ast.walk(f):
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            t, v = node.targets[0], node.value
            pairs = zip(t.elts, v.elts) if isinstance(t, ast.Tuple) and isinstance(
                v, ast.Tuple) else [(t, v)]
            for a, b in pairs:
                if isinstance(a, ast.Name) and isinstance(b, ast.Attribute) \
                        and b.attr == "problem":
                    names.add(a.id)
    return names


def walk(root: Path) -> list:
    """The stops (module, function, class) from ``pipeline/solve.py:solve``."""
    defs, classes = _index(root)
    seen, stops = set(), []

    def visit(mod, f, cls, pname):
        if (mod, f.name, cls) in seen:
            return
        seen.add((mod, f.name, cls))
        stops.append((mod, f, cls))
        names = _aliases(f, pname)

        def holds(a):
            return (isinstance(a, ast.Name) and a.id in names) or (
                isinstance(a, ast.Attribute) and a.attr == "problem"
                and pname == "self.problem")

        for node in ast.walk(f):
            if not isinstance(node, ast.Call):
                continue
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", None)
            hits = [i for i, a in enumerate(node.args) if holds(a)]
            kws = [k.arg for k in node.keywords if holds(k.value)]
            if pname == "self.problem" and not (hits or kws) and isinstance(
                    fn, ast.Attribute) and getattr(fn.value, "id", None) == "self":
                for d in defs.get(fn.attr, []):  # the object holds the problem
                    if d[2] == cls and d[0] == mod:
                        visit(*d, "self.problem")
            if name is None or not (hits or kws):
                continue
            if isinstance(fn, ast.Attribute) and isinstance(fn.value, ast.Name) \
                    and fn.value.id in classes:
                cands = [d for d in defs.get(name, []) if d[2] == fn.value.id]
            elif name in classes:
                cands = [d for d in defs.get("__init__", []) if d[2] == name]
            else:
                ds = defs.get(name, [])
                cands = [d for d in ds if d[0].startswith(PREFERRED)] or [
                    d for d in ds if not d[0].startswith(EXCLUDED)]
            for m2, f2, c2 in cands:
                args = [x.arg for x in f2.args.posonlyargs + f2.args.args]
                kwonly = [x.arg for x in f2.args.kwonlyargs]
                off = 1 if c2 and args and args[0] in ("self", "cls") else 0
                for i in hits:
                    if i + off < len(args):
                        visit(m2, f2, c2, args[i + off])
                if c2 and f2.name == "__init__":
                    for g in defs.get("solve", []):
                        if g[2] == c2:
                            visit(*g, "self.problem")
                for kw in kws:
                    if kw in args or kw in kwonly:
                        visit(m2, f2, c2, kw)

    start = next(d for d in defs["solve"] if d[0] == "pipeline/solve.py" and d[2] is None)
    visit(*start, "problem")
    return stops


def measure(repo: Path) -> dict:
    stops = walk(repo / "drake_energy")
    returns = sum(isinstance(n, ast.Return) and n.value is not None
                  for _, f, _ in stops for n in ast.walk(f))
    return dict(stops=len(stops), modules=len({m for m, _, _ in stops}),
                value_returns=returns,
                names=[f"{m}:{c + '.' if c else ''}{f.name}" for m, f, c in stops])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("repo", nargs="?", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--list", action="store_true", help="print every stop")
    a = ap.parse_args()
    m = measure(Path(a.repo))
    print(f"{m['stops']} stops in {m['modules']} modules, {m['value_returns']} value returns")
    if a.list:
        print("\n".join("  " + n for n in m["names"]))


if __name__ == "__main__":
    main()
