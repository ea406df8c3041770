"""The ``drake-energy`` commands of the docs' pages, read from their code blocks (indented or
fenced), in page order: what ``tests/test_docs_commands.py`` runs from a fresh checkout.

A block line ``drake-energy ...`` (or ``$ drake-energy ...``) is a command; a trailing
backslash continues it on the next line, ``# ...`` is a comment, and a comment saying
``(exit N)`` gives the exit the page promises (0 otherwise).  In a ``$`` block, the lines
after a command up to the next one are its quoted output: each must be a line the command
prints, ``...`` standing for lines left out (alone on its line) or for any text inside a
line (a wall time).

    python3 tests/doc_commands.py            # every page's commands
    python3 tests/doc_commands.py --time     # run them (temp dirs): each one's wall and CPU time
"""

from __future__ import annotations

import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
EXIT = re.compile(r"\(exit (\d+)\)")


@dataclass(frozen=True)
class Command:
    """One documented command: its page, its text as printed, its arguments (after
    ``drake-energy``), the exit it promises and the output lines the page quotes."""

    page: str
    text: str
    args: tuple[str, ...]
    exit: int = 0
    quoted: tuple[str, ...] = field(default=())


def code_blocks(markdown: str) -> list[list[str]]:
    """The page's code blocks, each as its lines (indent removed): fenced (```) blocks and
    indented (4 spaces after a blank line, outside lists) ones."""
    blocks, lines, i = [], markdown.splitlines(), 0
    previous = ""
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("```"):
            indent = len(line) - len(line.lstrip())
            j = i + 1
            while j < len(lines) and not lines[j].lstrip().startswith("```"):
                j += 1
            blocks.append([x[indent:] for x in lines[i + 1:j]])
            i, previous = j + 1, "```"
            continue
        if line.startswith("    ") and previous.strip() == "":
            j = i
            while j < len(lines) and (lines[j].startswith("    ") or not lines[j].strip()):
                j += 1
            while j > i and not lines[j - 1].strip():
                j -= 1  # trailing blank lines are not the block's
            blocks.append([x[4:] for x in lines[i:j]])
            i, previous = j, lines[j - 1]
            continue
        previous = line
        i += 1
    return blocks


def _command(page: str, text: str, quoted: list[str]) -> Command:
    words = shlex.split(text, comments=True)
    comment = text.split(" #", 1)[1] if " #" in text else ""
    m = EXIT.search(comment)
    command = Command(page, text, tuple(words[1:]), 0, tuple(quoted))
    # a page's Ctrl-C quits a serving command: 130, as for any interrupted command
    code = int(m.group(1)) if m else 130 if serves(command) else 0
    return Command(page, text, command.args, code, tuple(quoted))


def commands(path: Path) -> list[Command]:
    """The ``drake-energy`` commands of one page, in order."""
    page = str(path.relative_to(DOCS))
    found: list[Command] = []
    for block in code_blocks(path.read_text()):
        pending, quoted, i = None, [], 0
        while i < len(block):
            line = block[i].strip()
            prompt = line.startswith("$ ")
            if prompt:
                line = line[2:]
            if line.startswith("drake-energy ") or line == "drake-energy":
                if pending is not None:
                    found.append(_command(page, pending, quoted))
                text = line
                # a continuation: the backslash ends the command's part before any comment
                while re.search(r"\\\s*(#.*)?$", text) and i + 1 < len(block):
                    head, _, tail = text.rpartition("\\")
                    i += 1
                    text = head.rstrip() + " " + block[i].strip() + (
                        "  " + tail.strip() if tail.strip() else "")
                pending, quoted = text, []
            elif pending is not None and block[i].strip() and not line.startswith("#"):
                quoted.append(block[i].rstrip())
            i += 1
        if pending is not None:
            found.append(_command(page, pending, quoted))
    return found


def matches(quoted: str, printed: str) -> bool:
    """Whether a printed line is the quoted one: equal but for the ends' spaces, an ``...``
    inside the quote standing for any text (a wall time, a tail left out)."""
    quoted, printed = quoted.strip(), printed.strip()
    if "..." not in quoted:
        return quoted == printed
    return re.fullmatch(".*".join(re.escape(part) for part in quoted.split("...")),
                        printed) is not None


def pages() -> list[Path]:
    """The docs' pages with commands (the generated CLI reference has none of its own)."""
    return [p for p in sorted(DOCS.rglob("*.md")) if commands(p)]


# the checkout's folders whose files the pages' commands take (the pages say "from the
# repository's root"): the public thrust-stand logs and the pages' example files
SHIPPED = ("tests/data", "docs/examples")


def checkout(tmp: Path) -> None:
    """Make ``tmp`` look like a fresh checkout's root for the commands' shipped inputs
    (:data:`SHIPPED`, linked from this tree's git-tracked folders), with nothing else in it."""
    for folder in SHIPPED:
        link = tmp / folder
        link.parent.mkdir(parents=True, exist_ok=True)
        if not link.exists():
            link.symlink_to(ROOT / folder, target_is_directory=True)


def environment() -> dict:
    """The environment a user's shell would give: this tree's package first, and none of the
    variables a test process may have set for itself (a plotting backend, quick modes)."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("MPLBACKEND", "DRAKE_ENERGY_QUICK", "COLUMNS")}
    env["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def serves(command: Command) -> bool:
    """A command that serves a page until Ctrl-C: the studio, a live replay."""
    name = command.args[0] if command.args else ""
    return name == "studio" or (name == "replay" and not {"--html", "--no-wait"} & set(
        command.args))


def run(command: Command, cwd: Path, timeout: float = 1800) -> subprocess.CompletedProcess:
    """``drake-energy ARGS`` as a user runs it, in ``cwd``.  A command that serves a page
    (:func:`serves`) is pressed Ctrl-C once it has printed its page's URL, as the pages say
    to quit it (exit 130); one that prints no URL within ``timeout`` is killed."""
    argv = [sys.executable, "-m", "drake_energy", *command.args]
    if not serves(command):
        return subprocess.run(argv, cwd=cwd, env=environment(), capture_output=True,
                              text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    with tempfile.TemporaryFile("w+") as out:
        proc = subprocess.Popen(argv, cwd=cwd, env=environment(), stdout=out,
                                stderr=subprocess.STDOUT, text=True, stdin=subprocess.DEVNULL)
        start = time.monotonic()
        try:
            while proc.poll() is None and time.monotonic() - start < timeout:
                out.seek(0)
                if "http://" in out.read():
                    proc.send_signal(signal.SIGINT)
                    break
                time.sleep(0.2)
            else:
                if proc.poll() is None:
                    raise subprocess.TimeoutExpired(argv, timeout)
            proc.wait(timeout=300)  # a hang guard: the page's command quits on Ctrl-C
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        out.seek(0)
        return subprocess.CompletedProcess(argv, proc.returncode, out.read(), "")


def _children_cpu() -> float:
    """The CPU time [s] of this process's finished children (a command's own work, which the
    machine's load does not inflate as it does the wall time)."""
    import resource
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


if __name__ == "__main__":
    timing = "--time" in sys.argv
    only = [a for a in sys.argv[1:] if not a.startswith("--")]
    for path in pages():
        if only and not any(o in str(path) for o in only):
            continue
        cmds = commands(path)
        print(f"== {path.relative_to(DOCS)} ({len(cmds)})", flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            checkout(Path(tmp))
            for c in cmds:
                if not timing:
                    print(f"  [{c.exit}] {shlex.join(c.args)}" +
                          (f"  ({len(c.quoted)} quoted lines)" if c.quoted else ""))
                    continue
                t0, cpu0 = time.perf_counter(), _children_cpu()
                try:
                    r = run(c, Path(tmp), timeout=900)
                    code = r.returncode
                    tail = (r.stderr.strip().splitlines() or [""])[-1][:150]
                except subprocess.TimeoutExpired:
                    code, tail = "timeout", ""
                print(f"  {time.perf_counter() - t0:7.1f} s wall {_children_cpu() - cpu0:6.1f} s"
                      f" CPU  exit {code}  {shlex.join(c.args)}"
                      + (f"\n      {tail}" if code != c.exit else ""), flush=True)
