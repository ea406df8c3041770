"""The planner: one planning session (a problem, a method, the options) that owns what
changes from one solve to the next -- its cancel token, its progress hook, its warm start
-- and runs the pipeline's stages as its steps: feasibility (the impossible refused), the
starting guess, the solve (with the rotor bounds between knots), verification and mesh
refinement.  ``solve()`` is one planner run once."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.progress import stage
from ..core.session import Budget, CancelToken
from ..outputs.results import Result
from ..problems import PlanarProblem, Problem
from ..transcription import SolveOptions, cruise_mesh, waypoint_mesh
from ..verification.verify import Tolerances
from .feasibility import (_check_budget, _check_end_time, check_battery, check_reserve,
                          check_time_bounds, fastest_flight, least_energy_flight)
from .methods import method as lookup
from .refine import _refine
from .rotor_bounds import LIMIT_COARSE_KNOTS, _solve_with_rotor_bounds, rides_rotor_limit
from .steps import (_solve_once, _steps, _summary, capped, interior_start, on_mesh,
                    small_barrier, verify_with_certificate)

DRAWN_EPS_STEPS = (20.0, 5.0, 2.0, 1.0, 0.5)  # [W], see drawn_power_continuation
NO_REGEN_FIRST = 300  # iterations allowed to the first 0.5 W solve and to each eps step


class Planner:
    """A planning session for ``problem``, solved by ``method`` (``pipeline.METHODS``; None:
    ``options.method``) with ``options`` (a :class:`~drake_energy.SolveOptions`).

    It owns what the options do not say: ``token`` (a ``CancelToken``; :meth:`cancel` stops
    this planner's solves only, the running IPOPT after its current iteration), ``progress``
    (``progress(stats) -> bool`` every solver iteration, True stops the solve), ``warm``
    (a previous Result to start from; None: the pipeline's own guess) and ``multipliers``
    (a previous program result's, IPOPT's warm start for a program of the same structure;
    None: cold), ``between_knots`` (None; a dict to carry the rotor bounds between knots
    from one solve to the next on the same mesh: its solves keep there the last solve's
    (mesh, (interval, rotor) pairs), so that a warm re-solve is one IPOPT solve of the
    program it had), ``solved`` (the last ``ProgramResult``, whose ``multipliers`` warm a
    next solve of the same structure), ``interior_points`` (fractions of every interval
    where the world's terms hold too; () none) and ``world_margin`` (how much more [m] they
    keep; 0), the last two the ``Transcription``'s arguments; ``scaling`` (the units its
    transcriptions hold, a ``Scaling``; None: each its problem's own, ``scaling_for``) with
    ``solved_scaling`` (the units of the last solve); ``keep_program`` (True: its last
    program, ``program``, restarted where only the start, goal or end time moved:
    ``steps._kept_program``); ``budget`` (a :class:`~drake_energy.core.session.Budget`:
    the iterations and wall time all the session's solves share, from
    ``options.iteration_budget`` and ``options.time_limit_s``; nested solves spend from it
    too; each :meth:`solve` of a planner made without one starts a fresh one).
    :meth:`solve` runs the pipeline; :meth:`run` solves one transcription in the session.
    The built solvers are cached for the whole process (a pure function of the program's
    structure and the options).
    """

    def __init__(self, problem: Problem | PlanarProblem, options: SolveOptions | None = None,
                 *, method: str | None = None, tolerances: Tolerances | None = None,
                 progress=None, warm: Result | None = None, token: CancelToken | None = None,
                 budget: Budget | None = None):
        if not isinstance(problem, (Problem, PlanarProblem)):
            raise TypeError(f"solve() takes a Problem or a PlanarProblem "
                            f"(drake_energy.problems), got {type(problem).__name__}")
        if options is not None and not isinstance(options, SolveOptions):
            raise TypeError(f"solve()'s options are a SolveOptions, got "
                            f"{type(options).__name__}")
        options = options or SolveOptions()
        self.method = lookup(options.method if method is None else method)
        if self.method.direct and self.method.transcription != options.method:
            options = replace(options, method=self.method.transcription)
        self.problem, self.options = problem, options
        self.tolerances = tolerances or Tolerances()
        self.progress, self.warm, self.multipliers = progress, warm, None
        self.between_knots: dict | None = None
        self.interior_points: tuple = ()
        self.world_margin = 0.0
        self.scaling, self.keep_program, self.program = None, False, None
        self.solved, self.solved_scaling = None, None
        self.token = token or CancelToken()
        self.budget = budget or Budget(options.iteration_budget, options.time_limit_s)
        self._shared_budget = budget is not None  # a nested solve spends its caller's

    def cancel(self) -> None:
        """Stop this planner's solves (the running one after its current iteration)."""
        self.token.cancel()

    @property
    def cancelled(self) -> bool:
        return self.token.cancelled

    @property
    def halted(self) -> bool:
        """Cancelled, or the session's budget (iterations, wall time) spent: no more
        solves."""
        return self.token.cancelled or self.budget.reached is not None

    def run(self, tr):
        """Solve the transcription ``tr`` in this session (its token, progress and warm
        multipliers); a ``ProgramResult``."""
        tr.options = self.budget.limit(tr.options)  # at most what the session has left
        with self.token.running():
            self.solved = tr.solve(cancel=self.token, progress=self.progress,
                                   warm=self.multipliers)
            self.budget.spend(self.solved.iterations)
            self.solved_scaling = getattr(tr, "scaling", None)
            return self.solved

    def nested(self, problem, options=None, *, guess: Result | None = None,
               verify: bool = True) -> Result:
        """A solve that a step of this one needs (the fastest flight, the least energy),
        in this session: the same token and progress, its own warm start ``guess``."""
        return Planner(problem, options or self.options, progress=self.progress, warm=guess,
                       token=self.token, budget=self.budget).solve(verify=verify)

    def solve(self, problem: Problem | PlanarProblem | None = None, *,
              verify: bool = True) -> Result:
        """Solve ``problem`` (None: the planner's; another becomes the planner's) through the
        pipeline: the time mode's refusals, the starting guess (``warm``, else found), the
        solve with the rotor bounds between knots, then (``verify``) verification and
        mesh refinement.  Never raises on solver failure; bad input is InputError."""
        if problem is not None:
            self.problem = problem
        if not self._shared_budget:  # the budget counts from here, for this solve only
            self.budget = Budget(self.options.iteration_budget, self.options.time_limit_s)
        with self.token.running():
            return self._spent(self._solve(verify))

    def _spent(self, result: Result) -> Result:
        """``result`` with what the session spent over all its solves (``extra``:
        ``iterations_total``, ``solves``, ``iterations_each``) and, when it is not a
        success, the budget it used up (``budget_reached``: "iterations" or "time")."""
        b = self.budget
        if b.solves:
            result.extra.update(iterations_total=b.spent, solves=b.solves,
                                iterations_each=list(b.each))
        if b.iterations is not None:
            result.extra["iteration_budget"] = b.iterations
        if (b.reached is not None and not result.success
                and not result.extra.get("interrupted")):  # a verified result stays one
            result.extra["budget_reached"] = b.reached
        return result

    def _solve(self, verify: bool) -> Result:
        problem, options = self.problem, self.options
        if not self.method.direct:
            return self.method.run(self, problem, verify)
        if options.mesh is None and problem.via:  # dense at the waypoints
            options = on_mesh(options, options.knots,
                              waypoint_mesh(problem, options.knots)[0])
        elif options.mesh is None and problem.time.cruise_guess:  # and on the ramps
            options = on_mesh(options, options.knots, cruise_mesh(problem, options.knots))
        options = small_barrier(options, problem.time.start_barrier)
        # a soft end (a terminal penalty: the planar cases) and the waypoints' guess keep
        # IPOPT's own start (see modes.START_MULTIPLIERS_MU)
        options = interior_start(options, None if problem.terminal_weight or problem.via
                                 else problem.time.start_multipliers)
        before: dict = {}
        least = self.feasibility(problem, options)
        guess = self.warm
        if guess is None and least is not None:
            guess = least
            before["coarse"] = _summary(least)
        if guess is None:
            guess = self.starting_guess(problem, options, before)
            options = from_coarse(options, guess, problem.time, problem.terminal_weight)
        first = options
        if not problem.regeneration:  # a failing 0.5 W solve falls back on the eps steps
            first = capped(options, NO_REGEN_FIRST)
        result = _solve_with_rotor_bounds(self, problem, first, guess, before)
        check_battery(problem, result)
        result.solve_time_s += sum(step["solve_time_s"] for step in _steps(before))
        result.extra.update(before)
        if self.cancelled:  # e.g. Ctrl-C: the last iterate, unverified
            result.extra["interrupted"] = True
            result.success = False
            return result
        if verify:
            verify_with_certificate(result, problem, self.tolerances)
            if not problem.regeneration and not result.success and not self.halted:
                result, options = drawn_power_continuation(self, problem, options, guess,
                                                           result)
            result = _refine(self, problem, options, result, self.tolerances)
        return result

    def refine(self, result: Result, problem: Problem | PlanarProblem | None = None) -> Result:
        """Mesh refinement of ``result`` (verified: ``result.verification`` filled) from its
        own mesh, as :meth:`solve` ends: while a check a finer mesh can mend fails, split the
        intervals that fail it and solve again, warm, in this session."""
        problem = problem or self.problem
        fractions = tuple(float(f) for f in np.diff(result.t) / (result.t[-1] - result.t[0]))
        with self.token.running():
            return _refine(self, problem, on_mesh(self.options, len(result.t), fractions),
                           result, self.tolerances)

    def feasibility(self, problem, options) -> Result | None:
        """Refuse the impossible (InputError): an end time too short, the time mode's own
        refusals, a battery reserve the flight cannot keep.  Returns the flight the reserve
        check solved (a starting guess), or None."""
        check_time_bounds(problem)
        for name in problem.time.refusals:  # the time mode's refusals, in its order
            REFUSALS[name](self, problem, options)
        return check_reserve(problem, options, self.nested)

    def _refuse_end_time(self, problem, options) -> None:
        """A fixed end time below the fastest flight's (3D flights: the planar problem's
        terminal penalty makes any end time posable)."""
        if isinstance(problem, Problem):
            _check_end_time(problem, options, self.minimum_time)

    def _refuse_energy_budget(self, problem, options) -> None:
        _check_budget(problem, options, self.minimum_energy)

    def minimum_time(self, problem, options=None, *, guess: Result | None = None) -> Result:
        """The fastest flight of ``problem``'s mission within its limits (not verified)."""
        return fastest_flight(self.nested, problem, options or self.options, guess=guess)

    def minimum_energy(self, problem, options=None) -> Result:
        """The least-energy flight of ``problem``'s mission, its end time free in the
        budget's [tf_min, tf_max] (not verified)."""
        return least_energy_flight(self.nested, problem, options or self.options)

    def starting_guess(self, problem, options, before: dict) -> Result | None:
        """A solution to start from, or None for the flatness guess; what was solved for it
        is recorded in ``before``."""
        coarse_knots = options.coarse_knots
        if (not coarse_knots and options.knots > LIMIT_COARSE_KNOTS + 14 and options.mesh is None
                and ((problem.world.obstacles and problem.time.fixed_tf is None)
                     or coarse_start(problem.time, problem.terminal_weight, options)
                     or rides_rotor_limit(problem, None, options.route))):
            coarse_knots = LIMIT_COARSE_KNOTS
        if 2 < coarse_knots < options.knots:
            coarse = _solve_once(self, problem, on_mesh(options, coarse_knots), None, ())
            options = from_coarse(options, coarse, problem.time, problem.terminal_weight)
            before["coarse"] = _summary(coarse)
            if not coarse.solver_converged:
                coarse = None
            # then up a ladder of meshes (each interval halved) while the next is well
            # below the fine one (DESIGN.md, "the mesh ladder")
            knots = 2 * coarse_knots - 1
            while coarse is not None and knots < options.knots - 14 and not self.halted:
                finer = _solve_once(self, problem, on_mesh(options, knots), coarse, ())
                before.setdefault("ladder", []).append(_summary(finer))
                coarse = finer if finer.solver_converged else coarse
                knots = 2 * knots - 1
            if coarse is not None:
                return coarse
        first = problem.time.continuation(problem)  # e.g. a soft free end: from fixed time
        regenerating = not problem.regeneration  # drives that cannot regenerate start from
        # the flight of drives that can, its own pipeline's (continuation included): a
        # smooth objective, and its optimum the kinked one's lower bound, near it (DESIGN.md)
        if regenerating:
            first = replace(problem, regeneration=True)
        if first is not None and not self.halted:
            start, summary = (_nested_start(self, first, options) if regenerating
                              else _start(self, first, options))
            before["regenerating_start" if regenerating else "fixed_time_start"] = summary
            if start.solver_converged:
                return start
        return None

def _start(planner, problem, options) -> tuple:
    """One solve of ``problem`` from the flatness guess, and its summary."""
    r = _solve_once(planner, problem, options, None, ())
    return r, _summary(r)


def _nested_start(planner, problem, options) -> tuple:
    """``problem``'s own pipeline (unverified) in ``planner``'s session, and its summary:
    its iterations all its solves' (the session's budget counts them)."""
    spent = planner.budget.spent
    r = planner.nested(problem, options, verify=False)
    return r, dict(_summary(r), iterations=planner.budget.spent - spent)


def drawn_power_continuation(planner, problem, options, guess, failed: Result):
    """Without regeneration, when the solve at the smoothing eps = 0.5 W fails: solve
    with a smooth max(0, e*i) (eps = 20 W) and lower eps in steps, each solve warm from
    the last, down to 0.5 W, and keep the smallest eps whose result the verification
    (the exact max(0, e*i)) accepts: near-zero motor powers can make the 0.5 W kink
    too sharp to reach from the flatness guess (DESIGN.md).  Returns the result and the
    options it was solved with (the failed ones if no step helps)."""
    steps, start, best = [], guess, None
    for eps in DRAWN_EPS_STEPS:
        step_options = capped(replace(options, drawn_eps=eps), NO_REGEN_FIRST)
        with stage(f"no regeneration: max(0, e*i) smoothed by {eps:g} W"):
            r = _solve_with_rotor_bounds(planner, problem, step_options, start, {})
        steps.append(dict(_summary(r), drawn_power_eps_W=eps,
                          converged=r.solver_converged))
        if not r.solver_converged or planner.halted:
            break
        verify_with_certificate(r, problem, planner.tolerances)
        start = r
        if r.success:  # keep the smallest eps that verifies
            best = (r, step_options)
    spent = failed.solve_time_s + sum(s["solve_time_s"] for s in steps)
    r, used = best or (failed, options)
    r.solve_time_s = spent
    r.extra["drawn_power_continuation"] = steps
    return r, used


def coarse_start(mode, soft_end, options) -> float | None:
    """The mu of the interior start of the solves from a coarse optimum, where the time mode
    ``mode`` starts a fine mesh from one (``coarse_start``): hard ends only (``soft_end``,
    a terminal weight, starts from fixed time: ``continuation``), on an even mesh the
    caller did not give, of more than ``LIMIT_COARSE_KNOTS + 14`` knots; else None."""
    if soft_end or options.mesh is not None or options.knots <= LIMIT_COARSE_KNOTS + 14:
        return None
    return mode.coarse_start


def from_coarse(options, guess, mode, soft_end):
    """``options`` for the solves from ``guess``, a near optimum (the coarse one, or the
    starting flight :meth:`Planner.starting_guess` solved; None: none): with the interior
    start of :func:`coarse_start` where the time mode asks for it."""
    mu = None if guess is None else coarse_start(mode, soft_end, options)
    return interior_start(options, mu)


# The refusals a time mode names in its ``refusals`` (drake_energy.problems.modes).
REFUSALS = {"end_time": Planner._refuse_end_time,
            "energy_budget": Planner._refuse_energy_budget}
