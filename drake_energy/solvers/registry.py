"""The solver backends by name, and :func:`solve_program`, which runs the one the options
name.  A new backend: a module with its ``solve`` function and one entry in ``BACKENDS``."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.solvers import MathematicalProgram

from ..core.errors import InputError
from . import drake, ipopt
from .expressions import Dynamics
from .result import ProgramResult


@dataclass(frozen=True)
class Backend:
    """A solver backend: ``name`` (the ``--solver`` value), ``title`` (for people),
    ``solve(prog, options, x0, dynamics, templates, *, cancel, progress, warm) ->
    ProgramResult`` and ``available()`` (usable on this machine).

    ``options`` is the solve's ``SolveOptions`` (``transcription``); a backend reads its
    solver fields: ``solver``, ``tol``, ``constr_viol_tol``, ``max_iterations``,
    ``mu_init``, ``mu_strategy``, ``acceptable``, ``time_limit_s``, ``print_level``,
    ``solver_options``.  ``x0`` is finite, one entry per decision variable.  Per solve:
    ``cancel`` a ``core.session.CancelToken`` (None: none), ``progress(stats) -> bool``
    called every iteration where the backend can (True stops the solve), ``warm`` a previous
    result's ``multipliers`` (IPOPT starts from them when they belong to a program of the
    same structure, cold otherwise).
    """

    name: str
    title: str
    solve: Callable[..., ProgramResult]
    available: Callable[[], bool] = lambda: True
    keeps: bool = False  # its solve takes ``kept`` (its translation kept with the program)


BACKENDS = {b.name: b for b in (
    Backend("ipopt", "IPOPT (CasADi, exact Hessian)", ipopt.solve,
            lambda: importlib.util.find_spec("casadi") is not None, keeps=True),
    Backend("drake-ipopt", "IPOPT (Drake, limited-memory Hessian)", drake.solve_ipopt),
    Backend("snopt", "SNOPT (Drake)", drake.solve_snopt, drake.snopt_available),
)}
SOLVERS = tuple(BACKENDS)
SOLVER_NAMES = {name: b.title for name, b in BACKENDS.items()}


def solve_program(prog: MathematicalProgram, options, *, dynamics: Dynamics | None = None,
                  templates=(), initial_guess: np.ndarray | None = None, cancel=None,
                  progress=None, warm=None, kept: dict | None = None) -> ProgramResult:
    """Solve ``prog`` with the backend and settings ``options`` (a SolveOptions) name, from
    ``initial_guess`` (default: the program's own; non-finite entries become 0); ``cancel``,
    ``progress`` and ``warm`` as :class:`Backend` says; ``kept``: a dict held with ``prog``
    where a backend that ``keeps`` leaves its translation for the next solve of it."""
    s = options
    x0 = prog.GetInitialGuess(prog.decision_variables()) if initial_guess is None \
        else np.asarray(initial_guess, float)
    x0 = np.where(np.isfinite(x0), x0, 0.0)
    if s.solver not in BACKENDS:
        raise InputError(f"solver (--solver) must be one of {', '.join(SOLVERS)}, got "
                         f"'{s.solver}'")
    backend = BACKENDS[s.solver]
    if not backend.available():
        raise InputError(f"{backend.title} is not available on this machine; "
                         "use --solver ipopt")
    more = dict(kept=kept) if backend.keeps and kept is not None else {}
    return backend.solve(prog, s, x0, dynamics, templates, cancel=cancel, progress=progress,
                         warm=warm, **more)
