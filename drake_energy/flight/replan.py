"""Re-planning in flight: the minimum-energy problem for the rest of the flight, solved again
from a measured state (:class:`Replanner`), and the receding-horizon controller that flies
its latest plan (:class:`~drake_energy.flight.mpc.Mpc`).

A re-plan is the plan's own problem, read back from its description
(:meth:`~drake_energy.problems.Problem.from_dict`, so every term of it is re-planned too),
with three changes: it starts from the measured state
(any velocities, angles and rotor speeds, not hover); it minimises the energy over the rest
of the flight (a shrinking horizon: what remains of a fixed end time; a free end time is
re-optimised within what remains of the problem's bounds; an energy budget's or a fastest
flight's end time is kept, so the re-plan arrives when planned, on no more energy than
planned); and with a wind estimate its vehicle flies in that wind (through the vehicle's
reference drag).  It is transcribed on a small mesh (31 knots) with the rotor speeds
bounded between every pair of knots and the world's terms (floor, geofence, obstacles'
clearance) kept at the quarter points of every interval but the first (``INTERIOR_POINTS``;
the first starts at the measured state), and warm-started from the last plan shifted in
time (with ``warm_multipliers``, from its multipliers too, held by the replanner's
:class:`~drake_energy.Planner`, whose cancel token stops its re-plans).  The re-plans of one
flight share one program structure, so the exact-Hessian backend builds its solver once
(:mod:`drake_energy.solvers.ipopt`) and walks their templates and dynamics once; and they
share one program (:meth:`Replanner.transcription`): transcribed once with its time steps
variables pinned by bounds, each later re-plan sets its start and its end time (a fixed
one, or a free one's bounds) as bounds (:mod:`drake_energy.transcription.restart`) and the
backend, which keeps its translation, re-reads them, so a re-plan pays its guess, IPOPT's
iterations and the extraction.  A problem that differs otherwise (a wind estimate's
vehicle, a floor lowered to the vehicle, an energy budget's new budget, the switch of a
free end time to a fixed one) is transcribed anew.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError, Interrupted
from ..core.session import Budget
from ..models import model_of
from ..problems import PlanarProblem, Problem
from ..problems.modes import described_mode
from ..outputs.results import Result
from ..pipeline import Planner
from ..transcription import SolveOptions, Transcription


# where a re-plan keeps the world inside each interval too (fractions of the interval): a
# 31-knot mesh's intervals are long, and its path cut a pole's clearance between knots
INTERIOR_POINTS = (0.25, 0.5, 0.75)
# extra IPOPT options of every re-plan: MUMPS without its scalings (solvers.ipopt; a
# scenario-1 re-plan's IPOPT CPU 23 -> 17 ms, the same iterations).  (MUMPS's AMD ordering,
# ("mumps_pivot_order", 0), halved a sphere re-plan's IPOPT time, but lost the courtyard's
# flight in wind: not set)
SOLVER_OPTIONS = (("mumps_permuting_scaling", 0), ("mumps_scaling", 0))
# a real-time-iteration re-plan's iterate is adopted if no constraint row (dynamics, rotor
# bounds, the world's rows with their margin) is violated by more than this (scaled units:
# metres, rotor speeds / hover speed)
RTI_FEASIBILITY = 1e-4
CLOCKS = ("simulated", "wall")  # ReplanSettings.clock: how a re-plan's delay is measured


@dataclass(frozen=True)
class ReplanSettings:
    """How the controller re-plans: every ``period`` [s] of flight, on ``knots`` knots, to
    IPOPT's ``tol`` in at most ``max_iterations``; no re-plan once less than
    ``min_horizon_s`` [s] remains (the last plan is flown to the end); ``estimate_wind``:
    plan in the constant wind estimated from the last period's acceleration residual;
    ``warm_multipliers``: start IPOPT from the last converged re-plan's multipliers too;
    ``world_margin_m`` [m]: each re-plan keeps the world this much further than the plan
    (its knots after the first and its interior points; the flight is checked against the
    plan's own world); ``rti_iterations``: real-time iterations, at most that many IPOPT
    iterations a re-plan, its iterate usable when feasible (:data:`RTI_FEASIBILITY`).

    Each re-plan's solve is a delay in the flight (:mod:`.mpc` flies the old plan meanwhile)
    and has a budget ``time_budget_s`` [s] (None: the period; at most the period).  With
    ``clock`` "simulated" (the default: the same input gives the same flight on any machine
    at any load) the delay is ``latency_s + iterations x iteration_cost_s`` of simulated
    time, and IPOPT is capped at the iterations that fit in the budget; with "wall" (for
    real-time use) it is the re-plan's measured wall time, and IPOPT's wall time is capped
    at the budget.  The adoption rule is :func:`~drake_energy.flight.mpc.adopted`."""

    period: float = 0.5
    knots: int = 31
    time_budget_s: float | None = None
    max_iterations: int = 200
    min_horizon_s: float = 1.0
    estimate_wind: bool = False
    tol: float = 1e-6  # IPOPT's tolerance on the scaled re-plan (the plan's solve: 1e-8)
    clock: str = "simulated"
    # start IPOPT from the last converged re-plan's multipliers too (off: from the shifted
    # plan only); measured (benchmarks/bench_replan.py) it saves iterations where a re-plan
    # is nearly the last one and costs convergence where the horizon's knots move far
    warm_multipliers: bool = False
    # the re-plans' derivative blocks compiled to C (solvers.compiled, SolveOptions.compiled):
    # the same iterations, each cheaper; the first flight of a program structure on a
    # machine pays the compiler (the m100's forward-flight re-plans: minutes)
    compiled: bool = False
    # real-time iterations: at most this many IPOPT iterations per re-plan, and the last
    # iterate adopted when it keeps every constraint row to RTI_FEASIBILITY (converged or
    # not), as acados' RTI adopts its one SQP step; None: solve to the tolerance
    rti_iterations: int | None = None
    # the world (floor, geofence walls, obstacles' clearance) kept this much further in
    # every re-plan [m]: room for the tracking error and for the path between the interior
    # points (a courtyard re-plan cut a box's clearance by 2-7 mm between them, and its
    # tracked flight by 2 mm); the flight is checked against the plan's own world
    world_margin_m: float = 0.02
    # the modelled solve's wall time: a fixed cost (building the transcription) plus one
    # per IPOPT iteration [s] (the defaults: benchmarks/bench_track.py, DESIGN.md,
    # "Measurements behind the design")
    latency_s: float = 0.025
    iteration_cost_s: float = 0.005

    def __post_init__(self):
        for name, flag in (("period", "--replan-period"), ("min_horizon_s", "min_horizon_s"),
                           ("time_budget_s", "--replan-budget"),
                           ("iteration_cost_s", "--replan-iteration-cost")):
            value = getattr(self, name)
            if value is None and name == "time_budget_s":
                continue
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise InputError(f"{flag} must be a positive number of seconds, got {value}")
        if not (isinstance(self.world_margin_m, (int, float))
                and np.isfinite(self.world_margin_m) and 0 <= self.world_margin_m <= 1):
            raise InputError("--replan-margin must be a number of metres from 0 to 1, got "
                             f"{self.world_margin_m}")
        if not (isinstance(self.latency_s, (int, float)) and np.isfinite(self.latency_s)
                and self.latency_s >= 0):
            raise InputError("--replan-latency must be a number of seconds >= 0, got "
                             f"{self.latency_s}")
        if self.rti_iterations is not None and not (
                isinstance(self.rti_iterations, int) and 1 <= self.rti_iterations <= 1000):
            raise InputError("--replan-rti must be a number of IPOPT iterations from 1 to "
                             f"1000, got {self.rti_iterations}")
        if not isinstance(self.knots, int) or not 5 <= self.knots <= 201:
            raise InputError("re-plan knots (--replan-knots) must be an integer from 5 to "
                             f"201, got {self.knots}")
        if self.clock not in CLOCKS:
            raise InputError(f"--replan-clock must be one of {', '.join(CLOCKS)}, got "
                             f"{self.clock!r}")
        if self.budget_s > self.period:
            raise InputError(f"--replan-budget {self.budget_s:g} s is longer than the period "
                             f"(--replan-period {self.period:g} s): one re-plan at a time")
        if self.clock == "simulated" and self.iteration_cap < 1:
            raise InputError(
                f"--replan-budget {self.budget_s:g} s leaves no IPOPT iteration after the "
                f"modelled latency ({self.latency_s:g} s + {self.iteration_cost_s:g} s per "
                "iteration): raise it")

    @property
    def budget_s(self) -> float:
        """The budget of one re-plan's delay [s] (simulated or wall time, by ``clock``)."""
        return float(self.time_budget_s if self.time_budget_s is not None else self.period)

    @property
    def iteration_cap(self) -> int:
        """IPOPT's iteration limit per re-plan: ``max_iterations`` (with real-time
        iterations ``rti_iterations``), and with the simulated clock no more than fit in the
        budget after the latency."""
        cap = int(self.max_iterations if self.rti_iterations is None
                  else min(self.max_iterations, self.rti_iterations))
        if self.clock == "wall":
            return cap
        fit = int(np.floor((self.budget_s - self.latency_s) / self.iteration_cost_s + 1e-9))
        return min(cap, fit)

    def delay_s(self, iterations: int | None, wall_seconds: float) -> float:
        """A re-plan's delay [s]: modelled from its IPOPT ``iterations`` (simulated clock;
        a re-plan refused before IPOPT: the latency) or its ``wall_seconds`` (wall clock)."""
        if self.clock == "wall":
            return float(wall_seconds)
        return float(self.latency_s + (iterations or 0) * self.iteration_cost_s)


def check_replannable(result: Result, settings: ReplanSettings = ReplanSettings()) -> None:
    """Refuse (InputError) a result whose flight cannot be re-planned as ``settings`` ask:
    waypoints, no problem of the package's time modes, or a wind estimate for the planar
    model."""
    p = result.problem or {}
    if p.get("via"):
        raise InputError("re-planning a flight with waypoints is not supported: track it "
                         "with --controller tvlqr")
    try:
        described_mode(p)
    except InputError as e:
        raise InputError(f"this result has no problem to re-plan (kind {p.get('kind')!r}: "
                         f"{e}): was it written by solve --out?") from None
    if settings.estimate_wind and len(p["goal"]) != 3:
        raise InputError("the wind estimate (--estimate-wind) is for the 3D model (the planar "
                         "model has its own drag and no wind)")


def in_wind(vehicle, wind):
    """``vehicle`` in the constant ``wind`` [m/s, world], through its drag or, without any,
    its reference drag (the drag a flown vehicle meets in wind)."""
    drag = vehicle.drag if any(vehicle.drag) else vehicle.reference_drag
    return vehicle.in_air(drag=drag, wind=tuple(float(c) for c in wind))


class _StartsFromState:
    """A problem whose start is the given state ``initial`` (n_x, SI), not hover or rest."""

    @property
    def x_start(self) -> np.ndarray:
        return np.asarray(self.initial, float)


@dataclass(frozen=True)
class _FromState(_StartsFromState, Problem):
    initial: tuple = ()


@dataclass(frozen=True)
class _PlanarFromState(_StartsFromState, PlanarProblem):
    initial: tuple = ()


@dataclass
class Replan:
    """One re-plan: the flight time ``t`` [s] it started at, its ``plan`` (a Result in local
    time from 0, or None), whether it converged and then whether it was adopted (``ok``),
    IPOPT's ``iterations``, the wall ``seconds`` of the whole re-plan (its problem,
    transcription, translation, IPOPT and extraction; in :class:`~.mpc.Mpc` also the
    adoption's world and tube checks), ``why`` it was not adopted, its ``delay_s`` [s]
    (:meth:`ReplanSettings.delay_s`), the flight time it was flown from (``adopted_at``
    [s], None if not adopted) and the process's CPU time over the same span as ``seconds``
    (``cpu_seconds`` [s]: on a machine shared by other processes the wall time waits for a
    core, the CPU time does not)."""

    t: float
    plan: Result | None
    ok: bool
    iterations: int | None
    seconds: float
    why: str = ""
    delay_s: float = 0.0
    adopted_at: float | None = None
    cpu_seconds: float = 0.0


class Replanner:
    """The rest of ``result``'s flight, planned again from a measured state for ``vehicle``
    (the planned vehicle: :func:`~drake_energy.flight.tracking.planned_vehicle`); its
    ``planner`` is the session of the flight's re-plans (their options, warm multipliers
    and cancel token)."""

    def __init__(self, result: Result, vehicle, settings: ReplanSettings = ReplanSettings()):
        check_replannable(result, settings)
        p = result.problem
        self.result, self.vehicle, self.settings = result, vehicle, settings
        self.tf = float(result.t[-1])
        # the plan's own problem: its state bounds, its world, its terms
        self.planned = Problem.from_dict(p, vehicle=vehicle)
        self.latest_end = self.planned.time.latest_end(self.tf)  # [s]
        self.lower, self.upper = self.planned.state_lower_upper()
        self.world = self.planned.world
        # no session budget: each re-plan's own cap (its iterations, or its wall time with
        # --replan-clock wall) is in its options, the same for every re-plan, so that the
        # flight keeps one built solver
        self.planner = Planner(self.planned, self.options(), budget=Budget())
        self.scaling = None  # the re-plans' units: the first re-plan's (see replan)
        self.program: Transcription | None = None  # the kept program (transcription)

    def _problem(self, mode, x, vehicle, world):
        """The plan's problem from the state ``x`` (n_x, SI) with the time mode ``mode``."""
        base, m = self.planned, model_of(vehicle)
        fields = {f.name: getattr(base, f.name) for f in dataclasses.fields(base)}
        fields.update(vehicle=vehicle, time=mode, world=world,
                      initial=tuple(float(c) for c in x),
                      start=tuple(float(x[i]) for i in m.position))
        if m.dimension == 2:
            return _PlanarFromState(**fields)
        return _FromState(**dict(fields, start_yaw=float(x[m.state_names.index("psi")])))

    def mode(self, t: float, end: float, energy_left_J: float | None = None):
        """The re-plan's time mode at flight time ``t`` [s], the current plan ending at
        ``end`` [s]: what remains of that end time, or for a free end time what remains of
        the problem's bounds; an energy budget: what the plan in force leaves of it
        (``energy_left_J`` [J])."""
        return self.planned.time.remaining(t, end, self.settings.min_horizon_s,
                                           energy_left_J)

    def energy_left(self, t: float, previous: Result, previous_t0: float) -> float | None:
        """What the plan ``previous`` (started at flight time ``previous_t0`` [s]) has left
        of its energy at flight time ``t`` [s]: its energy less its energy state's value
        then [J]; None where its energy state is not what its budget counts (drives that
        cannot regenerate: the budget is the drawn energy)."""
        if not self.planned.regeneration or "energy_J" not in previous.state_names:
            return None
        k = previous.state_names.index("energy_J")
        spent = float(previous.sample([t - previous_t0])[0][0, k])
        return float(previous.energy_J) - spent

    def problem(self, t: float, x, wind=None, end: float | None = None,
                energy_left_J: float | None = None):
        """The re-plan's problem at flight time ``t`` [s] from the state ``x`` (n_x, SI),
        in the constant ``wind`` [m/s] (None: the plan's air); ``end`` the current plan's
        end time [s] (None: the original plan's); ``energy_left_J`` what the plan in force
        leaves of its energy [J] (:meth:`energy_left`)."""
        v = self.vehicle if wind is None else in_wind(self.vehicle, wind)
        clipped = np.clip(np.asarray(x, float), self.lower, self.upper)  # rotors on w_max
        world, z = self.world, float(clipped[model_of(v).position[-1]])
        if world.floor is not None and z < world.floor:
            # sunk below the floor (the simulation has no ground): plan back up from there
            world = dataclasses.replace(world, floor=z - 1e-3)
        return self._problem(self.mode(t, self.tf if end is None else end, energy_left_J),
                             clipped, v, world)

    def options(self) -> SolveOptions:
        """The re-plans' solve: their knots, iteration cap (or wall-time budget) and
        tolerance."""
        s = self.settings
        return SolveOptions(knots=s.knots, max_iterations=s.iteration_cap,
                            time_limit_s=s.budget_s if s.clock == "wall" else None,
                            tol=s.tol, constr_viol_tol=s.tol, solver_options=SOLVER_OPTIONS,
                            compiled=s.compiled)

    def transcription(self, problem) -> Transcription:
        """The re-plan's program for ``problem``: the flight's kept program restarted from
        its start and end time (:meth:`~drake_energy.transcription.Transcription.restart`:
        new bounds, the same solver translation), or transcribed anew where the problem
        differs otherwise (a wind estimate's vehicle, a sunk floor, another time mode; with
        a wind estimate, whose vehicle changes every re-plan, no program is kept)."""
        kept = self.program
        if kept is not None and kept.options == self.planner.options and kept.restart(
                problem):
            return kept
        tr = Transcription(problem, self.planner.options, between_knots="all",
                           interior_points=INTERIOR_POINTS,
                           world_margin=self.settings.world_margin_m, scaling=self.scaling,
                           variable_steps=not self.settings.estimate_wind)
        self.program = tr if tr.variable_steps else None
        return tr

    def guess(self, tr: Transcription, t: float, horizon: float, previous: Result,
              previous_t0: float) -> None:
        """The re-plan ``tr``'s guess: the rest of the plan ``previous`` (started at flight
        time ``previous_t0`` [s]) from flight time ``t`` [s] over ``horizon`` [s], from the
        re-plan's start state."""
        ts = np.linspace(0.0, horizon, 4 * tr.options.knots)
        xs, us = previous.sample(ts + (t - previous_t0))
        xs = xs[:, :tr.model.n_x]
        xs[0] = tr.problem.x_start
        tr.set_initial_guess(ts, xs, us)

    def replan(self, t: float, x, previous: Result, previous_t0: float,
               wind=None) -> Replan:
        """Solve the rest of the flight from ``x`` at ``t`` [s], warm from ``previous`` (a
        plan starting at flight time ``previous_t0`` [s]); never raises for a failed
        solve or a state the problem refuses (the Replan says why); a cancelled session
        (``planner.cancel()``, the command line's Ctrl-C) raises
        :class:`~drake_energy.core.errors.Interrupted`.  ``ok``: converged
        (whether it is adopted is the controller's rule, :func:`.mpc.adopted`)."""
        start, cpu = time.perf_counter(), time.process_time()
        end = previous_t0 + float(previous.t[-1])
        try:
            problem = self.problem(t, x, wind, end, self.energy_left(t, previous, previous_t0))
        except InputError as e:
            return Replan(t, None, False, None, time.perf_counter() - start, str(e),
                          cpu_seconds=time.process_time() - cpu)
        horizon = end - t  # the guess: the rest of the current plan
        tr = self.transcription(problem)
        self.scaling = tr.scaling
        self.guess(tr, t, horizon, previous, previous_t0)
        solved = self.planner.run(tr)
        if self.planner.cancelled:  # Ctrl-C (or a caller's cancel) stopped its IPOPT: the
            # flight is stopped, not flown on with the re-plans counted as not converged
            raise Interrupted(f"the re-plan at t = {t:.2f} s was stopped after "
                              f"{solved.iterations} IPOPT iterations")
        plan = tr.extract(solved, costates=False)  # a re-plan's costates: not used
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
        ok = bool(plan.solver_converged)
        if ok and self.settings.warm_multipliers:  # the next re-plan starts from them
            self.planner.multipliers = solved.multipliers
        why = "" if ok else f"not converged: {plan.solver_status}"
        violation = solved.constraint_violation
        if (not ok and self.settings.rti_iterations is not None and violation is not None
                and "interrupted" not in plan.solver_status):  # interrupted: as it says
            if violation <= RTI_FEASIBILITY:
                ok, why = True, ""  # a real-time iterate that keeps every row
            else:
                why = (f"not feasible after {plan.iterations} real-time iterations: a row "
                       f"violated by {violation:.3g} > {RTI_FEASIBILITY:g}")
        return Replan(t, plan, ok, plan.iterations, seconds, why, cpu_seconds=cpu)
