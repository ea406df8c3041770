"""Ctrl-C, handled from the first line of ``cli.main`` (``cli.entry``) on: the handlers
and the press they record.  Imports nothing heavy (a handler must never load pydrake), nor
any other module of the command line, so that it is installed before anything else is
imported."""

from __future__ import annotations

import sys
import threading

INTERRUPTED = 130  # the shell's exit code for Ctrl-C


# Set by Ctrl-C.  Raised inside C extension code, the KeyboardInterrupt can come out as
# another exception: CasADi's wrappers returned None or an SX with it pending, or reported
# "Wrong number or type of arguments" (track, Ctrl-C during the gains: 3 of 8 presses died
# with a TypeError, an AttributeError or a NotImplementedError); raised while an extension
# module initialises (pydrake, during the imports), it leaves the module half made and the
# import fails with "ImportError: initialization failed".  After a press, any exception is
# the interrupt.
_PRESSED = threading.Event()
# Set by a first Ctrl-C that lets the running solves return their last iterate
_STOPPING = threading.Event()
# what the interrupt line adds, while it is true (a command's "nothing written to --out")
_NOTE: list = []
# how a command's note begins while no result exists (dropped when the press's own
# exception says that one does: core.errors.Interrupted)
NO_RESULT = "no result yet: "


def say_on_interrupt(text: str | None) -> None:
    """Until called again, an interrupt's line ends with ``text`` (None: nothing)."""
    _NOTE[:] = [text] if text else []


def _session():
    """The session module (``core.session``: the registry of running cancel tokens) if it
    is loaded, else None: the handlers never import (a signal handler must not load
    pydrake; nothing runs a solve before the module is loaded)."""
    return sys.modules.get("drake_energy.core.session")


def _interrupt_now(signum, frame):
    """Ctrl-C in a command that is not stoppable, or before the command runs: stop at
    once.  Should the KeyboardInterrupt be swallowed by C code (raised in an IPOPT
    callback), the running planners' IPOPT stops at its next iteration and the next stage
    to begin raises it again (the command's own token: ``entry.main``)."""
    _PRESSED.set()
    _cancel()
    raise KeyboardInterrupt


def _cancel() -> None:
    """Cancel every running token: the planners' and the command's own."""
    session = _session()
    if session is not None:
        session.cancel_all()


def _on_interrupt(signum, frame):
    """Ctrl-C while IPOPT iterates: the running planners stop after the current iteration
    and keep their last iterate (written to --out, marked unconverged); anywhere else
    (building the program, a pre-solve's bookkeeping, the verification's replay), or a
    second Ctrl-C: stop at once."""
    _PRESSED.set()
    session = _session()
    if session is None or _STOPPING.is_set() or not session.solving():
        _cancel()
        raise KeyboardInterrupt
    _STOPPING.set()
    session.cancel_all(sessions_only=True)
    print("\ndrake-energy: stopping after the current iteration (Ctrl-C again to abort)",
          file=sys.stderr, flush=True)


def pressed() -> bool:
    """Whether Ctrl-C was pressed in this command: a loop that serves until Ctrl-C waits on
    this too, since C code may swallow the KeyboardInterrupt (an extension module's import,
    a C++ simulation) and the press would be lost."""
    return _PRESSED.is_set()


def handled() -> None:
    """Tell CPython that the interrupt was handled.  A KeyboardInterrupt that passed
    through C code running Python source (``PyRun_String``: pybind11's ``py::exec``, as an
    extension module's initialisation may run) sets CPython's
    ``_Py_UnhandledKeyboardInterrupt``, which is never cleared; under ``python -m`` the
    process then ends by re-raising SIGINT on itself after ``main`` returned 130: it
    printed "interrupted" and died by the signal (exit -2; issue 40, 3 of 30 presses in the
    first second of ``replay``).  Cleared here; nothing where the flag does not exist."""
    try:
        import ctypes
        ctypes.c_int.in_dll(ctypes.pythonapi, "_Py_UnhandledKeyboardInterrupt").value = 0
    except (ImportError, AttributeError, ValueError, OSError):
        pass


def one_line(text: str) -> str:
    """``text`` on one line: a message quotes what the user gave, which may hold line
    breaks (a file's string field)."""
    return " ".join(text.splitlines())
