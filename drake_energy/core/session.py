"""A planning session's cancel token and its budget, and the registry of the running tokens.

A :class:`CancelToken` belongs to one session (a planner and the solves it runs): its
:meth:`~CancelToken.cancel` stops that session's running IPOPT after its current iteration
and its loops before their next solve, and nothing else.  The registry is the command
line's one process-wide action: Ctrl-C cancels every token running (:func:`cancel_all`).
"""

from __future__ import annotations

import threading
import time
from contextlib import contextmanager

_RUNNING: dict = {}  # token -> how many runs of it are under way (the registry)
_LOCK = threading.Lock()


class CancelToken:
    """Cancellation of one session: :meth:`cancel` (from any thread), :attr:`cancelled`,
    :attr:`solving` (a backend iterates for it now), and :meth:`running` (a context in
    which the token is in the registry the command line's Ctrl-C cancels).

    ``interrupts``: a cancelled token of this kind, while running, makes the next progress
    stage begun in the main thread raise KeyboardInterrupt (the command line's own token: a
    KeyboardInterrupt raised inside C extension code can be swallowed there, and the work
    would run on to its end).
    """

    def __init__(self, *, interrupts: bool = False):
        self._cancelled = threading.Event()
        self._solving = 0
        self.interrupts = interrupts

    def cancel(self) -> None:
        """Stop this session's solves soon (a running IPOPT after its iteration)."""
        self._cancelled.set()

    @property
    def cancelled(self) -> bool:
        return self._cancelled.is_set()

    @property
    def solving(self) -> bool:
        """Whether a solver iterates for this token now (a Ctrl-C then stops it gracefully,
        keeping its last iterate)."""
        return self._solving > 0

    @contextmanager
    def solving_now(self):
        """A context in which :attr:`solving` is true (a backend's solver call)."""
        with _LOCK:
            self._solving += 1
        try:
            yield self
        finally:
            with _LOCK:
                self._solving -= 1

    @contextmanager
    def running(self):
        """A context in which this token is in the registry (runs may nest)."""
        with _LOCK:
            _RUNNING[self] = _RUNNING.get(self, 0) + 1
        try:
            yield self
        finally:
            with _LOCK:
                _RUNNING[self] -= 1
                if not _RUNNING[self]:
                    del _RUNNING[self]


def running() -> list:
    """The tokens running in the process now."""
    with _LOCK:
        return list(_RUNNING)


def cancel_all(*, sessions_only: bool = False) -> None:
    """Cancel every running token (the command line's Ctrl-C); ``sessions_only``: not the
    tokens that interrupt (a first Ctrl-C that lets the solves return their iterate)."""
    for token in running():
        if not (sessions_only and token.interrupts):
            token.cancel()


def solving() -> bool:
    """Whether a solver iterates for a running token now."""
    return any(t.solving for t in running())


def interrupted() -> bool:
    """Whether a running token that interrupts was cancelled (see :class:`CancelToken`)."""
    return any(t.interrupts and t.cancelled for t in running())


class Budget:
    """What a session may spend over all its solves (retries, coarse meshes, the ladder,
    the mesh refinement, nested solves): ``iterations`` solver iterations in all (None: no
    total, only each solve's own cap) and ``seconds`` of wall time from the budget's
    creation (None: none; the user's ``--time-limit``, the only clock a result may depend
    on).  ``deadline``: the end on ``time.monotonic()``'s clock instead of ``seconds`` (a
    route candidate's worker shares its command's end: the clock is the host's, the same
    in every process).  :meth:`limit` caps a solve's options at what is left;
    :meth:`spend` counts a solve's iterations; :attr:`reached` names the budget spent."""

    def __init__(self, iterations: int | None = None, seconds: float | None = None, *,
                 deadline: float | None = None):
        self.iterations = iterations
        self.deadline = (deadline if deadline is not None else
                         None if seconds is None else time.monotonic() + float(seconds))
        self.spent, self.solves = 0, 0
        self.each: list = []  # each solve's iterations, in the order they ran
        self._lock = threading.Lock()

    def remaining_iterations(self) -> int | None:
        return None if self.iterations is None else max(0, self.iterations - self.spent)

    def remaining_s(self) -> float | None:
        return None if self.deadline is None else max(0.0, self.deadline - time.monotonic())

    @property
    def reached(self) -> str | None:
        """"iterations" or "time" once that budget is spent, else None."""
        if self.remaining_iterations() == 0:
            return "iterations"
        if self.remaining_s() == 0.0:
            return "time"
        return None

    def limit(self, options):
        """``options`` (a SolveOptions) with its iteration cap and wall time at most what is
        left (a spent budget: 0 iterations, 1 ms, so that the solver returns its start
        with the limit's status)."""
        from dataclasses import replace  # here: the command line imports this module
        # before its Ctrl-C handler is installed, so it stays light (dataclasses: 26 ms)
        changes = {}
        n = self.remaining_iterations()
        if n is not None and n < options.max_iterations:
            changes["max_iterations"] = n
        s = self.remaining_s()
        if s is not None:
            changes["time_limit_s"] = max(s, 1e-3)
        return replace(options, **changes) if changes else options

    def spend(self, iterations) -> None:
        with self._lock:
            self.spent += int(iterations or 0)
            self.solves += 1
            self.each.append(int(iterations or 0))
