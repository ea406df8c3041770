"""Independent checks of a result: re-simulation, energy from e*i, bounds, mesh study.

The optimal input is replayed open loop through the flight Diagram (quadrotor, BLDC motors,
energy meter, optional KiBaM battery) with Drake's error-controlled RK5 integrator at tight
accuracy.  The energy is the integral of the motors' voltage times current, eqs. (1)-(3),
not the c1..c9 polynomial the optimizer used.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from ..models.dynamics import cumulative_trapezoid
from ..models import aero, linearise, model_of
from ..vehicles.params import Battery, Vehicle
from ..problems import Problem
from ..outputs.results import Result
from ..models.systems import build_flight_diagram, flight_power, symbolic_flight


@dataclass(frozen=True)
class Tolerances:
    """What "verified" means (SI units)."""

    energy_rel: float = 2e-3  # |E_sim - E_opt| / E_sim
    position_m: float = 0.05  # terminal position error
    velocity_m_s: float = 0.05  # terminal velocity error
    attitude_rad: float = 0.02  # terminal roll/pitch/yaw error
    rotor_speed_rad_s: float = 2.0  # terminal rotor speed error
    bound_violation: float = 1.0  # rotor speed [rad/s] / accel [rad/s^2] beyond bounds
    defect_position_m: float = 1e-3  # one interval replayed from its knot vs the next knot
    defect_attitude_rad: float = 1e-3
    integrator_accuracy: float = 1e-10
    clearance_m: float = 1e-3  # the interpolant may come this much closer than the clearance


def input_trajectory(result: Result) -> PiecewisePolynomial:
    """The optimal input as a trajectory, interpolated as the transcription meant it."""
    return result.input_interpolation.trajectory(result.t, np.asarray(result.u, float).T)


# The replay's budget: integrator steps per point, the output samples and the input's knots
# (where the first-order hold's kinks shrink the steps) together.  A flown plan takes 1-1.5
# per sample (scenario 1: 2001 steps for 2001 samples; the full-pack Phantom 2's farthest
# flight 2754), 21 knots of random inputs of 3000 rad/s^2 about 20 per sample; the open-loop
# replay of a diverged, unconverged path shrinks its steps without end (the full-pack
# cruise's ran past 10 minutes), so it stops there.
REPLAY_STEPS_PER_POINT = 50


class ReplayDiverged(RuntimeError):
    """The open-loop replay used up its integrator steps (:data:`REPLAY_STEPS_PER_POINT`)
    before the end of the flight."""


_FORWARD_MODEL = ("forward-flight power (models/aero.py: momentum theory at the airspeed, "
                  "the drive's softplus, the acceleration terms c6..c9)")


def _integrator(simulator, result: Result, accuracy: float, samples: int = 0) -> None:
    """RK5 at ``accuracy``; with ``samples`` (the output's), the step budget of
    :data:`REPLAY_STEPS_PER_POINT` (a monitor ends the simulation there; :func:`_advance`
    raises ReplayDiverged)."""
    ResetIntegratorFromFlags(simulator, "runge_kutta5", max(result.tf_s / 200.0, 1e-3))
    integrator = simulator.get_mutable_integrator()
    integrator.set_target_accuracy(accuracy)
    if samples:
        limit = REPLAY_STEPS_PER_POINT * (samples + len(result.t))
        system = simulator.get_system()

        def monitor(_context):
            if integrator.get_num_steps_taken() > limit:
                return EventStatus.ReachedTermination(system, "replay step budget")
            return EventStatus.Succeeded()
        simulator.set_monitor(monitor)


def integrator_gave_up(e: RuntimeError) -> bool:
    """Whether Drake's integrator raised ``e`` because its error control wanted a step below
    its minimum (a flight thrown far from any flyable state), not for a bug."""
    return "step" in str(e)


def _replay_failure(e: RuntimeError) -> str:
    """Why a replay failed, in one line: the step budget's words, or the integrator's."""
    if isinstance(e, ReplayDiverged):
        return str(e)
    if not integrator_gave_up(e):
        raise e
    return ("the replay could not be integrated (the integrator's error control wanted a "
            "step below its minimum): the path is not flyable as planned")


def _advance(simulator, t: float, tf: float) -> None:
    """``simulator.AdvanceTo(t)``; ReplayDiverged when its step budget ended it first."""
    status = simulator.AdvanceTo(t)
    if status.reason() == status.ReturnReason.kReachedTerminationCondition:
        now = simulator.get_context().get_time()
        steps = simulator.get_integrator().get_num_steps_taken()
        raise ReplayDiverged(f"the open-loop replay diverged: {steps} integrator steps "
                             f"({REPLAY_STEPS_PER_POINT} per sample and knot) took it only "
                             f"to t = {now:.3g} s of {tf:.3g} s")


def _symbolic_replay(result: Result, vehicle: Vehicle, accuracy: float, drawn: bool,
                     samples: int = 0):
    """The result's input driving :func:`~drake_energy.models.systems.symbolic_flight` (the flight
    in C++) in an error-controlled RK5 simulator: (traj, flight, simulator)."""
    traj = input_trajectory(result)
    builder = DiagramBuilder()
    flight = builder.AddNamedSystem("flight", symbolic_flight(vehicle, drawn=drawn))
    source = builder.AddNamedSystem("rotor_accel_source", TrajectorySource(traj))
    builder.Connect(source.get_output_port(0), flight.get_input_port(0))
    simulator = Simulator(builder.Build())
    _integrator(simulator, result, accuracy, samples)
    return traj, flight, simulator


def simulate(result: Result, vehicle: Vehicle, *, battery: Battery | None = None,
             samples: int = 2001, accuracy: float = 1e-10, drawn: bool = False,
             plant: str = "symbolic") -> dict:
    """Replay ``result``'s input from its initial state; dense samples of the flight.

    ``plant``: "symbolic" (:func:`~drake_energy.models.systems.symbolic_flight`, C++) or "leaf"
    (the LeafSystem Diagram of ``build_flight_diagram``; always with a battery or the
    forward-flight power).
    Returns arrays ``t`` (M), ``x`` (M, n_x), ``energy_J`` (M, net e*i), ``power_W`` (M),
    with ``drawn`` ``drawn_energy_J`` (M, each motor's e*i where positive) and, with a
    battery, ``charge_As`` (M, 2).
    """
    # A forward-flight vehicle replays on the LeafSystems: its inflow is opaque in Drake's
    # Expressions (aero.inflow_node), which Drake cannot evaluate
    if battery is not None or plant == "leaf" or aero.flies_forward(vehicle):
        return _simulate_diagram(result, vehicle, battery, samples, accuracy, drawn)
    n = model_of(vehicle).n_x
    traj, flight, simulator = _symbolic_replay(result, vehicle, accuracy, drawn, samples)
    context = flight.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    context.SetContinuousState(np.concatenate([np.asarray(result.x[0, :n], float),
                                               np.zeros(1 + int(drawn))]))
    simulator.Initialize()
    ts = np.linspace(result.t[0], result.t[-1], samples)
    Z = []
    for t in ts:
        _advance(simulator, t, ts[-1])
        Z.append(context.get_continuous_state_vector().CopyToVector())
    Z, U = np.array(Z), traj.vector_values(ts)
    out = dict(t=ts, x=Z[:, :n], energy_J=Z[:, n], u=U.T,
               power_W=np.asarray(flight_power(Z[:, :n].T, U, vehicle), float))
    if drawn:
        out["drawn_energy_J"] = Z[:, n + 1]
    return out


def _simulate_diagram(result, vehicle, battery, samples, accuracy, drawn) -> dict:
    """:func:`simulate` on the LeafSystem Diagram (motors, meters, KiBaM battery)."""
    n = model_of(vehicle).n_x
    traj = input_trajectory(result)
    diagram, parts = build_flight_diagram(vehicle, input_trajectory=traj, battery=battery,
                                          drawn=drawn)
    simulator = Simulator(diagram)
    _integrator(simulator, result, accuracy, samples)
    context = simulator.get_mutable_context()
    quad_context = parts["quad"].GetMyMutableContextFromRoot(context)
    quad_context.SetContinuousState(np.asarray(result.x[0, :n], float))
    meters = [parts["meter"]] + ([parts["drawn_meter"]] if drawn else [])
    for meter in meters:
        meter.GetMyMutableContextFromRoot(context).SetContinuousState([0.0])
    simulator.Initialize()
    ts = np.linspace(result.t[0], result.t[-1], samples)
    xs, es, ds, ps, qs = [], [], [], [], []
    drawn_port = diagram.GetOutputPort("drawn_energy") if drawn else None
    state_port = diagram.GetOutputPort("state")
    energy_port = diagram.GetOutputPort("energy")
    power_port = diagram.GetOutputPort("power")
    charge_port = diagram.GetOutputPort("charge") if battery is not None else None
    pack_port = diagram.GetOutputPort("pack_state") if battery is not None else None
    volt_port = diagram.GetOutputPort("terminal_voltage") if battery is not None else None
    packs, volts = [], []
    for t in ts:
        _advance(simulator, t, ts[-1])
        xs.append(state_port.Eval(context).copy())
        es.append(energy_port.Eval(context)[0])
        if drawn_port is not None:
            ds.append(drawn_port.Eval(context)[0])
        ps.append(power_port.Eval(context)[0])
        if charge_port is not None:
            qs.append(charge_port.Eval(context).copy())
            packs.append(pack_port.Eval(context).copy())
            volts.append(volt_port.Eval(context)[0])
    out = dict(t=ts, x=np.array(xs), energy_J=np.array(es), power_W=np.array(ps),
               u=traj.vector_values(ts).T)
    if drawn:
        out["drawn_energy_J"] = np.array(ds)
    if charge_port is not None:
        out["charge_As"] = np.array(qs)
        out["pack_soc"], out["pack_v_rc"] = np.array(packs).T
        out["terminal_voltage_V"] = np.array(volts)
    return out


def interval_defect_vectors(result: Result, vehicle: Vehicle,
                            accuracy: float = 1e-10) -> np.ndarray:
    """Dynamics residual of each interval (N-1, n_x): the state reached by replaying the
    interval from its own knot, minus the next knot (SI units)."""
    m = model_of(vehicle)
    _, flight, simulator = _symbolic_replay(result, vehicle, accuracy, False)
    root = simulator.get_mutable_context()
    context = flight.GetMyMutableContextFromRoot(root)
    out = np.zeros((len(result.t) - 1, m.n_x))
    for k in range(len(result.t) - 1):
        root.SetTime(result.t[k])
        context.SetContinuousState(np.append(np.asarray(result.x[k, :m.n_x], float), 0.0))
        simulator.Initialize()
        simulator.AdvanceTo(result.t[k + 1])
        out[k] = context.get_continuous_state_vector().CopyToVector()[:m.n_x] - result.x[
            k + 1, :m.n_x]
    return out


def _largest(defects: np.ndarray, m) -> dict:
    worst = np.abs(defects).max(axis=0) if len(defects) else np.zeros(m.n_x)
    return dict(position_m=float(worst[list(m.position)].max()),
                velocity_m_s=float(worst[list(m.velocity)].max()),
                attitude_rad=float(worst[list(m.attitude)].max()),
                rate_rad_s=float(worst[list(m.rates)].max()),
                rotor_speed_rad_s=float(worst[m.rotors].max()))


def interval_defects(result: Result, vehicle: Vehicle, accuracy: float = 1e-10) -> dict:
    """Dynamics residual: replay each interval from its own knot, compare with the next knot.

    Returns the largest position [m], velocity [m/s], attitude [rad] and rotor-speed
    [rad/s] mismatch over all intervals.  Unlike the terminal error of the full replay,
    these are not amplified by the open-loop drift of the vehicle.
    """
    return _largest(interval_defect_vectors(result, vehicle, accuracy), model_of(vehicle))


def predicted_drift(result: Result, vehicle: Vehicle, defects: np.ndarray) -> np.ndarray:
    """The open-loop end error the interval defects explain, to first order (n_x).

    Replaying from the first knot, the error obeys e_k+1 = A_k e_k + d_k, where d_k is
    interval k's defect and A_k its state-transition matrix (the dynamics linearised along
    the knots, integrated over the interval by RK4).  A flight that amplifies integrator
    round-off into a large e_N cannot be checked by its open-loop end: that is its
    sensitivity (a closed-loop tracker absorbs it), not an error of the optimum.
    """
    m = model_of(vehicle)
    x, u, t = np.asarray(result.x[:, :m.n_x], float), np.asarray(result.u, float), result.t
    knots = linearise(vehicle, x, u)[1]  # d rhs / d x [1/s], symbolic
    mids = linearise(vehicle, 0.5 * (x[:-1] + x[1:]), 0.5 * (u[:-1] + u[1:]))[1]
    eye = np.eye(m.n_x)
    e = np.zeros(m.n_x)
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        J0, Jm, J1 = knots[k], mids[k], knots[k + 1]
        k1 = J0
        k2 = Jm @ (eye + h / 2 * k1)
        k3 = Jm @ (eye + h / 2 * k2)
        k4 = J1 @ (eye + h * k3)
        A = eye + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        e = A @ e + defects[k]
    return e


NAN = float("nan")


@dataclass
class Report:
    """The verification's report, typed: what every verified result says (SI units), the
    named checks that decided ``passed`` and the warnings; ``fields`` holds the rest (the
    dynamics' details, each term's and the time mode's fields).  ``Result.verification``
    stores :meth:`to_dict`, the same flat JSON keys as the fields' names."""

    passed: bool = False
    checks: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    energy_optimizer_J: float = NAN  # what the optimizer's energy state says [J]
    energy_resimulated_J: float = NAN  # the replay's e*i (drawn, without regeneration) [J]
    energy_rel_error: float = NAN  # |resimulated - optimizer| / resimulated [-]
    knot_terminal_position_error_m: float = NAN  # the optimum's last knot from the goal [m]
    terminal_position_error_m: float = NAN  # the open-loop replay's end from the goal [m]
    open_loop_check: str = ""  # "applied", or "not meaningful (sensitive)"
    min_rotor_speed_rad_s: float = NAN  # on the replay's grid [rad/s]
    max_rotor_speed_rad_s: float = NAN
    reason: str = ""  # why nothing could be checked (non-finite values), else ""
    fields: dict = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: dict) -> "Report":
        """The typed report of a stored one (missing fields: their defaults)."""
        names = {f for f in cls.__dataclass_fields__ if f != "fields"}
        return cls(**{k: v for k, v in d.items() if k in names},
                   fields={k: v for k, v in d.items() if k not in names})

    def to_dict(self) -> dict:
        out = dict(self.fields)
        out.update({f: getattr(self, f) for f in self.__dataclass_fields__
                    if f != "fields" and (f != "reason" or self.reason)})
        return out


@dataclass
class Flight:
    """What the checks of a problem's terms look at (SI units): the ``result``, its
    ``problem`` and ``model``; ``sim``, the open-loop replay on a dense grid
    (:func:`simulate`: ``t``, ``x``, ``u``, ``energy_J``, ...); ``dense_t`` / ``dense_x``, the
    result's own interpolant at >= ``DENSE_PER_INTERVAL`` points per interval; and
    ``energy_resimulated_J``, the energy the battery pays in the replay."""

    result: Result
    problem: object
    model: object
    sim: dict
    dense_t: np.ndarray
    dense_x: np.ndarray
    energy_resimulated_J: float


DENSE_PER_INTERVAL = 20  # interpolant samples per interval for the terms' checks


def dense_times(t: np.ndarray, per_interval: int = DENSE_PER_INTERVAL) -> np.ndarray:
    """``per_interval`` points in every interval of the knot times ``t`` (and the last knot)."""
    c = np.arange(per_interval) / per_interval
    t = np.asarray(t, float)
    return np.append((t[:-1, None] + np.diff(t)[:, None] * c[None, :]).ravel(), t[-1])


def verify_result(result: Result, problem: Problem, tol: Tolerances = Tolerances()) -> dict:
    """Fill ``result.verification`` and set ``result.success``; return the report.

    The dynamics' own checks (energy from e*i, interval defects, the open-loop drift they
    explain) and every check of the problem's terms and time mode
    (:mod:`drake_energy.problems.terms`); ``passed`` is all of them."""
    if not np.all(np.isfinite(result.x)) or not np.all(np.isfinite(result.u)):
        report = Report(reason="the solver returned non-finite values").to_dict()
        result.verification = report
        result.success = False
        return report
    m = problem.model
    try:
        sim = simulate(result, problem.vehicle, accuracy=tol.integrator_accuracy,
                       drawn=not problem.regeneration,
                       samples=max(2001, DENSE_PER_INTERVAL * (len(result.t) - 1) + 1))
        imposed = np.isin(np.arange(m.n_x), problem.terminal_indices)
        defects = interval_defect_vectors(result, problem.vehicle, tol.integrator_accuracy)
    except RuntimeError as e:  # ReplayDiverged, or the integrator's error control gave up
        report = Report(reason=_replay_failure(e), checks=dict(replay=False)).to_dict()
        result.verification = report
        result.success = False
        return report
    # Only the states imposed at tf are compared (the planar problem leaves theta, w free).
    err = np.where(imposed, sim["x"][-1] - problem.x_goal, 0.0)  # the open-loop replay's end
    drift = sim["x"][-1] - result.x[-1, :m.n_x]
    predicted = predicted_drift(result, problem.vehicle, defects)
    pos, vel, att = list(m.position), list(m.velocity), list(m.attitude)
    net = float(sim["energy_J"][-1])
    # A drive that cannot regenerate counts each motor's e*i only where positive.
    drawn = net if problem.regeneration else float(sim["drawn_energy_J"][-1])
    e_sim = net if problem.regeneration else drawn
    predicted_m = float(np.linalg.norm(predicted[pos]))
    # The open-loop end is a meaningful check where the defects cannot explain a drift
    # beyond the tolerance (short or gentle flights, e.g. scenario 1: 1.2 cm).
    open_loop_meaningful = predicted_m <= tol.position_m
    report = dict(
        integrator="runge_kutta5", integrator_accuracy=tol.integrator_accuracy,
        energy_model=(_FORWARD_MODEL if aero.flies_forward(problem.vehicle)
                      else "motor voltage x current, eqs. (1)-(3)" if problem.vehicle.motor
                      else "c1..c9 power polynomial (vehicle has no motor constants)"),
        samples=len(sim["t"]),
        energy_optimizer_J=result.energy_J,
        energy_resimulated_J=e_sim,
        energy_rel_error=abs(e_sim - result.energy_J) / max(abs(e_sim), 1e-12),
        energy_accounting=("net e*i (the drives regenerate)" if problem.regeneration
                           else "e*i > 0 per motor (the drives cannot regenerate)"),
        energy_net_resimulated_J=net,
        energy_drawn_resimulated_J=drawn if not problem.regeneration else None,
        # negative e*i (the motors braking as generators): what regeneration returns (with
        # regeneration: the net negative power of all motors; without: per motor)
        regenerated_energy_J=(drawn - net if not problem.regeneration else float(
            -cumulative_trapezoid(np.minimum(sim["power_W"], 0.0), sim["t"])[-1])),
        terminal_position_error_m=float(np.linalg.norm(err[pos])),
        terminal_velocity_error_m_s=float(np.linalg.norm(err[vel])),
        terminal_attitude_error_rad=float(np.max(np.abs(err[att]))),
        terminal_rate_error_rad_s=float(np.max(np.abs(err[list(m.rates)]))),
        open_loop_drift_m=float(np.linalg.norm(drift[pos])),
        predicted_open_loop_drift_m=predicted_m,
        unexplained_open_loop_drift_m=float(np.linalg.norm((drift - predicted)[pos])),
        open_loop_check="applied" if open_loop_meaningful else "not meaningful (sensitive)",
        max_interval_defect=_largest(defects, m),
        # each interval's defect against its tolerance (> 1: too coarse there)
        interval_defect_ratio=np.maximum(
            np.abs(defects[:, pos]).max(axis=1) / tol.defect_position_m,
            np.abs(defects[:, att]).max(axis=1) / tol.defect_attitude_rad).tolist(),
        tolerances=asdict(tol),
    )
    dense_t = dense_times(result.t)
    flight = Flight(result, problem, m, sim, dense_t, result.sample(dense_t)[0], e_sim)
    checks = _dynamics_checks(report, tol)
    refine = np.asarray(report["interval_defect_ratio"], float)
    refined_by = ["defects"]
    for term in [*problem.terms, problem.time]:
        fields, term_checks = term.check(flight, tol)
        report.update(fields)
        checks.update(term_checks)
        ratio = term.refine(flight, tol) if hasattr(term, "refine") else None
        if ratio is not None:
            refine = np.maximum(refine, ratio)
            refined_by += list(term_checks)
    warnings = _open_loop(report, checks, tol, open_loop_meaningful)
    report["interval_refine_ratio"] = refine.tolist()
    report["refined_by"] = refined_by  # the checks a finer mesh can mend
    report = Report.from_dict(dict(report, warnings=warnings, checks=checks,
                                   passed=all(checks.values()))).to_dict()
    result.verification = report
    converged = result.success if result.solver_converged is None else result.solver_converged
    result.success = converged and report["passed"]
    return report


def _dynamics_checks(report: dict, tol: Tolerances) -> dict:
    """The checks of the dynamics themselves: the energy from e*i, the interval defects and
    the open-loop drift they explain (to first order, nothing else)."""
    d = report["max_interval_defect"]
    return dict(
        energy=report["energy_rel_error"] <= tol.energy_rel,
        defects=(d["position_m"] <= tol.defect_position_m
                 and d["attitude_rad"] <= tol.defect_attitude_rad),
        drift_explained=(report["unexplained_open_loop_drift_m"]
                         <= tol.position_m + 0.25 * report["predicted_open_loop_drift_m"]))


def _open_loop(report: dict, checks: dict, tol: Tolerances, meaningful: bool) -> list:
    """The open-loop end check where it is meaningful (added to ``checks``), else a warning
    when the flight drifts beyond the tolerance (its sensitivity)."""
    warnings = []
    if meaningful:
        checks["open_loop"] = (report["terminal_position_error_m"] <= tol.position_m
                               and report["terminal_velocity_error_m_s"] <= tol.velocity_m_s
                               and report["terminal_attitude_error_rad"] <= tol.attitude_rad)
    elif report["terminal_position_error_m"] > tol.position_m and all(checks.values()):
        d = report["max_interval_defect"]
        warnings.append(
            f"open loop, the flight ends {report['terminal_position_error_m']:.3g} m from the "
            f"goal: it amplifies its {d['position_m']:.1e} m interval defects to a "
            f"predicted {report['predicted_open_loop_drift_m']:.3g} m (sensitivity, not an "
            "error of the optimum); fly "
            "it with a closed-loop tracking controller")
    return warnings


def battery_summary(result: Result, vehicle: Vehicle, battery: Battery = Battery()) -> dict:
    """KiBaM state of charge along the flight (morbidi2016 eq. 11, Remark 3), and the
    equivalent circuit's state of charge at the end and least terminal voltage; with motor
    constants, the motors' voltage against the terminal voltage along the replay
    (``problems.battery._motor_headroom``'s fields, for ``motor_voltage_check``)."""
    from ..problems.battery import _motor_headroom
    sim = simulate(result, vehicle, battery=battery, samples=201)
    y1 = sim["charge_As"][:, 0]
    volts = np.asarray(sim["terminal_voltage_V"], float)
    headroom = _motor_headroom(vehicle, dict(x=sim["x"], u=result.sample(sim["t"])[1]),
                               dict(voltage=volts, min_voltage_V=float(np.min(volts))))
    return dict(final_soc_pct=float(100.0 * sim["pack_soc"][-1]),
                min_voltage_V=float(np.min(volts)),
                y1_start_As=float(y1[0]), y1_end_As=float(y1[-1]),
                y2_end_As=float(sim["charge_As"][-1, 1]),
                discharge_percent=float(100.0 * (y1[0] - y1[-1]) / y1[0]),
                capacity_As=battery.C, gamma=battery.gamma, k_F_Hz=battery.k_F,
                **{k: headroom[k] for k in ("max_motor_voltage_V", "motor_voltage_over_pack_V")
                   if k in headroom})
