"""Progress on stderr for long commands: the stage running now, said at least every 2 s.

Library code names its stages (``with progress.stage("verification: replaying the
flight"):``); nothing is printed unless a command turned the heartbeat on
(:func:`enable`, the CLI does), so notebooks and tests stay quiet.  Other progress lines
(the solver's iterations) call :func:`said`, so the heartbeat only fills the silences.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager

from . import session

_STACK: list = []  # (name, start) of the stages running, innermost last
_STATE = {"enabled": False, "last": 0.0, "every": 2.0, "open_line": False}
_LOCK = threading.Lock()


def enable(every: float = 2.0) -> None:
    """Say the running stage on stderr whenever nothing was said for ``every`` [s]."""
    with _LOCK:
        _STATE.update(every=every, last=time.perf_counter())
        if _STATE["enabled"]:
            return
        _STATE["enabled"] = True
    threading.Thread(target=_beat, name="drake_energy progress", daemon=True).start()


def said(open_line: bool = False) -> None:
    """A progress line was just printed (the heartbeat waits ``every`` seconds again);
    ``open_line``: it did not end its line (a progress bar), so the next message starts a
    new one."""
    _STATE["last"] = time.perf_counter()
    _STATE["open_line"] = open_line


def _newline() -> str:
    """"\n" if a progress bar left its line open, else ""."""
    if _STATE["open_line"]:
        _STATE["open_line"] = False
        return "\n"
    return ""


def note(text: str) -> None:
    """Say ``text`` on stderr now, if the heartbeat is on (a change of course a waiting
    user should know of, e.g. a solve started again)."""
    if _STATE["enabled"]:
        print(f"{_newline()}  {text}", file=sys.stderr, flush=True)
        said()


def checkpoint() -> None:
    """KeyboardInterrupt, in the main thread, once the command line's own token is
    cancelled (``session.interrupted``): called before work that must not follow a press
    (writing a result), since C code (IPOPT's callback, a C++ simulation) may have
    swallowed the press's own KeyboardInterrupt."""
    if threading.current_thread() is threading.main_thread() and session.interrupted():
        raise KeyboardInterrupt


@contextmanager
def stage(name: str):
    """The stage ``name`` runs inside this block (KeyboardInterrupt, in the main thread, once
    the command line's own token is cancelled: ``session.interrupted``; a background
    thread, the studio's solver, ends by its own token)."""
    checkpoint()
    _STACK.append((name, time.perf_counter()))
    try:
        yield
    finally:
        _STACK.pop()


def _beat() -> None:
    while True:
        time.sleep(0.2)
        now = time.perf_counter()
        if not _STACK or now - _STATE["last"] < _STATE["every"]:
            continue
        stack = list(_STACK)
        if not stack:
            continue
        names = " > ".join(name for name, _ in stack)  # the outer stages give the context
        print(f"{_newline()}  {names}: {now - stack[-1][1]:.1f} s so far", file=sys.stderr,
              flush=True)
        said()
