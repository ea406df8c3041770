"""The exact-Hessian backend: a translated program (:mod:`.translation`) solved by CasADi's
IPOPT (MUMPS), one built solver per program structure (cached: a built solver is a pure
function of the structure and the options, so the cache is the process's); a solve's cancel
token (``core.session.CancelToken``) stops it after its current iteration;
:func:`translated_values` and :func:`translated_cost` compare the translation with Drake's
own evaluation."""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from contextlib import contextmanager, nullcontext

import numpy as np
from pydrake.solvers import MathematicalProgram, SolutionResult, Solve

from ..core.lru import LRU
from .expressions import Dynamics
from .result import ProgramResult
from .translation import _Translation

# (structure, IPOPT options) -> (solver, box, lock); a solver in use by one thread (its lock
# held) is not shared: another thread builds its own for that solve
_BUILT = LRU(16)
# structure -> the assembled NLP and its derivative functions (translation.build_nlp), shared
# by the solvers of one structure with different IPOPT options (a warm start's options, a
# re-plan's): assembling is most of a build (poles scene: 0.25 of 0.28 s), nlpsol the rest.
# CasADi functions are immutable and their evaluation is thread-safe, so solvers may share them
_NLPS = LRU(16)

_STATUS = {
    "Solve_Succeeded": SolutionResult.kSolutionFound,
    "Solved_To_Acceptable_Level": SolutionResult.kSolutionFound,
    "Infeasible_Problem_Detected": SolutionResult.kInfeasibleConstraints,
    "Maximum_Iterations_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_WallTime_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_CpuTime_Exceeded": SolutionResult.kIterationLimit,
    "Diverging_Iterates": SolutionResult.kUnbounded,
}

@contextmanager
def _stdout_to_stderr(on: bool):
    """IPOPT's log (C++ writes to file descriptor 1) to stderr, so --verbose does not mix it
    into the summary on stdout."""
    if not on:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def clear_cache() -> None:
    """Forget the built solvers (the next solve of every structure builds again)."""
    _BUILT.clear()
    _NLPS.clear()


# MUMPS without its scalings (the permuting one computed in every analysis, the row and
# column one in every factorization): on the programs of warm solves and re-plans, already
# scaled (transcription.scaling), the same iterations to 1e-13 for a fifth less of IPOPT's
# CPU time (DESIGN.md, "Measurements")
MUMPS_UNSCALED = (("ipopt.mumps_permuting_scaling", 0), ("ipopt.mumps_scaling", 0))
# IPOPT's warm start (a re-plan from the last one's multipliers): the given point and
# multipliers, pushed little off their bounds, a barrier near the converged one's, and the
# probing oracle for the barrier (cheaper per iteration than the default quality function,
# which dominates a warm solve of a few iterations: DESIGN.md, "Measurements")
WARM_OPTIONS = (("ipopt.warm_start_init_point", "yes"), ("ipopt.warm_start_bound_push", 1e-6),
                ("ipopt.warm_start_slack_bound_push", 1e-6),
                ("ipopt.warm_start_mult_bound_push", 1e-6), ("ipopt.mu_init", 1e-5),
                ("ipopt.mu_oracle", "probing")) + MUMPS_UNSCALED


def _ipopt_options(s, warm: bool = False) -> dict:
    """IPOPT's options from ``s`` (a SolveOptions; see ``registry.Backend``)."""
    o = {"ipopt.tol": s.tol, "ipopt.constr_viol_tol": s.constr_viol_tol,
         "ipopt.max_iter": int(s.max_iterations), "ipopt.print_level": int(s.print_level),
         "ipopt.mu_strategy": s.mu_strategy, "ipopt.linear_solver": "mumps",
         "ipopt.sb": "yes", "print_time": False}
    if not s.acceptable:  # no early stop at the acceptable level ...
        o["ipopt.acceptable_iter"] = 0
    # ... but where IPOPT cannot progress (tiny steps near a degenerate active set: an
    # obstacle corridor), it may end at this level, 100x its tolerance: KKT error 1e-6,
    # constraints 1e-6 (IPOPT's defaults, 1e-2 and 1e10 for the constraints and the dual,
    # say little).  The verification still decides the result.
    o.update({"ipopt.acceptable_tol": 100 * s.tol,
              "ipopt.acceptable_constr_viol_tol": 100 * s.constr_viol_tol,
              "ipopt.acceptable_dual_inf_tol": 1e-4, "ipopt.acceptable_compl_inf_tol": 1e-4})
    if s.mu_init is not None:
        o["ipopt.mu_init"] = s.mu_init
    if s.time_limit_s is not None:
        o["ipopt.max_wall_time"] = float(s.time_limit_s)
    if getattr(s, "objective_scale", 1.0) != 1.0:  # (the options' own, else a caller's)
        o["ipopt.obj_scaling_factor"] = float(s.objective_scale)
    for k, v in s.solver_options:
        o[k if "." in k else "ipopt." + k] = v
    if warm:
        o.update(WARM_OPTIONS)
    return o


def _drake_result(prog, x: np.ndarray, status, cost: float, kept: dict | None = None):
    """A real MathematicalProgramResult for ``prog`` holding ``x``: pydrake cannot register
    the decision variables of a fresh result, so a trivial program over the same variables
    (with the optimal cost as its constant) is solved and then given ``x``; with ``kept``
    (see :func:`solve`) that program is kept too, its constant set again."""
    constant = float(cost) if math.isfinite(cost) else 0.0
    entry = None if kept is None else kept.get("result_program")
    if entry is not None and entry[0] is prog:
        q, binding = entry[1], entry[2]
        if binding is not None:
            binding.evaluator().UpdateCoefficients(np.zeros(1), constant)
    else:
        q = MathematicalProgram()
        variables = prog.decision_variables()
        q.AddDecisionVariables(variables)
        binding = (q.AddLinearCost(np.zeros(1), constant, variables[:1])
                   if len(variables) else None)
        if kept is not None:
            kept["result_program"] = (prog, q, binding)
    r = Solve(q)
    r.set_x_val(np.asarray(x, float))
    r.set_solution_result(status)
    return r


def _iteration_callback(nx: int, ng: int, np_: int, box: list):
    """A CasADi iteration callback calling ``box[0](x, f, g)`` every IPOPT iteration; a
    True return stops the solve (IPOPT's User_Requested_Stop)."""
    import casadi as ca

    class Callback(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("drake_energy_iteration", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            sizes = dict(f=1, x=nx, lam_x=nx, g=ng, lam_g=ng, lam_p=np_)
            return ca.Sparsity.dense(sizes[name]) if name in sizes else ca.Sparsity(0, 0)

        def eval(self, arg):
            stop = box[0](arg[0], float(arg[1]), arg[2]) if box[0] else False
            return [1 if stop else 0]

    return Callback()


def _violation(g, lbg, ubg) -> float:
    """The largest violation of a constraint row by the values ``g`` (0: none)."""
    g = np.asarray(g).ravel()
    return float(np.max(np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0), initial=0.0))


class _Stats(dict):
    """One iteration's progress: ``iteration``, ``objective``, ``elapsed_s`` [s] and
    ``constraint_violation`` (the largest row violation), the last computed when first read
    (``stats["constraint_violation"]`` or ``stats.get``): a pass over every row that the
    hooks which only look for news (the studio's: every iteration) or print every few
    seconds (the CLI's) mostly do not need."""

    def __init__(self, violation, **known):
        super().__init__(**known)
        self._violation = violation

    def __missing__(self, key):
        if key != "constraint_violation":
            raise KeyError(key)
        value = self[key] = self._violation()
        return value

    def get(self, key, default=None):
        return self[key] if key in self or key == "constraint_violation" else default


def _watcher(cancel, progress, lbg, ubg, unscaled=lambda g: g):
    """The per-iteration function: stop when the token ``cancel`` is cancelled, report
    progress (:class:`_Stats`: iteration, objective, largest constraint violation in Drake's
    units, elapsed time [s]) to ``progress(stats)``, which may also return True to stop
    (``unscaled``: g in Drake's units, :meth:`~.translation._Translation.unscaled_rows`)."""
    start = time.perf_counter()
    count = [0]
    lbg, ubg = unscaled(np.asarray(lbg, float)), unscaled(np.asarray(ubg, float))

    def watch(x, f, g):
        count[0] += 1
        if cancel is not None and cancel.cancelled:
            return True
        if progress is None:
            return False
        return bool(progress(_Stats(lambda: _violation(unscaled(g), lbg, ubg),
                                    iteration=count[0], objective=f,
                                    elapsed_s=time.perf_counter() - start)))

    return watch


def _build(tr: _Translation, options: dict, structure: tuple | None = None):
    """A new nlpsol for ``tr`` with IPOPT's ``options``: ``(solver, box, lock)``, ``box[0]``
    the per-iteration function, ``lock`` held while a solve uses it; with ``structure`` (its
    key) the NLP assembled for that structure before is reused (:data:`_NLPS`)."""
    import casadi as ca
    if structure is None:
        nlp, derivatives = tr.build_nlp()
    else:
        (nlp, derivatives), _ = _NLPS.get(structure, tr.build_nlp)
    opts = dict(options, **derivatives)
    box = [None]
    callback = _iteration_callback(tr.n, nlp["g"].size1(), nlp["p"].size1(), box)
    opts["iteration_callback"] = callback
    box.append(callback)  # keep it alive with the solver
    return ca.nlpsol("drake_program", "ipopt", nlp, opts), box, threading.Lock()


def _built_solver(tr: _Translation, options: dict, structure: tuple):
    """The built solver for ``structure`` and IPOPT's ``options``, its lock acquired: from
    the cache, or built (and cached); returns ``(solver, box, lock, cached)``."""
    key = (structure, tuple(sorted(options.items())))
    entry, cached = _BUILT.get(key, lambda: _build(tr, options, structure))
    if not entry[2].acquire(blocking=False):  # another thread solves with it now
        entry, cached = _build(tr, options), False
        entry[2].acquire()
    return (*entry, cached)


def solve(prog: MathematicalProgram, s, x0: np.ndarray, dynamics: Dynamics | None = None,
          templates=(), *, cancel=None, progress=None, warm=None,
          kept: dict | None = None) -> ProgramResult:
    """IPOPT with the exact Hessian of the Lagrangian on the translated ``prog``, as the
    options ``s`` say (``registry.Backend`` names the arguments).  ``kept``: a dict the
    caller holds with ``prog``, where the translation is kept for the next solve of the
    same ``prog``, which only re-reads its bounding boxes (``Transcription.restart``: a
    re-plan's program, its start and end time set again)."""
    start = time.perf_counter()
    compiled = bool(getattr(s, "compiled", False))
    tr = None if kept is None else kept.get("translation")
    if tr is not None and tr.prog is prog and tr.compiled == compiled:
        tr.reread_boxes()
    else:
        tr = _Translation(prog, dynamics, templates, compiled)
        if kept is not None:
            kept["translation"] = tr
    structure = tr.structure_key()
    warm = warm if warm is not None and warm[0] == structure else None
    solver, box, lock, cached = _built_solver(tr, _ipopt_options(s, warm is not None),
                                              structure)
    try:
        lbg, ubg = tr.g_bounds()
        box[0] = _watcher(cancel, progress, lbg, ubg, tr.unscaled_rows)
        p = tr.parameters()
        build_seconds = time.perf_counter() - start
        t0 = time.perf_counter()
        args = dict(x0=np.clip(x0, tr.lbx, tr.ubx), p=p, lbx=tr.lbx, ubx=tr.ubx, lbg=lbg,
                    ubg=ubg)
        if warm is not None:
            args.update(lam_g0=warm[1], lam_x0=warm[2])
        with _stdout_to_stderr(s.print_level > 0), (
                cancel.solving_now() if cancel is not None else nullcontext()):
            sol = solver(**args)
        seconds = time.perf_counter() - t0
        stats = solver.stats()
    finally:
        box[0] = None
        lock.release()
    text = stats.get("return_status", "unknown")
    status = _STATUS.get(text, SolutionResult.kSolverSpecificError)
    if text == "User_Requested_Stop":
        text = "interrupted: " + text
    # IPOPT relaxes bounds by bound_relax_factor (1e-8 relative); what it returns is put
    # back inside the program's bounds, as Drake's bounding boxes state them.
    x = np.clip(np.asarray(sol["x"]).ravel(), tr.lbx, tr.ubx)
    cost = float(sol["f"])
    violation = _violation(tr.unscaled_rows(sol["g"]), tr.unscaled_rows(lbg),
                           tr.unscaled_rows(ubg))
    result = _drake_result(prog, x, status, cost, kept)
    return ProgramResult(result, solver="ipopt", status=f"{status.name} ({text})",
                         iterations=int(stats.get("iter_count", 0)), seconds=seconds,
                         cost=cost, duals=tr.duals(sol["lam_g"], sol["lam_x"]),
                         multipliers=(structure, np.asarray(sol["lam_g"]).ravel(),
                                      np.asarray(sol["lam_x"]).ravel()),
                         warm=warm is not None, constraint_violation=violation,
                         build_seconds=build_seconds, cached=cached)


def _translated_function(prog, dynamics, templates, output: str):
    """The translation of ``prog`` and its NLP's ``output`` ("f" or "g") as a CasADi
    function of (x, p)."""
    import casadi as ca
    tr = _Translation(prog, dynamics, templates)
    nlp, _ = tr.build_nlp()
    return tr, ca.Function(output, [nlp["x"], nlp["p"]], [nlp[output]])


def translated_values(prog: MathematicalProgram, x: np.ndarray, *,
                      dynamics: Dynamics | None = None, templates=()) -> list:
    """Each constraint binding's value at ``x`` as the exact-Hessian backend computes it,
    beside Drake's own ``Eval`` of the binding: a list of (binding, ours, drake's).

    Bounding boxes are variable bounds in the backend (their value is x itself).  For tests
    and debugging: every rebuilt constraint must equal Drake's to round-off.
    """
    tr, g = _translated_function(prog, dynamics, templates, "g")
    values = tr.unscaled_rows(g(np.asarray(x, float), tr.parameters()))
    offsets = tr.g_offsets()
    out = []
    for b in prog.GetAllConstraints():
        rows = tr.rows(b, offsets)
        if rows is None:
            continue
        idx = tr._indices(b)
        out.append((b, values[rows], np.asarray(b.evaluator().Eval(np.asarray(x)[idx]),
                                                float)))
    return out


def translated_cost(prog: MathematicalProgram, x: np.ndarray, *,
                    dynamics: Dynamics | None = None, templates=()) -> tuple[float, float]:
    """The objective at ``x`` as the backend computes it, and as Drake's costs sum it."""
    tr, f = _translated_function(prog, dynamics, templates, "f")
    drakes = sum(float(np.sum(prog.EvalBinding(b, np.asarray(x, float))))
                 for b in prog.GetAllCosts())
    return float(f(np.asarray(x, float), tr.parameters())), drakes
