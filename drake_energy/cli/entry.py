"""``main``: one command run with Ctrl-C handled from its first line (``signals``), before
the command registry (``app``) and anything heavy are imported; the one line an interrupt or
a refusal says."""

from __future__ import annotations

import sys
import threading

from ..core.session import CancelToken
from .signals import (_NOTE, _PRESSED, _STOPPING, INTERRUPTED, NO_RESULT, _interrupt_now,
                      handled, one_line)


def main(argv=None) -> int:
    """Run one command: ``argv`` (default ``sys.argv[1:]``) parsed, checked, run; its exit
    code.  Ctrl-C is handled from this first line on, before the commands (and anything
    heavy) are imported: at any moment it ends with one line, "drake-energy: interrupted",
    and 130."""
    import signal
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, _interrupt_now) if main_thread else None
    _PRESSED.clear()
    _STOPPING.clear()
    _NOTE.clear()
    from ..core.errors import InputError
    try:
        # the command's own token: cancelled by Ctrl-C, the next stage begun raises
        with CancelToken(interrupts=True).running():
            from .app import run
            return run(argv, main_thread)
    except KeyboardInterrupt as e:
        return _interrupted(getattr(e, "note", None))  # core.errors.Interrupted has one
    except InputError as e:
        if _PRESSED.is_set():
            return _interrupted()
        print(f"drake-energy: error: {one_line(str(e))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception:
        if not _PRESSED.is_set():
            raise
        return _interrupted()  # see _PRESSED
    finally:
        if previous is not None:
            # the program ends after main (argv None): further presses are ignored, so
            # none lands in the interpreter's shutdown; a caller in Python gets its own back
            signal.signal(signal.SIGINT, signal.SIG_IGN if argv is None else previous)
        if _PRESSED.is_set():  # the interrupt ends here, with 130: not by the signal
            handled()


def _interrupted(stopped: str | None = None) -> int:
    """Say "interrupted" once and return 130 (further presses ignored meanwhile); with what
    the press ``stopped`` (``core.errors.Interrupted``'s note: a result exists, so the
    command's "no result yet" would be false and gives way to it)."""
    import signal
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    said = [stopped] if stopped else []
    if _NOTE:
        said.append(_NOTE[0].removeprefix(NO_RESULT) if stopped else _NOTE[0])
    note = f" ({'; '.join(said)})" if said else ""
    _NOTE.clear()
    print(f"\ndrake-energy: interrupted{note}", file=sys.stderr, flush=True)
    return INTERRUPTED
