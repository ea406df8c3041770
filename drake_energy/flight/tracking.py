"""Fly it: the optimal trajectory tracked in closed loop by a time-varying LQR, in a Drake
Diagram with the flown vehicle (model error), wind and gusts, rotor limits, motors and an
energy meter (the motors' e*i integrated inside the simulation).

Controller: the finite-horizon LQR of Drake's ``FiniteHorizonLinearQuadraticRegulator``
(:mod:`.lqr`: its Riccati equations on the planned vehicle's symbolic linearisation),
along the result's own interpolants (cubic Hermite states, first-order-hold inputs):
u = u0(t) - K(t) (x - x0(t)) with integral action on the position, sampled at 200 Hz
(:class:`Tvlqr`), then made flyable by
:class:`~drake_energy.models.systems.RotorLimits` (the rotor-acceleration bound, rotor speeds in
[0, w_max]).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import InputError
from ..core.lru import LRU
from ..models import model_of
from ..core.progress import stage
from ..core.units import distance
from ..problems import Problem
from ..problems.problem import described_vehicle
from ..vehicles.params import Disturbance
from ..outputs.results import Result
from ..vehicles.files import get_vehicle
from .clearance import TUBE_M, flown_clearance, flown_tube, world_lines
from .harness import fly
from .lqr import Gains, Tvlqr, riccati_gains
from .mpc import Mpc
from .replan import ReplanSettings, check_replannable


@dataclass(frozen=True)
class TrackingWeights:
    """Diagonal LQR weights: Q on position [1/m^2], velocity [s^2/m^2], angles [1/rad^2],
    rates [s^2/rad^2], rotor speeds [s^2/rad^2]; R on rotor accelerations [s^4/rad^2];
    Q_f = ``terminal`` Q."""

    position: float = 300.0
    velocity: float = 20.0
    angle: float = 100.0
    rate: float = 5.0
    rotor: float = 1e-6
    accel: float = 1e-6
    terminal: float = 10.0
    integral: float = 1.0  # k_i of the integral action [1/s] (0: none)
    hold: float = 5.0  # the LQR horizon's hover past the end time [s]

    def Q(self, model) -> np.ndarray:
        q = np.zeros(model.n_x)
        q[list(model.position)] = self.position
        q[list(model.velocity)] = self.velocity
        q[list(model.attitude)] = self.angle
        q[list(model.rates)] = self.rate
        q[model.rotors] = self.rotor
        return np.diag(q)

    def R(self, model) -> np.ndarray:
        return self.accel * np.eye(model.n_u)


def planned_vehicle(result: Result, vehicle=None):
    """The vehicle a result was planned for, its problem read back by
    :meth:`Problem.from_dict`: the result's own (by value; a result written before that: its
    preset), or ``vehicle`` (a preset name, a file path or a vehicle), each with the
    result's mass, rotor-speed limit, drag and wind; its rotor-acceleration limit is the
    problem's."""
    return _planned(planned_problem(result, vehicle))


def _planned(problem: Problem):
    return problem.vehicle.with_limits(max_rotor_accel=problem.rotor_accel_limit)


def planned_problem(result: Result, vehicle=None) -> Problem:
    """The problem a result was planned for, read back once (:meth:`Problem.from_dict`)
    with its vehicle as :func:`planned_vehicle` chooses it."""
    p = result.problem
    if vehicle is None and not p.get("vehicle_params"):  # written before the vehicle by value
        vehicle = p.get("vehicle") or result.vehicle
    if isinstance(vehicle, str):
        try:
            vehicle = get_vehicle(vehicle)
        except InputError as e:
            raise InputError(f"{e}; this result was planned for "
                             f"'{p.get('vehicle') or result.vehicle}': pass its vehicle file "
                             "with --vehicle") from None
    return Problem.from_dict(p, None if vehicle is None else described_vehicle(p, vehicle))


def _plan(result: Result, model, hold: float = 0.0):
    """x0(t) (the model's states) and u0(t) of a result: its own interpolants
    (:meth:`Result.state_trajectory`, :meth:`Result.input_trajectory`), continued by
    ``hold`` [s] of hover at its end state (zero inputs)."""
    n = model.n_x
    if list(result.state_names[:n]) != list(model.state_names):
        raise InputError("this result's states are not the vehicle model's (a thrust/torque "
                         "OCP-II result has no rotor states to track)")
    X = result.state_trajectory().Block(0, 0, n, 1)
    U = result.input_trajectory()
    if hold > 0:
        # The hover holds the end state with zero inputs (a still state, x0' = 0 = f(x0, 0)).
        # Reached at once from the plan's end, it is an equilibrium that the Riccati equation
        # sees; a cubic segment that starts with the plan's end rates (the rotor
        # accelerations: the Crazyflie hop ends at ~9000 rad/s^2) swings the held rotor
        # speeds by thousands of rad/s over the hold, and a ramp of the inputs down to zero
        # asks them to change, an inconsistency x0' != f(x0, u0) the regulator's affine term
        # k0 answers with up to 1.7e5 rad/s^2, felt back to mid-flight through s_x.  The
        # plan's rates and inputs go to zero over a thousandth of its last knot interval
        # instead (a rotor-speed swing of ~|u_N| dt / 4, ~0.05 rad/s on that hop).
        end, still = result.x[-1:, :n].T, np.zeros((n, 1))
        u_end = np.zeros((result.u.shape[1], 1))
        tf = float(result.t[-1])
        ramp = 1e-3 * float(result.t[-1] - result.t[-2])
        held = result.input_interpolation.held
        if held:  # a hold appends no segment to a zero-order hold: rebuild it with the knots,
            # zero from the end time on (its last value holds only from there)
            t = np.concatenate([result.t, tf + hold * np.array([0.5, 1.0])])
            U = result.input_interpolation.trajectory(
                t, np.hstack([result.u[:-1].T, u_end, u_end, u_end]))
        else:
            U.AppendFirstOrderSegment(tf + ramp, u_end)
        if result.xdot is not None:
            X.AppendCubicHermiteSegment(tf + ramp, end, still)
        for s in (0.5, 1.0):
            t_s = tf + hold * s
            if result.xdot is not None:
                X.AppendCubicHermiteSegment(t_s, end, still)
            else:
                X.AppendFirstOrderSegment(t_s, end)
            if not held:
                U.AppendFirstOrderSegment(t_s, u_end)
    return X, U


CONTROLLERS = ("tvlqr", "mpc")  # track(controller=...): see track

# A plan rides its rotor limits where its rotors together can add less than THRUST_MARGIN
# of their full thrust (thrust ~ w^2: 1 - sum w_i^2 / (n w_max^2) against the flown w_max),
# the margin left when every rotor is within NEAR_LIMIT of w_max: there the collective
# thrust cannot grow and every torque correction costs thrust, so a controller has nothing
# to correct with, and the errors that build up there stay.  A plan that does so for more
# than RIDES_SHARE of its flight's time (uniform samples of its interpolants) is said to
# leave the controller no authority, before the flight (:func:`limit_warning`).  Measured
# (issue 40; Phantom 2, nominal TVLQR flights), the share and the flown end error: the
# README's poles plan (free time, --max-rotor-accel 1000) 5.5 %, 1.3 cm (the MPC 2.4 cm);
# the 6 kJ hop of tests/test_headroom.py 25 %, 11 cm; scenario 3 (22 kJ) 77 %, 127 m; with
# --headroom 10 0 %, 0.5 cm.  Not counted: one to three rotors at w_max (the poles plan
# has one at it for 93 % of its flight, the others keep a median 15 % of the full thrust
# to add), and the acceleration bound (66 % of it): a rate bound delays a correction by
# the change it needs over the bound (0.1 s for a tenth of w_max at 1000 rad/s^2), it does
# not forbid it.  The headroom suggested is twice the least round value that made
# scenario 3 flyable by TVLQR and the MPC within the 1 m tube (5 %, where the MPC used
# 0.6 m of it; with 10 %, 0.46 m: docs/how-to/closed-loop.md has the measurements).
NEAR_LIMIT = 0.02  # of w_max [-]
THRUST_MARGIN = 1.0 - (1.0 - NEAR_LIMIT) ** 2  # of the full thrust [-], ~0.04
RIDES_SHARE = 0.1  # of the flight's time [-], between the 5.5 % and the 25 % above
SUGGESTED_HEADROOM_PCT = 10


def limit_share(result: Result, w_max: float, samples: int = 2001) -> float:
    """The share [-] of ``result``'s flight time at which it rides its rotor limit: its
    rotors together can add less than :data:`THRUST_MARGIN` of their full thrust at
    ``w_max`` [rad/s], on ``samples`` uniform samples of its interpolants."""
    model = model_of(planned_vehicle(result))
    t = np.linspace(float(result.t[0]), float(result.t[-1]), samples)
    x, _ = result.sample(t)
    w = np.minimum(x[:, model.rotors], w_max)
    spare = 1.0 - np.sum(w ** 2, axis=1) / (w.shape[1] * w_max ** 2)
    return float(np.mean(spare < THRUST_MARGIN))


def limit_warning(result: Result, vehicle=None, w_max: float | None = None,
                  max_rotor_accel: float | None = None) -> str | None:
    """The line ``track`` says before flying a plan that rides its rotor limit for more
    than :data:`RIDES_SHARE` of the flight (:func:`limit_share`, against the flown limit
    ``w_max`` [rad/s], default the plan's vehicle's; ``max_rotor_accel``, the flown
    acceleration bound, is a rate and does not count: see :data:`THRUST_MARGIN`), else
    None."""
    flown = planned_vehicle(result, vehicle).with_limits(w_max=w_max,
                                                         max_rotor_accel=max_rotor_accel)
    if list(result.state_names[:model_of(flown).n_x]) != list(model_of(flown).state_names):
        return None  # no rotor states (OCP-II): track refuses it with its reason
    share = limit_share(result, flown.w_max)
    if share <= RIDES_SHARE:
        return None
    has = float((result.problem or {}).get("headroom") or 0.0)
    advice = (f"re-plan with --headroom {SUGGESTED_HEADROOM_PCT}" if not has else
              f"its --headroom {100 * has:g} does not leave it below the flown limits; "
              "re-plan with more")
    return (f"the plan rides its rotor limit for {100 * share:.0f} % of the flight (its "
            f"rotors can add less than {100 * THRUST_MARGIN:.0f} % of their full thrust, "
            f"every one within ~{100 * NEAR_LIMIT:g} % of w_max): the controller has no "
            f"authority left; {advice}")

_GAINS = LRU(8)  # (plan, vehicle, weights) -> Gains, per process


def ends_in_hover(result: Result, vehicle, tol: float = 0.05) -> bool:
    """Whether the plan's end state is an equilibrium of the planned vehicle (its state
    derivative below ``tol`` in SI units): then the LQR horizon may continue in hover
    (a morbidi2021 end under a terminal penalty, rotors spun down, is not one)."""
    model = model_of(vehicle)
    x = result.x[-1, :model.n_x]
    rate = np.asarray(model.rhs(x, np.zeros(model.n_u), vehicle), float)
    return bool(np.max(np.abs(rate)) < tol)


def tvlqr_gains(result: Result, vehicle,
                weights: TrackingWeights = TrackingWeights()) -> Gains:
    """The finite-horizon LQR along the result on the planned vehicle (:mod:`.lqr`):
    K(t), k0(t), x0(t), u0(t).  The horizon runs ``weights.hold`` s past the end, in hover
    at the goal, so that the gains at the end time are those of a vehicle that must stay
    there (a horizon ending at tf lets the last second's errors go).  Cached per plan in
    the process (Monte Carlo draws share it)."""
    key = (result.t.tobytes(), result.x.tobytes(), result.u.tobytes(), repr(vehicle), weights)
    return _GAINS.get(key, lambda: _tvlqr_gains(result, vehicle, weights))[0]


def _tvlqr_gains(result: Result, vehicle, weights: TrackingWeights) -> Gains:
    model = model_of(vehicle)
    hold = weights.hold if ends_in_hover(result, vehicle) else 0.0
    X, U = _plan(result, model, hold)
    Q = weights.Q(model)
    return riccati_gains(X, U, vehicle, Q, weights.R(model), weights.terminal * Q)


def track(result: Result, disturbance: Disturbance = Disturbance(), *, vehicle=None,
          weights: TrackingWeights = TrackingWeights(), accuracy: float = 1e-6,
          rate_hz: float = 50.0, end_tol: float = 0.1, w_max: float | None = None,
          max_rotor_accel: float | None = None, controller: str = "tvlqr",
          replan=None, tube: float = TUBE_M) -> Result:
    """Fly ``result`` with the TVLQR under ``disturbance``; the flown flight as a
    :class:`Result` (``method`` "closed loop tracking", ``energy_J`` the motors' e*i of the
    flight) whose ``extra`` holds the report: planned and realized energy [J], terminal
    error [m], largest tracking error [m], time at a rotor limit [s], the disturbance, and
    the planned result (for replay and plots), and the flown path's clearance of the plan's
    world (:func:`~drake_energy.flight.clearance.flown_clearance`).  ``success``: the
    flight ends within ``end_tol`` [m] of the planned end, breaks no world term by more
    than 1 mm (floor, geofence, obstacles' clearance) and stays within ``tube`` [m] of the
    planned path (:func:`~drake_energy.flight.clearance.flown_tube`).  ``w_max`` [rad/s]
    and ``max_rotor_accel`` [rad/s^2] are the flown rotors' limits (default: the plan's);
    a plan made with a margin below them leaves the controller room to correct (an optimum
    that rides the limits cannot be tracked: any correction needs more than the rotors
    give).

    ``controller``: "tvlqr" (track the plan) or "mpc" (re-plan the rest of the flight every
    ``replan.period`` s and track the latest plan, :mod:`.mpc`; ``replan`` a
    :class:`~drake_energy.flight.replan.ReplanSettings`); the report then also holds the
    re-plans' counts, wall times and paths."""
    if not (isinstance(tube, (int, float)) and np.isfinite(tube) and tube > 0):
        raise InputError(f"the tube radius (--tube) must be a positive number of metres, got "
                         f"{tube!r}")
    if controller not in CONTROLLERS:
        raise InputError(f"controller (--controller) must be one of {', '.join(CONTROLLERS)}, got "
                         f"'{controller}'")
    if not result.success and result.solver_converged is False:
        raise InputError("this result did not converge; there is no optimum to track")
    start = time.perf_counter()
    problem = planned_problem(result, vehicle)  # read back once: the vehicle and the world
    planned = _planned(problem)
    model = model_of(planned)
    X, _ = _plan(result, model)  # refuses results without the model's states (OCP-II)
    flown = disturbance.flown(planned).with_limits(w_max=w_max,
                                                   max_rotor_accel=max_rotor_accel)
    tf = float(result.t[-1])
    if controller == "mpc":
        replan = replan or ReplanSettings()
        check_replannable(result, replan)  # before the gains
    with stage("the LQR gains along the plan (Riccati, backwards in time)"):
        gains = tvlqr_gains(result, planned, weights)
    if controller == "mpc":
        system = Mpc(result, planned, model, gains, weights.integral, replan, tube=tube)
    else:
        system = Tvlqr(gains, model, weights.integral)
    with stage(f"the closed-loop flight ({tf:.1f} s simulated)"):
        t_max = system.replanner.latest_end if controller == "mpc" else tf
        log = fly(system, flown, result.x[0, :model.n_x], t_max,
                  max(2, int(round(t_max * rate_hz)) + 1), disturbance=disturbance,
                  accel=flown.max_rotor_accel, accuracy=accuracy,
                  until=system.end_time if controller == "mpc" else None)
    flight = _report(result, problem, X, (model, planned, flown), disturbance, log,
                     time.perf_counter() - start, end_tol, tube)
    flight.extra["controller"] = controller
    if controller == "mpc":
        flight.extra.update(system.report())
        _measure_to_plan_in_force(flight, system, model)
        flight.solver = "receding-horizon re-planning + tvlqr (closed loop)"
    return flight


def _measure_to_plan_in_force(flight: Result, mpc, model) -> None:
    """A re-planned flight's tracking error is its distance to the plan the controller was
    tracking at each moment (the adopted re-plan in force, :meth:`.mpc.Mpc.plan_in_force`);
    its distance to the original plan is kept beside it."""
    e, pos = flight.extra, list(model.position)
    e["distance_from_original_plan_m"] = e["tracking_error_m"]
    e["max_distance_from_original_plan_m"] = e["max_tracking_error_m"]
    ref = mpc.plan_in_force(flight.t)[:, pos]
    tracking = np.linalg.norm(flight.x[:, pos] - ref, axis=1)
    e["tracking_error_m"] = tracking.tolist()
    e["max_tracking_error_m"] = float(tracking.max())
    e["tracking_error_reference"] = "the plan in force (the adopted re-plan)"


def _report(result, problem, X, vehicles, disturbance, log, seconds, end_tol, tube=TUBE_M):
    """The flown flight as a Result with the tracking report; ``problem`` the plan's (read
    back), ``X`` the planned states,
    ``vehicles`` (model, planned, flown), ``log`` the harness's time series."""
    model, planned, flown = vehicles
    ts, x, energy, u, cmds = log.t, log.x, log.energy, log.applied, log.command
    pos = list(model.position)
    plan_pos = X.vector_values(np.clip(ts, X.start_time(), X.end_time()))[pos].T
    tracking = np.linalg.norm(x[:, pos] - plan_pos, axis=1)
    goal = result.x[-1, pos]
    terminal = float(np.linalg.norm(x[-1, pos] - goal))
    limited = np.any(np.abs(u - cmds) > 1e-6 * (1.0 + np.abs(cmds)), axis=1)
    dt = np.diff(ts, prepend=ts[0])
    realized = float(energy[-1])
    planned_energy = float(result.energy_J)
    w_plan = result.x[:, model.rotors]
    at_limit = float(np.mean(np.any(w_plan >= flown.w_max * (1 - 2e-3), axis=1)))
    report = dict(
        planned_energy_J=planned_energy, realized_energy_J=realized,
        energy_change_pct=100.0 * (realized - planned_energy) / planned_energy,
        terminal_error_m=terminal, max_tracking_error_m=float(tracking.max()),
        time_at_rotor_limit_s=float(np.sum(dt[limited])),
        max_rotor_speed_rad_s=float(x[:, model.rotors].max()),
        plan_at_rotor_limit_fraction=at_limit,
        plan_riding_limit_share=limit_share(result, flown.w_max),
        disturbance=dataclasses.asdict(disturbance), flown_mass_kg=float(flown.m),
        tracking_error_m=tracking.tolist(), planned=result.to_dict())
    report.update(flown_clearance(problem, planned, model, ts, x))
    dense = np.linspace(X.start_time(), X.end_time(), max(2001, 20 * len(result.t)))
    report.update(flown_tube(X.vector_values(dense)[pos].T, ts, x[:, pos], tube))
    if log.stopped:
        report["integration_stopped"] = log.stopped
    breach = "; ".join(b for b in (log.stopped, report.get("flown_world_breach"),
                                   report["flown_tube_breach"]) if b)
    return Result.of_trajectory(
        t=ts, state_names=model.state_names, x=x, energy=energy,
        input_names=model.input_names, u=u, interpolation="first_order_hold",
        energy_J=realized,
        success=terminal <= end_tol and not breach, solver="tvlqr (closed loop)",
        solver_status=f"tracked {ts[-1]:g} s, end {terminal:.3g} m from the planned end"
        + (f"; {breach}" if breach else ""),
        iterations=None, solve_time_s=seconds, vehicle=result.vehicle,
        method="closed loop tracking", problem=dict(result.problem),
        verification=dict(terminal_position_error_m=terminal,
                          energy_model="motor voltage x current, eqs. (1)-(3)"
                          if flown.motor is not None else "c1..c9 power polynomial, eq. (7)",
                          end_tolerance_m=end_tol),
        extra=report)


def _missed_end_or_world(r: Result) -> bool:
    """Whether the flight ``r`` ended off its planned end or broke its world (what riding
    the rotor limit causes; a tube alone, often the user's tight one, is not that)."""
    e, v = r.extra, r.verification or {}
    tol = v.get("end_tolerance_m")
    return bool(e.get("flown_world_breach")) or (
        tol is not None and e.get("terminal_error_m", 0.0) > tol)


def _metered(r: Result) -> str:
    """What the energy meter counts: the motors' e*i, and the avionics' draw if any."""
    energy = ((r.problem or {}).get("vehicle_params") or {}).get("energy")
    avionics = energy.get("avionics_power", 0.0) if isinstance(energy, dict) else 0.0
    return f"motors' e*i + {avionics:g} W avionics" if avionics else "motors' e*i"


def summary(r: Result) -> str:
    """The lines ``drake-energy track`` prints."""
    e = r.extra
    d = e["disturbance"]
    what = [f"wind {tuple(d['wind'])} m/s"] if any(d["wind"]) else []
    if d["gust_sigma"]:
        what.append(f"gusts {d['gust_sigma']:g} m/s (seed {d['seed']})")
    for k in ("mass", "inertia", "thrust", "resistance"):
        if d[f"{k}_factor"] != 1.0:
            what.append(f"{k} x{d[f'{k}_factor']:g}")
    if any(d["initial_offset"]):
        what.append(f"start offset {tuple(d['initial_offset'])} m")
    mpc = e.get("controller") == "mpc"
    by = (f"re-planned every {e['replan_period_s']:g} s ({e['replan_knots']} knots) and "
          "tracked by TVLQR" if mpc else "tracked by TVLQR")
    replans = [
        f"re-plans       {e['replans']}: {e['replans_adopted']} adopted, "
        f"{e['replan_failures']} discarded"
        + "".join(f", {n} {why}" for why, n in sorted(e["replan_discarded_why"].items()))
        + f"; median {e['replan_iterations_median']:g} iterations",
        "adoption       "
        + ("converged" if not e.get("replan_rti_iterations") else
           f"converged or feasible after {e['replan_rti_iterations']} real-time iterations")
        + f" and its {e['replan_clock']} delay within "
        f"{e['replan_budget_s']:g} s (--replan-budget), then flown from that delay on; delay "
        f"{e['replan_delay_model']}: median {1e3 * e['replan_delay_median_s']:.0f} ms, max "
        f"{1e3 * e['replan_delay_max_s']:.0f} ms"
        + (f"; each re-plan keeps the world {e['replan_world_margin_m']:g} m further than the "
           "plan (--replan-margin)"
           if e.get("replan_world_margin_m") and r.problem.get("world") else ""),
        f"re-plan wall   median {1e3 * e['replan_solve_time_median_s']:.0f} ms, max "
        f"{1e3 * e['replan_solve_time_max_s']:.0f} ms (measured, "
        + ("the adoption's clock" if e["replan_clock"] == "wall" else "no effect on the flight")
        + f"); CPU median {1e3 * e.get('replan_cpu_time_median_s', 0.0):.0f} ms; solver "
        f"built in {e['replan_build_s']:.2f} s"] if mpc else []
    if mpc and not e["replans"]:
        replans.append("hint           no re-plan: the flight is shorter than --replan-period "
                       "plus the last second, which is never re-planned")
    elif mpc and e["replans"] == e["replan_failures"]:
        replans.append("hint           no re-plan was adopted (see replan_failure_reasons in "
                       "--out): the flight was tracked as by TVLQR")
    if mpc and any(e["wind_estimate_m_s"]):
        replans.append("wind estimate  " + " ".join(f"{c:.2f}" for c in e["wind_estimate_m_s"])
                       + " m/s at the last re-plan")
    disturbed = any(d["wind"]) or d["gust_sigma"] or any(
        d[f"{k}_factor"] != 1.0 for k in ("mass", "thrust"))
    three_d = len(r.problem.get("goal", ())) == 3
    if mpc and disturbed and not e["estimate_wind"] and three_d:
        replans.append("hint           re-plans without a disturbance model start from each "
                       "period's drift and plan as if it were gone: add --estimate-wind")
    return "\n".join([
        f"flight         {r.vehicle}, {r.tf_s:.2f} s {by}; disturbance: "
        + (", ".join(what) or "none"),
        f"energy         planned {e['planned_energy_J']:.2f} J, realized "
        f"{e['realized_energy_J']:.2f} J ({e['energy_change_pct']:+.3f} %, {_metered(r)})",
        f"end            {distance(e['terminal_error_m'])} from the planned end; largest "
        f"tracking error {distance(e['max_tracking_error_m'])}"
        + (" (to the plan in force); largest distance from the original plan "
           f"{distance(e['max_distance_from_original_plan_m'])}" if mpc else ""),
        f"rotor limits   active {e['time_at_rotor_limit_s']:.2f} s; top rotor speed "
        f"{e['max_rotor_speed_rad_s']:.1f} rad/s",
        *replans,
        *world_lines(e, r.problem.get("world")),
        *([f"tube           flown within {e['flown_tube_max_distance_m']:.3f} m of the planned "
           f"path (tube {e['flown_tube_radius_m']:g} m"
           + ("" if e["flown_tube_kept"] else ": LEFT") + ")"]
          if "flown_tube_radius_m" in e else []),
        f"simulation     {r.solve_time_s:.2f} s of wall time (gains and flight)",
        *([f"hint           the plan rides the rotor-speed limit at "
           f"{100 * e['plan_at_rotor_limit_fraction']:.0f} % of its knots, leaving the "
           "controller no room: plan below the limits (solve --headroom "
           f"{SUGGESTED_HEADROOM_PCT}) and track with the true ones"]
          if e.get("plan_at_rotor_limit_fraction", 0.0) > 0.1 and not mpc
          and _missed_end_or_world(r) else []),
        f"success        {r.success}"])
