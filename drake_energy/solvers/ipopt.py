"""The exact-Hessian backend: a translated program (:mod:`.translation`) solved by CasADi's
IPOPT (MUMPS), one built solver per program structure (cached); ``STOP`` /
:func:`request_stop` end running solves; :func:`translated_values` and
:func:`translated_cost` compare the translation with Drake's own evaluation."""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from collections import OrderedDict
from contextlib import contextmanager

import numpy as np
from pydrake.solvers import MathematicalProgram, SolutionResult, Solve

from .expressions import Dynamics
from .settings import ProgramResult, SolverSettings
from .translation import _Translation

_CACHE: "OrderedDict[tuple, object]" = OrderedDict()
_CACHE_SIZE = 16

_STATUS = {
    "Solve_Succeeded": SolutionResult.kSolutionFound,
    "Solved_To_Acceptable_Level": SolutionResult.kSolutionFound,
    "Infeasible_Problem_Detected": SolutionResult.kInfeasibleConstraints,
    "Maximum_Iterations_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_WallTime_Exceeded": SolutionResult.kIterationLimit,
    "Maximum_CpuTime_Exceeded": SolutionResult.kIterationLimit,
    "Diverging_Iterates": SolutionResult.kUnbounded,
}

STOP = threading.Event()  # set (e.g. by Ctrl-C in the CLI): running solves stop soon
SOLVING = threading.Event()  # set while IPOPT iterates (a Ctrl-C then stops it gracefully)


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


def request_stop() -> None:
    """Ask every running exact-Hessian solve to stop after its current iteration (it keeps
    its last iterate and reports ``interrupted``)."""
    STOP.set()


def clear_cache() -> None:
    """Forget the built solvers (the next solve of every structure builds again)."""
    _CACHE.clear()


# IPOPT's warm start (a re-plan from the last one's multipliers): the given point and
# multipliers, pushed little off their bounds, a barrier near the converged one's, and the
# probing oracle for the barrier (the default quality function cost 15 of a warm 3-iteration
# solve's 22 ms)
WARM_OPTIONS = (("ipopt.warm_start_init_point", "yes"), ("ipopt.warm_start_bound_push", 1e-6),
                ("ipopt.warm_start_slack_bound_push", 1e-6),
                ("ipopt.warm_start_mult_bound_push", 1e-6), ("ipopt.mu_init", 1e-5),
                ("ipopt.mu_oracle", "probing"))


def _ipopt_options(s: SolverSettings, warm: bool = False) -> dict:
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
    for k, v in s.options:
        o[k if "." in k else "ipopt." + k] = v
    if warm:
        o.update(WARM_OPTIONS)
    return o


def _drake_result(prog, x: np.ndarray, status, cost: float):
    """A real MathematicalProgramResult for ``prog`` holding ``x``: pydrake cannot register
    the decision variables of a fresh result, so a trivial program over the same variables
    (with the optimal cost as its constant) is solved and then given ``x``."""
    q = MathematicalProgram()
    variables = prog.decision_variables()
    q.AddDecisionVariables(variables)
    if len(variables):
        q.AddLinearCost(np.zeros(1), float(cost) if math.isfinite(cost) else 0.0,
                        variables[:1])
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


def _watcher(progress, lbg, ubg):
    """The per-iteration function: stop when asked (``STOP``), report progress (iteration,
    objective, largest constraint violation, elapsed time [s]) to ``progress(stats)``,
    which may also return True to stop."""
    start = time.perf_counter()
    count = [0]
    lbg, ubg = np.asarray(lbg, float), np.asarray(ubg, float)

    def watch(x, f, g):
        count[0] += 1
        if STOP.is_set():
            return True
        if progress is None:
            return False
        violation = _violation(g, lbg, ubg)
        return bool(progress(dict(iteration=count[0], objective=f,
                                  constraint_violation=violation,
                                  elapsed_s=time.perf_counter() - start)))

    return watch


def _built_solver(tr: _Translation, s: SolverSettings, warm: bool = False,
                  structure: tuple | None = None):
    """The nlpsol for ``tr``'s structure and ``s``'s options (with IPOPT's warm start:
    ``warm``), from the cache or built (and cached); returns ``(solver, box, cached)``,
    ``box[0]`` the per-iteration function."""
    import casadi as ca
    structure = tr.structure_key() if structure is None else structure
    key = (structure, tuple(sorted(_ipopt_options(s, warm).items())))
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return (*_CACHE[key], True)
    nlp, derivatives = tr.build_nlp()
    opts = dict(_ipopt_options(s, warm), **derivatives)
    box = [None]
    callback = _iteration_callback(tr.n, nlp["g"].size1(), nlp["p"].size1(), box)
    opts["iteration_callback"] = callback
    box.append(callback)  # keep it alive with the solver
    solver = ca.nlpsol("drake_program", "ipopt", nlp, opts)
    _CACHE[key] = (solver, box)
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return solver, box, False


def solve(prog: MathematicalProgram, s: SolverSettings, x0: np.ndarray,
          dynamics: Dynamics | None = None, templates=()) -> ProgramResult:
    """IPOPT with the exact Hessian of the Lagrangian on the translated ``prog``."""
    start = time.perf_counter()
    tr = _Translation(prog, dynamics, templates)
    structure = tr.structure_key()
    warm = s.warm_start is not None and s.warm_start[0] == structure
    solver, box, cached = _built_solver(tr, s, warm, structure)
    lbg, ubg = tr.g_bounds()
    box[0] = _watcher(s.callback, lbg, ubg)
    p = tr.parameters()
    build_seconds = time.perf_counter() - start
    t0 = time.perf_counter()
    args = dict(x0=np.clip(x0, tr.lbx, tr.ubx), p=p, lbx=tr.lbx, ubx=tr.ubx, lbg=lbg,
                ubg=ubg)
    if warm:
        args.update(lam_g0=s.warm_start[1], lam_x0=s.warm_start[2])
    SOLVING.set()
    try:
        with _stdout_to_stderr(s.print_level > 0):
            sol = solver(**args)
    finally:
        SOLVING.clear()
    seconds = time.perf_counter() - t0
    stats = solver.stats()
    text = stats.get("return_status", "unknown")
    status = _STATUS.get(text, SolutionResult.kSolverSpecificError)
    if text == "User_Requested_Stop":
        text = "interrupted: " + text
    # IPOPT relaxes bounds by bound_relax_factor (1e-8 relative); what it returns is put
    # back inside the program's bounds, as Drake's bounding boxes state them.
    x = np.clip(np.asarray(sol["x"]).ravel(), tr.lbx, tr.ubx)
    cost = float(sol["f"])
    violation = _violation(sol["g"], lbg, ubg)
    result = _drake_result(prog, x, status, cost)
    return ProgramResult(result, solver="ipopt", status=f"{status.name} ({text})",
                         iterations=int(stats.get("iter_count", 0)), seconds=seconds,
                         cost=cost, duals=tr.duals(sol["lam_g"], sol["lam_x"]),
                         multipliers=(structure, np.asarray(sol["lam_g"]).ravel(),
                                      np.asarray(sol["lam_x"]).ravel()), warm=warm,
                         constraint_violation=violation,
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
    values = np.asarray(g(np.asarray(x, float), tr.parameters())).ravel()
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
