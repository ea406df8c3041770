"""Time modes: how long the flight lasts and what it minimizes (morbidi2016).

Each mode says its end-time bounds, adds its objective (or budget) to a transcription and
checks its own promise on the verified flight, like every other problem term
(:mod:`.terms`):

* :class:`FixedTime` (eq. 10): minimum energy, end time tf;
* :class:`FreeTime`: minimum energy, end time in [tf_min, tf_max];
* :class:`FixedEnergy` (eq. 12): the isoperimetric x17(tf) = E_tot, minimize
  int(eta + a'Qa) dt with Q = effort_weight * I;
* :class:`MinimumTime`: the fastest flight within the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError, InputTypeError
from ..core.registry import build, find, register, registered, type_name

MAX_FLIGHT_S = 3600.0  # no battery of these vehicles lasts an hour of hover [s]


class _Mode:
    """What every time mode answers (subclasses are frozen dataclasses, registered by their
    import path and their ``kind`` for :func:`mode_from_dict`:
    :mod:`drake_energy.core.registry`)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.kind:
            register(cls, cls.kind)

    kind = ""  # the problem's ``kind`` in results: fixed_time, free_time, ...
    energy_objective = True  # the objective is energy [J] (else time [s])
    takes_waypoints = True
    # How the solve treats it (read by drake_energy.pipeline; a new mode sets its own):
    refusals: tuple = ()  # the pipeline's refusals before the solve: "end_time", "energy_budget"
    scale_at_rotor_limit = False  # objective scaled when the guess rides w_max (rotor_bounds)
    rotor_limit_retry = False  # a failed solve is retried with the objective scaled
    short_first_try = False  # the unscaled first try is cut short (rotor_bounds.MIN_TIME_FIRST)
    bounds_every_interval = False  # rotor bounds between every pair of knots from the start
    cruise_guess = False  # start from a speed-up / cruise / stop guess on a mesh dense on its
    # ramps (transcription.guesses.cruise_guess, cruise_mesh), not the routed flatness guess
    # MPC re-plans whose path leaves the flight's tube round the plan are discarded (a mode
    # whose optima are many: an energy budget's loops, flight.mpc.leaves_tube)
    replans_in_tube = False
    # IPOPT's barrier started here and lowered monotonically (pipeline.steps.small_barrier),
    # not IPOPT's adaptive start: for a mode whose guess is nearly feasible and whose
    # objective is of order one with small gradients (None: IPOPT's default)
    start_barrier: float | None = None
    # what a flight whose motors need more than the pack's voltage may change (the CLI's
    # line when the check motor_voltage fails)
    over_voltage_advice = ("start fuller (--battery-soc), fly slower (a longer --tf), or give "
                           "the vehicle more cells")
    # IPOPT's cold start with each bound multiplier at this mu over the guess's slack to its
    # bound (its "mu-based" start) and the barrier from it, adaptive after as always
    # (pipeline.steps.interior_start, for hard ends only); None: IPOPT's own start, every
    # multiplier 1 and mu 0.1
    start_multipliers: float | None = None
    # A fine mesh (pipeline.planner.Planner.starting_guess) starts from the optimum on
    # rotor_bounds.LIMIT_COARSE_KNOTS knots, up the mesh ladder, for hard ends; every solve
    # from that optimum (the rungs, the fine solve, its between-knot passes) starts IPOPT's
    # bound multipliers at ``coarse_start`` over the guess's slack (pipeline.steps.
    # interior_start): the guess is a near optimum, and IPOPT's own start (every multiplier
    # 1, mu 0.1) threw it away.  None: no coarse start (but the world's and the rotor limit's).
    coarse_start: float | None = None

    @property
    def energy_budget_J(self) -> float | None:
        """The energy the flight must spend [J], or None (no budget)."""
        return None

    def validate(self, problem) -> None:
        """Refuse (InputError) a problem this mode cannot be posed with."""

    def continuation(self, problem):
        """A problem whose optimum starts this one's solve, or None (the flatness guess)."""
        return None

    def route_tf(self, legs, tf: float) -> float:
        """End time [s] of a routed guess along ``legs`` (M, dim) [m] whose straight-line
        guess took ``tf``: a gentle pace on each leg, within the bounds."""
        pace = sum(max(1.5, 2.0 * np.sqrt(np.linalg.norm(leg))) for leg in legs)
        return float(np.clip(pace, *self.tf_bounds))

    def remaining(self, t: float, end: float, min_horizon_s: float,
                  energy_left_J: float | None = None):
        """The time mode of a re-plan at flight time ``t`` [s] of a plan ending at ``end``
        [s]: what remains of that end time.  ``energy_left_J``: what the plan in force has
        left of its energy [J] (a mode with a budget re-plans with it)."""
        return FixedTime(end - t)

    def latest_end(self, planned_tf: float) -> float:
        """The latest end time [s] of a re-planned flight planned to end at ``planned_tf``."""
        return planned_tf

    @property
    def fixed_tf(self) -> float | None:
        """The end time [s] when it is fixed, else None."""
        return None

    @property
    def tf_bounds(self) -> tuple:
        """(lower, upper) end time [s]."""
        return self.tf_min, self.tf_max

    def tf_guess(self, problem) -> float:
        """End time [s] to build the initial guess with: a gentle pace, within bounds."""
        dist = float(np.linalg.norm(np.subtract(problem.goal, problem.start)))
        return float(np.clip(max(2.0, 2.0 * math.sqrt(max(dist, 1e-3))), *self.tf_bounds))

    def describe(self) -> dict:
        """Its type key and its fields (JSON data; :func:`mode_from_dict` inverts it)."""
        return {"type": type_name(type(self)),
                **{k: getattr(self, k) for k in self.__dataclass_fields__}}

    def add_to(self, tr) -> None:
        """The objective: the energy spent (in the transcription's energy unit)."""
        tr.add_final_cost("energy")

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The end time [s] within the mode's bounds: (report fields, checks)."""
        lo, hi = self.tf_bounds
        tf = float(flight.result.tf_s)
        ok = lo * (1 - 1e-9) - 1e-9 <= tf <= hi * (1 + 1e-9) + 1e-9
        return dict(end_time_s=tf, end_time_bounds_s=[lo, hi]), dict(end_time=bool(ok))


# The cold start of a fixed-time flight with hard ends (FixedTime.start_multipliers).  In
# the program's units (transcription.scaling: the objective in hover energies of one mean
# interval, rotor speeds in hover speeds) IPOPT's default multipliers of 1 price every
# rotor-speed and rotor-acceleration bound at an interval's hover energy per hover speed,
# and its first complementarity is near 1, where the flatness guess is off those bounds
# (multipliers 0 at the optimum of a flight that does not ride them).  Each multiplier at
# mu / its slack instead, mu a thousandth of that unit: one number for every vehicle,
# because the units are the vehicle's.  Free time, soft ends and waypoints keep IPOPT's
# start (slower with this one, or run away: the measurements are in DESIGN.md), but a free
# end time's solves from its coarse optimum (FreeTime.coarse_start) take it too.
START_MULTIPLIERS_MU = 1e-3


@dataclass(frozen=True)
class FixedTime(_Mode):
    """Minimum energy with fixed end time tf [s]."""

    tf: float
    kind = "fixed_time"
    refusals = ("end_time",)
    scale_at_rotor_limit = True
    rotor_limit_retry = True
    start_multipliers = START_MULTIPLIERS_MU

    def __post_init__(self):
        _check_time("the end time tf (--tf)", self.tf)

    def route_tf(self, legs, tf: float) -> float:
        return tf

    @property
    def fixed_tf(self) -> float:
        return self.tf

    @property
    def tf_bounds(self) -> tuple:
        return self.tf, self.tf

    def tf_guess(self, problem) -> float:
        return self.tf


@dataclass(frozen=True)
class FreeTime(_Mode):
    """Minimum energy with the end time free, tf_min <= tf <= tf_max [s]."""

    tf_min: float
    tf_max: float
    kind = "free_time"
    # From the flatness guess a fine mesh ran to the iteration limit (solve --goal 2 1 1
    # --free-time at 101 and 241 knots: IPOPT's first steps of 1e3-1e4 hover speeds per
    # second into rotor accelerations whose collocated power runs the energy negative) or
    # crawled (the interior start: 1024 iterations at 241 knots); see DESIGN.md
    coarse_start = START_MULTIPLIERS_MU

    def __post_init__(self):
        _check_time_range(self.tf_min, self.tf_max)

    def continuation(self, problem):
        """For a soft end (a terminal penalty), the fixed-end-time problem at the guess
        time: with the penalty the objective is very stiff in T, and from the flatness
        guess alone IPOPT finds poor local minima (DESIGN.md).  A hard end does not need
        it."""
        if not problem.terminal_weight:
            return None
        from dataclasses import replace
        return replace(problem, time=FixedTime(problem.tf_guess()))

    def remaining(self, t: float, end: float, min_horizon_s: float,
                  energy_left_J: float | None = None):
        """What remains of the bounds (the end time re-optimised), at least half the
        shortest horizon; the plan's end time when nothing remains of them."""
        lo = max(self.tf_min - t, 0.5 * min_horizon_s)
        hi = self.tf_max - t
        return FreeTime(lo, hi) if hi > lo else FixedTime(end - t)

    def latest_end(self, planned_tf: float) -> float:
        return self.tf_max

    def check(self, flight, tol) -> tuple[dict, dict]:
        """Within the bounds and, where the method reports dJ*/dT [J/s] (the indirect
        method's secant on T; a direct solve's end time is a decision variable of a
        converged KKT point), stationary in T: |dJ*/dT| <= END_TIME_SENSITIVITY J / T in
        the interior, or the bound active with the sign that holds it there."""
        fields, checks = super().check(flight, tol)
        g = flight.result.extra.get("dJ_dT")
        if g is None:
            return fields, checks
        T, J = flight.result.tf_s, flight.result.objective_J or flight.result.energy_J
        slack = END_TIME_SENSITIVITY * abs(J) / T
        at_lo, at_hi = T <= self.tf_min * (1 + 1e-6), T >= self.tf_max * (1 - 1e-6)
        ok = (g >= -slack if at_lo else True) and (g <= slack if at_hi else True) and (
            at_lo or at_hi or abs(g) <= slack)
        fields.update(end_time_dJ_dT_J_s=float(g), end_time_dJ_dT_allowed_J_s=slack)
        checks["end_time_stationary"] = bool(ok)
        return fields, checks


# |dJ*/dT| T / J allowed at a free end time: a 1 % longer flight may change J by 0.1 %
# (morbidi2021 Table II, indirect: Cases 1, 3, 4 at 0.011, 0.027, 0.084; Case 2 stopped by
# its time budget at 2.38 s: 1.33)
END_TIME_SENSITIVITY = 0.1


@dataclass(frozen=True)
class FixedEnergy(_Mode):
    """Fixed energy E_tot [J], free end time: minimize int(eta + w a'a) dt, eq. (12)."""

    energy_J: float
    eta: float = 1.0  # weight on elapsed time [-]
    effort_weight: float = 0.0  # Q = effort_weight * I [s^4/rad^2]
    tf_min: float = 0.5
    tf_max: float = 100.0
    kind = "fixed_energy"
    energy_objective = False
    refusals = ("energy_budget",)
    replans_in_tube = True

    @property
    def energy_budget_J(self) -> float:
        return self.energy_J

    def validate(self, problem) -> None:
        """With no effort weight, a rotor-acceleration bound is needed (said in the flags a
        user types: --effort-weight's default is 0, so it is offered, not blamed)."""
        if self.effort_weight == 0 and problem.accel_bound is None:
            raise InputError(
                "--energy-budget needs --max-rotor-accel (e.g. 1000 rad/s^2, "
                "ganchaudhuri's for the Phantom 2's motor) or a positive --effort-weight: "
                "without either, rotor-acceleration chattering burns any budget arbitrarily "
                "fast, so no fastest flight exists (morbidi2016 scenario 3 as printed)")

    def route_tf(self, legs, tf: float) -> float:
        return tf

    def remaining(self, t: float, end: float, min_horizon_s: float,
                  energy_left_J: float | None = None):
        """What the plan in force has left of the budget (``energy_left_J`` [J]), spent as
        fast as it can be, the end time free within what remains of the bounds (at least
        half the shortest horizon): the rest of an optimum is the optimum of the rest, so a
        re-plan from the plan's state keeps the plan (a re-plan that minimised the energy to
        the end time left scenario 3's path by 10-15 m).  Without ``energy_left_J``, or
        nothing left of the bounds, the minimum energy to the plan's end time."""
        lo, hi = max(self.tf_min - t, 0.5 * min_horizon_s), self.tf_max - t
        if energy_left_J is None or not energy_left_J > 0 or not hi > lo:
            return FixedTime(end - t)
        from dataclasses import replace
        return replace(self, energy_J=float(energy_left_J), tf_min=lo, tf_max=hi)

    def latest_end(self, planned_tf: float) -> float:
        return self.tf_max

    def __post_init__(self):
        _check_positive("the energy budget (--energy-budget)", self.energy_J)
        if not (self.eta >= 0 and self.effort_weight >= 0 and self.eta + self.effort_weight > 0):
            raise InputError("eta and the effort weight (--eta, --effort-weight) must be >= 0 "
                             f"and not both zero, got eta={self.eta}, effort weight="
                             f"{self.effort_weight}")
        _check_time_range(self.tf_min, self.tf_max)

    def tf_guess(self, problem) -> float:
        # Hover dominates the power: the budget lasts about E_tot / P_hover seconds.
        from ..models.dynamics import hover_power
        return float(np.clip(self.energy_J / hover_power(problem.vehicle), *self.tf_bounds))

    def add_to(self, tr) -> None:
        """x17(tf) = E_tot, and the running cost int(eta + w a'a) dt."""
        tr.subject_to("energy", self.energy_J, self.energy_J, grid="final")
        n_u, w_ref = tr.model.n_u, tr.w_ref
        tr.add_running_cost(lambda v: self.eta + self.effort_weight * w_ref**2
                            * sum(v[j] * v[j] for j in range(n_u)))

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The re-simulated energy spends the budget (to the energy tolerance)."""
        fields, checks = super().check(flight, tol)
        spent = flight.energy_resimulated_J
        rel = abs(spent - self.energy_J) / self.energy_J
        fields.update(energy_budget_J=self.energy_J, energy_budget_rel_error=rel)
        checks["energy_budget"] = bool(rel <= tol.energy_rel)
        return fields, checks


@dataclass(frozen=True)
class MinimumTime(_Mode):
    """The fastest flight within the rotor and state limits: minimize tf [s] in
    [tf_min, tf_max] (the energy is whatever it takes)."""

    tf_min: float = 0.05
    tf_max: float = 120.0
    kind = "minimum_time"
    energy_objective = False
    takes_waypoints = False
    rotor_limit_retry = True
    short_first_try = True
    bounds_every_interval = True  # it rides the rotor bounds everywhere

    def __post_init__(self):
        _check_time_range(self.tf_min, self.tf_max)

    def add_to(self, tr) -> None:
        """Minimize the end time (the sum of the time steps)."""
        tr.add_time_cost()


@dataclass(frozen=True)
class MaxRange(_Mode):
    """Fly as far as an energy budget allows along a heading: hover to hover, the end
    position free along the heading (and on its line: no cross-track offset), the end time
    free in [tf_min, tf_max]; maximize the distance flown.

    ``energy_J`` [J] is what the battery gives down to its reserve; the vehicle's energy
    (motors and avionics, ``dynamics.total_power``) must not exceed it.  ``range_guess_m`` [m] and
    ``tf_guess_s`` [s] (the steady best-range flight,
    :mod:`drake_energy.performance.endurance`) place
    the guess; the problem's ``goal`` is that guess's end.
    """

    energy_J: float
    heading_rad: float = 0.0  # direction of the flight from +x towards +y [rad]
    tf_min: float = 0.5
    tf_max: float = MAX_FLIGHT_S
    tf_guess_s: float | None = None
    reserve_pct: float = 0.0  # the battery's reserve the budget leaves [%] (for the record)
    kind = "max_range"
    energy_objective = False
    over_voltage_advice = ("keep the rotors slower (--headroom PCT), land with more charge (a "
                           "larger --reserve), or give the vehicle more cells")
    takes_waypoints = False
    bounds_every_interval = True  # it rides the rotor bounds, as the fastest flight does
    cruise_guess = True
    free_goal_states = ("x", "y")  # along the heading (and the cross-track by a row)
    # The cruise guess is nearly feasible and the range's gradient is 1/D per metre: IPOPT's
    # adaptive barrier (0.1 at the start) outweighed it and threw the guess away (the
    # full-pack Phantom 2: 102 / 72 / 65 / 544 iterations at 31 / 41 / 61 / 101 knots);
    # started at the warm start's barrier (solvers.ipopt.WARM_OPTIONS) 34 / 33 / 32 / 42
    start_barrier = 1e-5

    def __post_init__(self):
        _check_positive("the energy budget", self.energy_J)
        if not (isinstance(self.heading_rad, (int, float)) and math.isfinite(self.heading_rad)):
            raise InputError(f"the heading (--heading) must be a finite angle, got "
                             f"{self.heading_rad!r}")
        _check_time_range(self.tf_min, self.tf_max)

    @property
    def heading_deg(self) -> float:
        return math.degrees(self.heading_rad)

    @property
    def direction(self) -> tuple:
        return math.cos(self.heading_rad), math.sin(self.heading_rad)

    def tf_guess(self, problem) -> float:
        if self.tf_guess_s is not None:
            return float(np.clip(self.tf_guess_s, *self.tf_bounds))
        return super().tf_guess(problem)

    def along(self, problem, x, y):
        """Distance [m] along the heading and off it (cross-track) from the start."""
        c, s = self.direction
        dx, dy = x - problem.start[0], y - problem.start[1]
        return c * dx + s * dy, -s * dx + c * dy

    def add_to(self, tr) -> None:
        """The budget and the end on the heading's line; the objective: the distance along
        it (in units of the guess's, so of order one)."""
        p = tr.problem
        c, s = self.direction
        x0, y0 = p.start[0], p.start[1]
        xy = tr.model.position[:2]
        line = -s * x0 + c * y0
        tr.subject_to(lambda v: [-s * v[0] + c * v[1]], [line], [line], grid="final",
                      states=xy, key="heading")
        tr.subject_to("energy", -np.inf, self.energy_J, grid="final")
        scale = max(float(np.linalg.norm(np.subtract(p.goal, p.start))[()]), 1.0)
        tr.add_final_cost(lambda v: -(c * v[0] + s * v[1]) / scale, states=xy)

    def check(self, flight, tol) -> tuple[dict, dict]:
        """The replay spends no more than the budget (to the energy tolerance); the end is
        on the heading's line (the optimum's last knot); the range, at the knot and in the
        replay."""
        fields, checks = super().check(flight, tol)
        p, r = flight.problem, flight.result
        spent = flight.energy_resimulated_J
        knot_along, knot_cross = self.along(p, r.x[-1, 0], r.x[-1, 2])
        sim_along, sim_cross = self.along(p, flight.sim["x"][-1, 0], flight.sim["x"][-1, 2])
        fields.update(energy_budget_J=self.energy_J, energy_spent_J=spent,
                      range_m=float(knot_along), range_replay_m=float(sim_along),
                      cross_track_m=float(knot_cross), cross_track_replay_m=float(sim_cross),
                      heading_rad=self.heading_rad)
        checks["energy_budget"] = bool(spent <= self.energy_J * (1 + tol.energy_rel))
        checks["on_heading"] = bool(abs(knot_cross) <= tol.position_m)
        # the budget is the pack's: its motors within the pack's terminal voltage all along,
        # as a flight with the battery in its plan (solve --reserve) is checked
        from .battery import pack_motor_voltage_check
        more, check = pack_motor_voltage_check(flight, tol)
        fields.update(more)
        checks.update(check)
        return fields, checks


def mode_from_dict(d: dict):
    """The time mode a ``describe()`` wrote: its class by its type key (its import path) or,
    in files written before, by the ``kind`` of a problem's description, whose other keys
    are ignored."""
    if "type" in d:
        return build(mode_class(d["type"]), d, "time mode", skip=("type", "kind"))
    cls = mode_class(d.get("kind"))
    return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


def described_mode(problem: dict):
    """The time mode of a problem's description: its ``time`` (the type key's form), else
    the ``kind`` and the fields beside it (files written before)."""
    time = problem.get("time")
    return mode_from_dict(time if isinstance(time, dict) else problem)


def mode_class(name: str):
    """The registered time mode ``name`` names (an import path, a kind or a class name),
    its module imported when it is not yet (InputError naming it when there is none)."""
    return find(name, _Mode, "time mode")


def mode_kinds() -> tuple:
    """The ``kind`` of every registered time mode (a mode defined outside the package
    counts once its module is imported)."""
    return tuple(dict.fromkeys(m.kind for m in registered(_Mode) if m.kind))



TimeMode = FixedTime | FreeTime | FixedEnergy | MinimumTime | MaxRange


def _check_positive(label, value):
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise InputTypeError(f"{label} must be a number, got {value!r} "
                             f"({type(value).__name__})")
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{label} must be a positive finite number, got {value!r}")


def _check_time(label, value):
    _check_positive(label, value)
    if value > MAX_FLIGHT_S:
        raise InputError(f"{label} {value:g} s is longer than an hour ({MAX_FLIGHT_S:g} s): no "
                         "battery of these vehicles lasts that long at hover")


def _check_time_range(tf_min, tf_max):
    _check_positive("the shortest end time tf_min (--tf-min)", tf_min)
    _check_time("the longest end time tf_max (--tf-max)", tf_max)
    if tf_min > tf_max:
        raise InputError(f"the shortest end time tf_min (--tf-min, {tf_min} s) is larger than "
                         f"the longest, tf_max (--tf-max, {tf_max} s)")
