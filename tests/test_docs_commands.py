"""Every ``drake-energy`` command in the docs' code blocks runs from a fresh checkout: page by
page, in order, in an empty directory holding only the checkout's shipped inputs
(``tests/data``, ``docs/examples``) and the files the page's earlier commands wrote, in a
user's environment (no variable a test process set for itself).  Each exits as the page
says (0; 130 for a page served until Ctrl-C, pressed once its URL is printed), and every
output line a page quotes (a ``$`` block) is a line the command prints.

The default run leaves out the commands listed in :data:`SLOW` (each with its reason), and
runs a command that two pages give identically once; the slow tier (``-m slow``) runs every
command of the pages that have a slow one.  ``tests/doc_commands.py`` reads
the pages (``python3 tests/doc_commands.py --time`` runs them all and prints their times).
"""

import shlex
from pathlib import Path

import pytest

import doc_commands as dc

PAGES = dc.pages()

# The commands the default run leaves out, by their arguments: each takes more than 5 s of
# CPU (20-75 s of wall time at load 6-12 on this 2-core machine; measured with
# `python3 tests/doc_commands.py --time`, which gives both).  A command that takes a file one
# of them writes is left out with it.
SLOW = {
    "solve --scene poles --goal 10 0 2 --free-time --max-rotor-accel 1000":
        "two candidate routes on two worker processes: 8.9 s CPU, 32-81 s wall (minutes in "
        "issue 40's trial, item 1)",
    "reproduce morbidi2021 --out rep":
        "Table II's 15 cases, direct and indirect, on the worker processes: 27-31 s CPU",
    "solve --vehicle planar-morbidi2021 --free-time --no-regen":
        "300 + 211 IPOPT iterations: 7.4 s CPU",
    "solve --vehicle q1 --goal 40 30 20 --free-time --inputs thrust-torque --knots 61":
        "412 IPOPT iterations: 5.1 s CPU",
    "sweep --vehicle q1 --goal 0 0 25 --goal 40 30 20 --param max-rotor-speed --values 950 "
    "1000 1047.19 --out sweep.csv --figure sweep.png":
        "six free-time solves: 5.9 s CPU",
    "track s1.json --wind 3 0 0 --mass-error 1.1 --baseline":
        "the flight and the sliding-mode baseline's: 7.5 s CPU",
    "track s1.json --wind 3 0 0 --mass-error 1.1 --baseline --out t.json":
        "the flight and the sliding-mode baseline's: 6.2 s CPU",
    "track s1.json --gusts 1 --monte-carlo 4 --workers 2 --csv mc.csv --figure mc.png":
        "four flights on two workers: 7.4 s CPU",
    "track s1.json --gusts 0.5 --mass-spread 0.05 --monte-carlo 6 --csv mc.csv":
        "six flights on two workers: 9.0 s CPU",
    "track s1.json --controller mpc --estimate-wind --wind 3 0 0 --mass-error 1.1 --baseline "
    "--out m.json":
        "37 re-plans and the baseline's flight: 12.5 s CPU",
}
_S3 = ("solve --goal 4 5 6 --goal-yaw 0.7853981634 --energy-budget 22000 --eta 1 "
       "--max-rotor-accel 1000 --knots 61 --floor none")
SLOW.update({  # scenario 3 with and without a headroom (docs/how-to/closed-loop.md)
    f"{_S3} --out s3.json": "scenario 3 on 61 knots, riding its limits: a budget solve",
    "track s3.json": "a 13 s flight that leaves its tube",
    f"{_S3} --headroom 10 --out s3h.json": "scenario 3 on 61 knots with a headroom",
    "track s3h.json": "the 16 s flight's TVLQR gains and simulation",
    "track s3h.json --controller mpc": "29 budget re-plans on 31 knots (tests/test_headroom.py "
                                       "flies the same in its slow test: about 2 min with TVLQR)",
})


def _outcome(command: dc.Command, run) -> list[str]:
    """What is wrong with one command's run: its exit, and each quoted line it did not print
    (in order; ``...`` stands for lines left out, and a quote without one is all of it)."""
    problems = []
    if run.returncode != command.exit:
        tail = "\n".join((run.stderr or run.stdout).strip().splitlines()[-5:])
        problems.append(f"exit {run.returncode}, the page says {command.exit}:\n{tail}")
    if command.quoted:
        printed = [line for line in run.stdout.splitlines() if line.strip()]
        quoted = [q.strip() for q in command.quoted]
        if "..." not in quoted and (len(printed) != len(quoted)
                                    or not all(map(dc.matches, quoted, printed))):
            problems.append("prints\n" + run.stdout + "where the page quotes\n"
                            + "\n".join(command.quoted))
        rest = iter(printed)
        for line in (q for q in quoted if q != "..."):
            if not any(dc.matches(line, p) for p in rest):
                problems.append(f"does not print the quoted line (in order): {line}")
                break
    return problems


def _written(command: dc.Command) -> set:
    """The files a command writes (the values of its output flags)."""
    return {b for a, b in zip(command.args, command.args[1:])
            if a in ("--out", "--csv", "--figure", "--html")}


def _repeats(page: Path) -> set:
    """The commands of ``page`` that an earlier page runs identically, that quote no output
    here and whose files no later command of ``page`` takes: the default run runs each once."""
    earlier = {c.args for p in PAGES[:PAGES.index(page)] for c in dc.commands(p)}
    cmds = dc.commands(page)
    return {" ".join(c.args) for i, c in enumerate(cmds) if c.args in earlier and not c.quoted
            and not _written(c) & {a for later in cmds[i + 1:] for a in later.args}}


def _run_page(page: Path, tmp_path: Path, skip: set) -> None:
    dc.checkout(tmp_path)
    failures, missing = [], set()  # the files that the commands left out would write
    for command in dc.commands(page):
        if " ".join(command.args) in skip or missing & set(command.args):
            missing |= _written(command)
            continue
        run = dc.run(command, tmp_path)
        failures += [f"{page.name}: drake-energy {shlex.join(command.args)}: {p}"
                     for p in _outcome(command, run)]
    assert not failures, "\n\n".join(failures)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(dc.DOCS)))
def test_the_pages_commands_run_from_a_fresh_checkout(page, tmp_path):
    _run_page(page, tmp_path, set(SLOW) | _repeats(page))


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if any(
    " ".join(c.args) in SLOW for c in dc.commands(p))], ids=lambda p: str(p.relative_to(dc.DOCS)))
def test_the_pages_commands_run_from_a_fresh_checkout_slow_ones_too(page, tmp_path):
    _run_page(page, tmp_path, set())


@pytest.mark.fast
def test_the_pages_commands_are_whole_commands():
    """What the runs above rely on: the pages hold commands (not a placeholder like ``...`` or
    an optional ``[--flag]``), every SLOW entry is still on a page, and the files a page's
    commands take are shipped or written by an earlier command of the page."""
    found = [c for p in PAGES for c in dc.commands(p)]
    assert len(found) >= 50
    texts = {" ".join(c.args) for c in found}
    assert set(SLOW) <= texts, set(SLOW) - texts
    for c in found:
        assert c.args and not any(a == "..." or a.startswith("[") for a in c.args), c.text
    for page in PAGES:
        written: set[str] = set()
        for c in dc.commands(page):
            for a in c.args:
                if a.endswith((".json", ".toml", ".csv")) and "=" not in a:
                    previous = c.args[c.args.index(a) - 1]
                    if previous in ("--out", "--csv"):
                        written.add(a)
                    elif not (a in written or a.startswith(dc.SHIPPED)):
                        pytest.fail(f"{page.name}: {c.text}: {a} is neither shipped nor "
                                    "written by an earlier command of the page")
