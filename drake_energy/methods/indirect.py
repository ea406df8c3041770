"""The indirect method of morbidi2021: projected gradient on the control and end time
(Algorithm 1), with the state forward and the adjoint backward by RK4.

Normalized time tau in [0, 1], t = T tau; the control is held constant on each of ``steps``
RK4 steps (the paper: 100).  The motors' energy is integrated as a state (E' = T F), so the
cost J = h(x(1)) + E(1) is exactly what the RK4 forward pass computes.  The adjoint is the
discrete adjoint of that RK4 pass (reverse sweep through its stages), so dJ/du and dJ/dT are
the exact gradients of the computed J; divided by the step length they approximate the
paper's delta J / delta u = -dH/du (eq. 16), the Hamiltonian being H = T (r'f - F) with
r = -dJ/dx (eqs. 8-9).

The equations are the same :mod:`~drake_energy.models.dynamics` ones, traced into Drake symbolic
expressions and walked into CasADi (never retyped); :class:`Compiled` builds the RK4 forward
pass and its discrete adjoint from them as CasADi maps, once per vehicle and step count, so
an iteration of Algorithm 1 makes two compiled calls instead of a Python loop over steps.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError
from ..problems import FixedTime, PlanarProblem
from ..problems.modes import END_TIME_SENSITIVITY
from ..core.progress import stage
from ..outputs.results import Result
from ..verification.verify import verify_result
from .rk4_adjoint import (MODEL, Compiled, Indirect, _check_problem,  # noqa: F401
                          compiled_for)

FORMULATION = "indirect"  # Algorithm 1's name among the models' formulations (models.base)


# -- options and the method ----------------------------------------------------------------
@dataclass(frozen=True)
class IndirectOptions:
    """Algorithm 1's parameters (morbidi2021 Sect. VI values where the paper gives them).

    ``gamma_u`` [ (rad/s^2)^2 / J ] and ``gamma_T`` [s^2 / J] are the initial steps on the
    paper's delta J / delta u and delta J / delta T; after a failed step they shrink by
    ``kappa_u`` / ``kappa_T`` (Step 6).  ``grow`` > 1 enlarges both steps after each accepted
    step (not in the paper, whose steps only shrink; ``grow=1`` is the paper's method).
    Stop when the relative change of J is below ``eps`` (Step 7), after ``max_iterations``,
    or when the projected gradient norm falls below ``gradient_tol``.

    Budgets: one :func:`solve_indirect` call (its continuation, every end time of a free T
    and the polishes included) evaluates the cost (one RK4 forward pass each) at most
    ``max_evaluations`` times, so the same input gives the same result on any machine at
    any load.  ``iteration_budget`` caps the accepted iterations of Algorithm 1 over the
    whole call (the CLI's ``--max-iter``, the planner's ``Budget``: None, none); a solve it
    stops says so (``stop`` "iteration_budget").  ``max_seconds`` [s] adds a wall-clock
    budget only when given (the CLI's ``--time-limit``); a solve it stops is reported as
    stopped by time (``stop`` "time_limit", ``extra["stopped_by_time"]``).  A solve any
    budget stops is never reported as converged.
    """

    steps: int = 100
    gamma_u: float = 1e-6
    gamma_T: float = 1e-10
    kappa_u: float = 0.5
    kappa_T: float = 0.5
    grow: float = 2.0
    step_rule: str = "bb"  # "bb": Barzilai-Borwein first trial step; "paper": carried over
    memory: int = 10  # non-monotone window of the "bb" rule [iterations]
    alpha_continuation: int = 4  # "bb" from u = 0: first solve with alpha / 10^k, ..., / 10
    eps: float = 1e-7
    max_iterations: int = 100000
    gradient_tol: float = 0.0
    max_evaluations: int = 100000  # per solve_indirect call (Table II free T: 2242-23891)
    max_seconds: float | None = None  # wall time [s]; None: no wall-clock budget
    iteration_budget: int | None = None  # Algorithm 1 iterations per call; None: no total

    def __post_init__(self):
        if not (isinstance(self.steps, int) and self.steps >= 2):
            raise InputError("the indirect method's RK4 steps (steps, --indirect-steps) must be "
                             f"an integer >= 2, got {self.steps!r}")
        for name in ("gamma_u", "gamma_T", "eps"):
            if not getattr(self, name) > 0:
                raise InputError(f"indirect {name} must be > 0, got {getattr(self, name)}")
        for name in ("kappa_u", "kappa_T"):
            if not 0 < getattr(self, name) < 1:
                raise InputError(f"indirect {name} must be in (0, 1), got {getattr(self, name)}")
        if not self.grow >= 1:
            raise InputError(f"indirect grow must be >= 1, got {self.grow}")
        if self.step_rule not in ("bb", "paper"):
            raise InputError(f"indirect step_rule must be 'bb' or 'paper', got {self.step_rule}")
        if not (isinstance(self.max_evaluations, int) and self.max_evaluations >= 1):
            raise InputError("indirect max_evaluations must be a positive integer, got "
                             f"{self.max_evaluations!r}")
        if self.iteration_budget is not None and not (
                isinstance(self.iteration_budget, int) and self.iteration_budget >= 0):
            raise InputError("the indirect method's iteration budget (iteration_budget, "
                             f"--max-iter) must be an integer >= 0, got {self.iteration_budget!r}")
        if self.max_seconds is not None and not (math.isfinite(self.max_seconds)
                                                 and self.max_seconds > 0):
            raise InputError("the indirect method's wall-clock budget (max_seconds, "
                             f"--time-limit) must be a positive number, got {self.max_seconds}")


class _Budget:
    """What one :func:`solve_indirect` call may still spend, shared by its inner runs: cost
    evaluations (deterministic), Algorithm 1's accepted iterations (``iterations`` spent of
    ``iteration_budget``, when given) and, only when ``max_seconds`` is given, wall time;
    and its session's cancel token (``cancel``, None: none)."""

    def __init__(self, o: IndirectOptions, cancel=None):
        self.cancel = cancel
        self.left = o.max_evaluations
        self.iteration_budget, self.iterations = o.iteration_budget, 0
        self.deadline = (None if o.max_seconds is None
                         else time.perf_counter() + o.max_seconds)

    def spend(self, evaluations: int) -> None:
        self.left -= evaluations

    def out_of_iterations(self) -> bool:
        return self.iteration_budget is not None and self.iterations >= self.iteration_budget

    def exhausted(self) -> str | None:
        """The budget that ran out ("max_evaluations", "iteration_budget", "time_limit") or
        None."""
        if self.left <= 0:
            return "max_evaluations"
        if self.out_of_iterations():
            return "iteration_budget"
        if self.deadline is not None and time.perf_counter() > self.deadline:
            return "time_limit"
        return None




def _bounds(problem):
    amax = problem.accel_bound
    if amax is None:
        raise InputError("the indirect method (--method indirect) projects on |u| <= u_max: "
                         "the problem needs a rotor-acceleration bound (max_rotor_accel, "
                         "--max-rotor-accel)")
    return -amax, amax


def projected_gradient_norm(u, gu, T, gT, problem) -> dict:
    """||Proj(u - dJ/du) - u|| (L2 over tau) and |Proj_T(T - dJ/dT) - T|: zero at a
    stationary point of eq. (18)."""
    lo, hi = _bounds(problem)
    du = np.clip(u - gu, lo, hi) - u
    out = dict(control=float(math.sqrt(np.sum(du * du) / len(u))))
    t = problem.time
    if t.fixed_tf is None:
        out["end_time"] = float(abs(np.clip(T - gT, t.tf_min, t.tf_max) - T))
    return out


def solve_indirect(problem: PlanarProblem, options: IndirectOptions | None = None, *,
                   u0: np.ndarray | None = None, T0: float | None = None,
                   verify: bool = True, budget: _Budget | None = None,
                   cancel=None) -> Result:
    """Algorithm 1 of morbidi2021 on ``problem``; a :class:`Result` with ZOH inputs.

    Starts from ``u0`` (steps, 2) [rad/s^2] (default 0, as the paper) and ``T0`` (default:
    the fixed T, or T_min for free time, as the paper).  From u = 0 the "bb" rule first
    grows the penalty weight (fixed T) or moves T by a secant on dJ*/dT (free T).
    ``budget``: an outer call's (the inner runs of a continuation share it); default the
    budgets of ``options`` (:class:`IndirectOptions`).  ``cancel``: a cancel token
    (``core.session.CancelToken``): once cancelled, the iteration stops ("interrupted").
    """
    o = options or IndirectOptions()
    _check_problem(problem)
    if budget is None:  # the outer call: its result counts what the whole solve spent
        budget = _Budget(o, cancel)
        r = solve_indirect(problem, o, u0=u0, T0=T0, verify=verify, budget=budget)
        r.extra["cost_evaluations_total"] = o.max_evaluations - budget.left
        r.extra["iterations_spent"] = budget.iterations  # every inner run's, as budgeted
        return r
    t = problem.time
    if u0 is None:
        free = t.fixed_tf is None
        if free and o.step_rule == "bb":
            return _free_time_reduced(problem, o, verify, budget)
        if not free and o.step_rule == "bb" and o.alpha_continuation > 0:
            return _alpha_continuation(problem, o, verify, budget)
        if free:
            return _paper_free_time(problem, o, verify, budget)
    return _finalize(_algorithm1(problem, o, u0, T0, budget), problem, verify)


def _paper_free_time(problem, o: IndirectOptions, verify: bool, budget) -> Result:
    """The paper's start for free T (Sect. VI): the fixed-T_min optimum from u = 0, then the
    joint (u, T) iteration from it."""
    from dataclasses import replace
    t = problem.time
    first = solve_indirect(replace(problem, time=FixedTime(t.tf_min)), o, verify=False,
                           budget=budget)
    second = solve_indirect(problem, o, u0=first.u[:-1], T0=t.tf_min, verify=verify,
                            budget=budget)
    second.extra["fixed_T_min_start"] = dict(
        iterations=first.iterations, energy_J=first.energy_J,
        objective_J=first.objective_J, solve_time_s=first.solve_time_s)
    second.extra["history_J"] = first.extra["history_J"] + second.extra["history_J"]
    second.solve_time_s += first.solve_time_s
    return second


def _relative_change(o: IndirectOptions, history: list, J: float, J_new: float) -> float:
    """Step 7's relative change of J; with "bb" (non-monotone) the best J's mean relative
    decrease per iteration over three windows."""
    window = 3 * o.memory
    if o.step_rule == "bb" and len(history) > window:
        before = min(history[:-window + 1])
        return max(before - min(J_new, min(history[-window + 1:])), 0.0) / (
            window * abs(J_new))
    return abs(J_new - J) / abs(J)


def _algorithm1(problem, o: IndirectOptions, u0, T0, budget: _Budget) -> Result:
    """The iteration of Algorithm 1 from (u0, T0): projected gradient steps on u (and T),
    shrunk until J decreases (Steps 5-6), stopped by the relative change (Step 7)."""
    start = time.perf_counter()
    t = problem.time
    ind = Indirect(problem, o.steps, jit=True)
    lo, hi = _bounds(problem)
    free = t.fixed_tf is None
    T = float(t.fixed_tf if not free else (T0 if T0 is not None else t.tf_min))
    if free:
        T = float(np.clip(T, t.tf_min, t.tf_max))
    u = np.zeros((o.steps, 2)) if u0 is None else np.clip(np.asarray(u0, float), lo, hi)
    if u.shape != (o.steps, 2):
        raise InputError(f"initial control must have shape ({o.steps}, 2), got {u.shape}")
    gamma_u, gamma_T = o.gamma_u, o.gamma_T
    J, gu, gT, y, lam = ind.gradient(u, T)
    budget.spend(1)
    if free and o.step_rule == "bb" and gT != 0:
        # The paper's gamma_T (1e-10) suits its start far from the goal; from a converged
        # fixed-T control the first trial moves T by at most 1 % (then BB takes over).
        gamma_T = max(gamma_T, 0.01 * T / abs(gT))
    history = [J]
    stop = "max_iterations"
    evaluations = 1
    iterations = 0
    split = free and o.step_rule == "bb"  # "bb": T gets its own step below
    for iterations in range(1, o.max_iterations + 1):
        if budget.out_of_iterations():  # spent by this run or an earlier one of the call
            stop = "iteration_budget"
            iterations -= 1
            break
        spent = evaluations
        # Steps 5-6: project the gradient step; shrink the steps until J decreases.
        while True:
            u_new = np.clip(u - gamma_u * gu, lo, hi)
            T_new = (float(np.clip(T - gamma_T * gT, t.tf_min, t.tf_max))
                     if free and not split else T)
            J_new, y_new = ind.forward(u_new, T_new)
            evaluations += 1
            # Step 6 compares with J(u^l); the "bb" rule with the largest of the last
            # ``memory`` values (the non-monotone test of spectral projected gradient).
            reference = max(history[-o.memory:]) if o.step_rule == "bb" else J
            if J_new < reference:
                break
            gamma_u *= o.kappa_u
            if not split:
                gamma_T *= o.kappa_T
            if gamma_u < 1e-30:
                break
        if not J_new < reference:
            budget.spend(evaluations - spent)
            stop = "no_descent"  # the step shrank to nothing: a (numerical) stationary point
            iterations -= 1
            break
        rel = _relative_change(o, history, J, J_new)
        du = u_new - u
        u, T, J = u_new, T_new, J_new
        history.append(J)
        budget.iterations += 1  # an accepted iteration, as ``iterations`` counts them
        lam_, gu_d, gT_new = ind.backward(u, T, y_new)
        gu_new = gu_d * o.steps
        if o.step_rule == "bb":
            # Spectral (Barzilai-Borwein) step gamma = s's / s'y for the control (L2 product
            # over tau); it keeps growing where the curvature is <= 0.
            ss, sy = np.sum(du * du), np.sum(du * (gu_new - gu)) / o.steps
            gamma_u = ss / o.steps / sy if sy > 0 and ss > 0 else gamma_u * o.grow
            if split:
                T, J, y_new, lam_, gu_new, gT_new, gamma_T, n = _end_time_step(
                    ind, o, u, T, J, y_new, lam_, gu_new, gT_new, gamma_T)
                evaluations += n
                history[-1] = J
        else:
            gamma_u *= o.grow
            gamma_T *= o.grow
        gu, gT, y, lam = gu_new, gT_new, y_new, lam_
        if rel < o.eps and (o.step_rule == "paper" or iterations > 3 * o.memory):  # Step 7
            # (with "bb", the first iterations still use the tiny initial gammas)
            stop = "relative_change"
            break
        if o.gradient_tol > 0:
            pg = projected_gradient_norm(u, gu, T, gT, problem)
            if max(pg.values()) < o.gradient_tol:
                stop = "gradient_tol"
                break
        budget.spend(evaluations - spent)
        exhausted = budget.exhausted()
        if exhausted:
            stop = exhausted  # "max_evaluations", "iteration_budget", "time_limit"
            break
        if budget.cancel is not None and budget.cancel.cancelled:
            stop = "interrupted"
            break
    seconds = time.perf_counter() - start
    pg = projected_gradient_norm(u, gu, T, gT, problem)
    return _result(problem, o, u, T, y, lam, J, dict(
        stop=stop, iterations=iterations, cost_evaluations=evaluations, history_J=history,
        dJ_dT=float(gT),
        projected_gradient=pg, gamma_u_final=gamma_u, gamma_T_final=gamma_T), seconds)


def _end_time_step(ind, o, u, T, J, y, lam, gu, gT, gamma_T):
    """The "bb" rule's own projected step on the end time: its curvature differs from the
    control's by orders of magnitude, so it is shrunk by kappa_T until J decreases (Step 6
    for T) and grown after success.  Returns the (possibly) moved T with its J, trajectory,
    adjoint and gradients, the new gamma_T and the cost evaluations it took."""
    t = ind.problem.time
    evaluations = 0
    for _ in range(4):
        T_try = float(np.clip(T - gamma_T * gT, t.tf_min, t.tf_max))
        if T_try == T:
            break
        J_try, y_try = ind.forward(u, T_try)
        evaluations += 1
        if J_try < J:
            T, J, y = T_try, J_try, y_try
            lam, gu_d, gT = ind.backward(u, T, y)
            gu = gu_d * o.steps
            gamma_T *= o.grow
            break
        gamma_T *= o.kappa_T
    return T, J, y, lam, gu, gT, gamma_T, evaluations


def _finalize(result: Result, problem, verify: bool) -> Result:
    """Describe ``problem`` (not an inner stage's) in the result and verify it if asked."""
    result.problem = problem.describe()
    if verify:
        report = verify_result(result, problem)
        report["optimality"] = dict(projected_gradient=result.extra.get("projected_gradient"))
    return result


def certifiable(problem) -> bool:
    """Whether :func:`certificate` applies: morbidi2021's planar problem with a terminal
    penalty (the form Algorithm 1 solves), of a model that supports it."""
    return FORMULATION in problem.model.supports and problem.terminal_weight is not None


def _alpha_continuation(problem, o: IndirectOptions, verify: bool, budget) -> Result:
    """Cold start of the "bb" rule: the penalty weight grows by decades up to alpha, each
    solve warm-started from the previous control.

    From u = 0 the penalty dominates J by five orders of magnitude and the first long BB
    steps pick a basin almost at random: perturbing u = 0 by 1e-6 rad/s^2 moved Case 4 at
    T_min from 517.67 J to 613 J.  With the continuation, three such starts end within
    0.05 % (Cases 1, 3, 4 at T_min).
    """
    from dataclasses import replace
    start = time.perf_counter()
    inner = replace(o, alpha_continuation=0)
    u, history, iterations, path = None, [], 0, []
    for k in range(o.alpha_continuation, -1, -1):
        weight = problem.terminal_weight / 10.0**k
        r = solve_indirect(replace(problem, terminal_weight=weight), inner, u0=u,
                           verify=False, budget=budget)
        u = r.u[:-1]
        history += r.extra["history_J"]
        iterations += r.iterations
        path.append(dict(terminal_weight=weight, iterations=r.iterations,
                         objective_J=r.objective_J, stop=r.extra["stop"]))
    r.extra.update(history_J=history, alpha_continuation=path)
    r.iterations = iterations
    r.solve_time_s = time.perf_counter() - start
    r.solver_status = f"{r.extra['stop']} (alpha continuation over {len(path)} weights)"
    return _finalize(r, problem, verify)


def _free_time_reduced(problem, o: IndirectOptions, verify: bool, budget) -> Result:
    """Free end time with the "bb" rule: projected secant steps on T using the reduced
    gradient dJ*/dT, which by eq. (17) is dJ/dT at the control optimal for that T.

    With u held in tau, J is sharply curved in T (stretching time moves the end point, and
    alpha is large) but nearly flat along the valley of re-optimized controls, so a joint
    gradient step barely moves T.  Here each T gets its fixed-T optimum, Algorithm 1 from
    u = 0 as for a fixed T (warm starts from the previous T's control changed basin in
    Case 2: 387.2 J at T = 2.613 s, against 381.5 J from u = 0 at 2.6 s), and T moves by a
    projected secant step on dJ*/dT, kept inside the bracket once dJ*/dT has changed sign
    (bisection where the secant leaves it).

    dJ/dT equals dJ*/dT only at the fixed-T optimum, and its error is the control's error
    amplified by the terminal weight: each fixed-T solve is polished by a restart (fresh
    Barzilai-Borwein memory) to ``eps`` / 1000, at most 200 iterations (Case 1 at
    T = 2.7374 s: dJ/dT = -15.1 J/s after the solve at eps = 1e-7, -0.34 after the polish's
    31 iterations).
    """
    from dataclasses import replace
    t = problem.time
    start = time.perf_counter()
    polish = replace(o, eps=o.eps * 1e-3, max_iterations=200)

    def fixed(T):
        q = replace(problem, time=FixedTime(T))
        r = solve_indirect(q, o, verify=False, budget=budget)
        p = solve_indirect(q, polish, u0=r.u[:-1], verify=False, budget=budget)
        p.iterations += r.iterations
        p.extra["history_J"] = r.extra["history_J"] + p.extra["history_J"]
        if p.extra["stop"] == "max_iterations":  # the polish's cap: converged at eps
            p.extra["stop"] = r.extra["stop"]
            p.success = p.solver_converged = r.success
        return p

    with stage(f"indirect method, free T: Algorithm 1 at T = {t.tf_min:.3f} s"):
        r = fixed(t.tf_min)
    history, path = list(r.extra["history_J"]), []
    T_prev, g_prev = None, None
    T, best = t.tf_min, r
    below, above = None, None  # end times where dJ*/dT < 0 (too short) and > 0 (too long)
    exhausted = None
    while True:  # at most 13 end times: T_min and 12 secant steps
        g = r.extra["dJ_dT"]
        path.append(dict(T_s=T, objective_J=r.objective_J, dJ_dT=g,
                         iterations=r.iterations))
        if r.objective_J < best.objective_J:
            best = r
        if g < 0:
            below = T if below is None else max(below, T)
        elif g > 0:
            above = T if above is None else min(above, T)
        if len(path) == 13 or abs(g) * T <= 0.2 * END_TIME_SENSITIVITY * abs(r.objective_J):
            break  # stationary, five times inside the verification's tolerance
        if T_prev is None or g == g_prev:
            step = -0.05 * T * np.sign(g)  # first move: 5 % of T downhill
        else:
            step = -g * (T - T_prev) / (g - g_prev)
            if step * g > 0:  # negative curvature (another basin): keep going downhill
                step = -2.0 * abs(T - T_prev) * np.sign(g)
        step = float(np.clip(step, -0.25 * T, 0.25 * T))
        T_new = float(np.clip(T + step, t.tf_min, t.tf_max))
        if below is not None and above is not None and not below < T_new < above:
            T_new = 0.5 * (below + above)  # the secant left the bracket: bisect it
        exhausted = budget.exhausted()
        if abs(T_new - T) < 1e-3 * T or exhausted:
            break
        T_prev, g_prev, T = T, g, T_new
        with stage(f"indirect method, free T: Algorithm 1 at T = {T:.3f} s "
                   f"(end time #{len(path) + 1})"):
            r = fixed(T)
        history += r.extra["history_J"]
    if not exhausted and budget.out_of_iterations():  # the last end time's solve was cut
        exhausted = "iteration_budget"
    seconds = time.perf_counter() - start
    best.extra.update(history_J=history, end_time_path=path,
                      projected_gradient=dict(
                          best.extra["projected_gradient"],
                          end_time=float(abs(np.clip(best.tf_s - best.extra["dJ_dT"],
                                                     t.tf_min, t.tf_max) - best.tf_s))))
    best.solve_time_s = seconds
    best.iterations = sum(p["iterations"] for p in path)
    best.solver_status = f"free T by secant on dJ*/dT: {len(path)} end times"
    if exhausted:  # the secant stopped before its end time was stationary: not converged
        best.solver_status += "; " + _STOPPED[exhausted].format(o=o)
        best.success = best.solver_converged = False
        best.extra["stopped_by"] = exhausted
        best.extra["stopped_by_time"] = exhausted == "time_limit"
    return _finalize(best, problem, verify)


_STOPPED = {  # the budgets that stop a solve before it converged: how its status says so
    "time_limit": "stopped by time (the wall-clock budget, --time-limit {o.max_seconds:g} s)",
    "max_evaluations": "stopped by its budget of {o.max_evaluations} cost evaluations",
    "iteration_budget": "stopped by the iteration cap (--max-iter {o.iteration_budget}: "
                        "Algorithm 1 iterations over the whole solve)"}


def _result(problem, o, u, T, y, lam, J, info, seconds) -> Result:
    """The Result of one Algorithm 1 run (its ``problem`` is filled by :func:`_finalize`)."""
    N = o.steps
    tau = np.linspace(0.0, 1.0, N + 1)
    m = MODEL
    u_knots = np.vstack([u, u[-1]])  # ZOH: the last row repeats (not used between knots)
    converged = info["stop"] in ("relative_change", "gradient_tol", "no_descent")
    info.update(steps=N, costate=(-lam[:, :8]).tolist(),
                costate_note="r = -dJ/dx at the RK4 nodes (morbidi2021 eq. 8 sign)",
                options=dict(o.__dict__))
    info["rotor_bound_penalty_J"] = float(y[-1, 9])
    info["terminal_penalty_J"] = J - float(y[-1, 8]) - float(y[-1, 9])
    if info["stop"] in _STOPPED:
        info["stopped_by"] = info["stop"]
        info["stopped_by_time"] = info["stop"] == "time_limit"
    return Result.of_trajectory(
        t=tau * T, state_names=m.state_names, x=y[:, :8], energy=y[:, 8],
        input_names=m.input_names, u=u_knots, interpolation="zero_order_hold",
        tf_s=float(T), success=converged,
        solver="indirect (Algorithm 1)",
        solver_status=info["stop"] + (": " + _STOPPED[info["stop"]].format(o=o)
                                      if info["stop"] in _STOPPED else ""),
        iterations=info["iterations"], solve_time_s=seconds, vehicle=problem.vehicle.name,
        knots=N + 1, method="indirect", solver_name="Algorithm 1 (morbidi2021), projected "
        "gradient with an RK4 adjoint", solver_converged=converged, objective_J=float(J),
        extra=info)


def certificate(result: Result, problem: PlanarProblem) -> dict:
    """Optimality certificate of a direct (collocation) result, from the indirect machinery.

    Replays the result's first-order-hold input with RK4 on its own knots (J must match the
    direct objective), runs the adjoint backward along it, and reports the projected
    gradient of eq. (18) (zero at a stationary point) and how the collocation multipliers'
    costates compare with the adjoint (relative difference at interval midpoints).
    """
    N = len(result.t) - 1
    ind = Indirect(problem, N, hold="foh")
    u, T = np.asarray(result.u, float), float(result.tf_s)
    J, g, gT, y, lam = ind.gradient(u, T)
    pg = projected_gradient_norm(u, g, T, gT, problem)
    J -= float(y[-1, 9])  # the rotor-bound penalty is not part of the direct objective
    out = dict(objective_rk4_J=J, objective_direct_J=result.objective_J,
               projected_gradient=pg, dJ_dT=float(gT),
               reference_gradient_at_zero_input=projected_gradient_norm(
                   np.zeros_like(u), ind.gradient(np.zeros_like(u), T)[1], T, 0.0, problem))
    if result.extra.get("collocation_costate") is not None:
        costate = np.asarray(result.extra["collocation_costate"])
        col = costate[:, :8]
        mid = 0.5 * (lam[:-1, :8] + lam[1:, :8])
        # per state, relative to that state's largest adjoint magnitude along the flight
        scale = np.maximum(np.abs(mid).max(axis=0), 1e-12)
        rel = np.abs(col - mid).max(axis=0) / scale
        out["costate_rel_difference"] = dict(zip(MODEL.state_names, rel.tolist()))
        out["costate_scale"] = dict(zip(MODEL.state_names, scale.tolist()))
        out["costate_max_rel_difference"] = float(rel.max())
        out["energy_multiplier"] = float(np.median(costate[:, 8]))
    return out
