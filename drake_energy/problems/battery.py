"""The sagging battery in the plan: the pack's state of charge (and its RC voltage) as
decision variables of the transcription, and the terms built on them -- a reserve at the end
(``--reserve``), a least terminal voltage under load (``--min-voltage``) and the charge drawn
as the objective (``--minimize battery-charge``).

The circuit (:mod:`drake_energy.models.dynamics`: ``battery_ocv``, ``pack_current``,
``terminal_voltage``, ``battery_rates``) is driven by the electrical power P = the motors'
power (net e*i, or each motor's e*i > 0 without regeneration) + the avionics' constant draw.

In the transcription (:class:`BatteryStates`) the state of charge s_k and RC voltage r_k
are variables at every knot, tied interval by interval by

    s_k+1 = s_k - h/C sum_q w_q I(P(c_q), s(c_q), r(c_q)),
    r_k+1 = r_k + h sum_q w_q (I_q / C1 - r(c_q) / (R1 C1)),

a 3-point Gauss-Legendre rule inside the interval, where the rotor speed is exactly
quadratic and the acceleration linear (first-order hold), as for the drawn energy, and s, r
are linear (the pack's time constants, C / I ~ 10^3 s and R1 C1 ~ 10 s, are long against an
interval).  Nodes inside the interval, not only knots: a rule on knot values alone would let
the optimizer hide power between them.

Every term checks its promise on the result's dense interpolant and on the open-loop replay
(:func:`pack_flight`: the circuit's equations integrated by RK4 along the sampled power).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..models import dynamics as dyn
from ..core.errors import InputError
from ..core.lru import LRU
from ..performance.endurance import check_pack_hovers, hover_motor_voltage  # noqa: F401
from ..core.registry import register
from ..vehicles.params import Battery
from .terms import Term

GAUSS_NODES = 3  # Gauss-Legendre points per interval of the battery's integration
OBJECTIVES = ("energy", "battery-charge")


@dataclass(frozen=True)
class BatteryPlan:
    """What a flight asks of its pack (a problem's ``battery``): ``reserve`` [-] the least
    state of charge at the end (a fraction of full), ``min_voltage_V`` [V] the least
    terminal voltage under load, ``soc0`` [-] the state of charge at the start (None: the
    pack's ``soc0``), ``objective`` "energy" (the motors') or "battery-charge" (the charge
    drawn from the pack [A s])."""

    reserve: float | None = None
    min_voltage_V: float | None = None
    soc0: float | None = None
    objective: str = "energy"

    def __post_init__(self):
        if self.reserve is not None and not 0.0 <= self.reserve < 1.0:
            raise InputError(f"the reserve (--reserve) must be in [0, 100) % of the full "
                             f"charge, got {100 * self.reserve:g} %")
        if self.soc0 is not None and not 0.0 < self.soc0 <= 1.0:
            raise InputError(f"the starting charge (--battery-soc) must be in (0, 100] %, got "
                             f"{100 * self.soc0:g} %")
        if self.min_voltage_V is not None and not (self.min_voltage_V > 0
                                                   and math.isfinite(self.min_voltage_V)):
            raise InputError(f"the least voltage (--min-voltage) must be a positive number of "
                             f"V, got {self.min_voltage_V}")
        if self.objective not in OBJECTIVES:
            raise InputError(f"--minimize must be one of {', '.join(OBJECTIVES)}, got "
                             f"'{self.objective}'")

    def describe(self) -> dict:
        return dict(reserve=self.reserve, min_voltage_V=self.min_voltage_V, soc0=self.soc0,
                    objective=self.objective)



register(BatteryPlan)  # a problem's field, read back by value

def pack(problem) -> Battery:
    """The problem's pack with its starting charge (the plan's ``soc0`` over the file's)."""
    b = problem.vehicle.battery
    plan = problem.battery
    return b if plan is None or plan.soc0 is None else replace(b, soc0=float(plan.soc0))


def validate(problem) -> None:
    """Refuse, naming the flag, a battery plan the vehicle or the time mode cannot have."""
    plan = problem.battery
    if plan is None:
        return
    if not isinstance(plan, BatteryPlan):
        raise InputError(f"a problem's battery is a BatteryPlan, got {type(plan).__name__}")
    if getattr(problem.vehicle, "battery", None) is None:
        raise InputError(f"the battery flags (--reserve, --min-voltage, --battery-soc, "
                         f"--minimize battery-charge) need a pack: vehicle "
                         f"'{problem.vehicle.name}' has no [battery] in its file")
    b = pack(problem)
    if plan.reserve is not None and plan.reserve >= b.soc0:
        raise InputError(f"the reserve (--reserve) {100 * plan.reserve:g} % is not below the "
                         f"starting charge {100 * b.soc0:g} %")
    if plan.objective == "battery-charge" and not problem.time.energy_objective:
        raise InputError("--minimize battery-charge replaces the energy objective: it is for "
                         "fixed or free end time, not an energy budget or the fastest flight")
    if plan.min_voltage_V is not None:
        v0 = float(dyn.battery_ocv(b, b.soc0))
        if plan.min_voltage_V >= v0:
            raise InputError(f"the least voltage (--min-voltage) {plan.min_voltage_V:g} V is "
                             f"not below the pack's open-circuit {v0:.2f} V at the start "
                             f"({100 * b.soc0:g} %)")
        _check_hover_voltage(problem, b.soc0, "at the start")
    _check_hover_motor_voltage(problem, b)


def _check_hover_motor_voltage(problem, b: Battery) -> None:
    """Refuse a pack whose terminal voltage under the hover load at the start is below
    what the motors need to hover (``endurance.check_pack_hovers``: the same rule as the
    farthest flight's and ``endurance``'s)."""
    check_pack_hovers(problem.vehicle, b)


def _check_hover_voltage(problem, soc: float, when: str) -> None:
    """Refuse a hover whose terminal voltage at state of charge ``soc``, the RC pair at
    rest (an upper bound: a discharging pair only lowers it), is below the least voltage."""
    b, vmin = replace(pack(problem), R1=0.0, C1=0.0), problem.battery.min_voltage_V
    p = electrical_power_hover(problem)
    v = float(dyn.terminal_voltage(b, soc, dyn.pack_current(b, soc, p)))
    if not v >= vmin:
        say = (f"sags to {v:.2f} V" if math.isfinite(v) else
               f"cannot give that power (at most {dyn.battery_max_power(b, soc):.0f} W)")
        raise InputError(f"the pack {say} in hover {when} ({p:.0f} W through "
                         f"{b.R_internal:g} Ohm at {100 * soc:.1f} % charge); --min-voltage "
                         f"is {vmin:g} V")


def electrical_power_hover(problem) -> float:
    """The pack's load at hover [W]: the vehicle's power in hover, the avionics included
    once (``aero.hover_power``: the forward-flight model's, or the motors' eq. (7))."""
    from ..models import aero
    return aero.hover_power(problem.vehicle)


def avionics_W(vehicle) -> float:
    """The avionics' constant draw [W] (the vehicle's ``avionics_power``; 0 without)."""
    return float(getattr(vehicle, "avionics_power", 0.0) or 0.0)


def terms(problem) -> list:
    """The battery's terms of ``problem`` (none without a plan)."""
    plan = problem.battery
    if plan is None:
        return []
    out = [BatteryStates(problem)]
    if plan.reserve is not None:
        out.append(Reserve(problem))
    if plan.min_voltage_V is not None:
        out.append(MinVoltage(problem))
    if plan.objective == "battery-charge":
        out.append(ChargeObjective(problem))
    return out


# -- the circuit along a sampled flight (the checks) ---------------------------------------

def electrical_power(vehicle, x, u, *, regeneration: bool = True,
                     motor_model: bool = True) -> np.ndarray:
    """The pack's load [W] at states ``x`` (M, n_x) and rotor accelerations ``u`` (M, n_u):
    the motors' e*i (eqs. 1-3 where the motor constants are known and ``motor_model``;
    else the c1..c9 polynomial), per motor only where positive without ``regeneration``,
    plus the avionics; a forward-flight vehicle's power model (``aero.samples_power``,
    whose drive does not regenerate) at the whole state."""
    from ..models import aero, model_of
    if aero.flies_forward(vehicle):
        return aero.samples_power(vehicle, x, u)
    r = model_of(vehicle).rotors
    w, a = np.asarray(x, float)[:, r].T, np.asarray(u, float).T
    if vehicle.motor is not None and motor_model:
        i = dyn.motor_current(w, a, vehicle)
        p = dyn.motor_voltage(w, i, vehicle.motor) * i
    else:
        p = np.array([dyn.rotor_power(w[j], a[j], vehicle.energy) for j in range(len(w))])
    p = p if regeneration else np.maximum(p, 0.0)
    return np.sum(p, axis=0) + avionics_W(vehicle)


_STEPS = LRU(8)  # battery -> its RK4 step as a CasADi function (a pure function of it)


def _rk4_step(battery: Battery):
    """One RK4 step of the circuit, (soc, v_rc) x (h, P0, P1) -> (soc, v_rc), the load
    linear in the step: the equations of :mod:`~drake_energy.models.dynamics` traced once
    in CasADi SX, so a long flight's steps are one compiled call each, not a Python loop of
    scalar calls."""
    import casadi as ca
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 3)
    h, p0, p1 = u[0], u[1], u[2]

    def f(s, r, p):
        i = dyn.pack_current(battery, s, p, r)
        return ca.vertcat(*dyn.battery_rates(battery, s, r, i))

    pm = 0.5 * (p0 + p1)
    k1 = f(x[0], x[1], p0)
    k2 = f(x[0] + h / 2 * k1[0], x[1] + h / 2 * k1[1], pm)
    k3 = f(x[0] + h / 2 * k2[0], x[1] + h / 2 * k2[1], pm)
    k4 = f(x[0] + h * k3[0], x[1] + h * k3[1], p1)
    return ca.Function("circuit_rk4", [x, u], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def pack_flight(battery: Battery, t, power) -> dict:
    """The equivalent circuit driven by ``power`` [W] sampled at times ``t`` [s] (linear in
    between), from (soc0, v_rc = 0): RK4 on the sample grid of the same equations the
    LeafSystem and the plan use.  Returns arrays ``soc`` [-], ``v_rc`` [V], ``current``
    [A], ``voltage`` [V] (terminal) and ``charge_As`` (drawn so far), and the totals
    ``charge_drawn_As``, ``battery_energy_J`` (out of the cells, V_oc I: the load plus the
    internal losses), ``min_voltage_V``, ``final_soc``; NaN where the load exceeds what the
    pack can give."""
    t, P = np.asarray(t, float), np.asarray(power, float)
    M = len(t)
    soc, vrc = np.empty(M), np.empty(M)
    soc[0], vrc[0] = battery.soc0, 0.0
    if M > 1:
        step, _ = _STEPS.get(battery, lambda: _rk4_step(battery))
        steps = np.array(step.mapaccum(M - 1)([battery.soc0, 0.0],
                                             np.vstack([np.diff(t), P[:-1], P[1:]])))
        soc[1:], vrc[1:] = steps[0], steps[1]
    with np.errstate(invalid="ignore"):
        current = np.asarray(dyn.pack_current(battery, soc, P, vrc), float)
        voltage = dyn.terminal_voltage(battery, soc, current, vrc)
        ocv = dyn.battery_ocv(battery, soc)
    charge = (battery.soc0 - soc) * battery.C
    return dict(soc=soc, v_rc=vrc, current=current, voltage=voltage, charge_As=charge,
                charge_drawn_As=float(charge[-1]), final_soc=float(soc[-1]),
                min_voltage_V=float(np.min(voltage)),
                battery_energy_J=float(dyn.cumulative_trapezoid(ocv * current, t)[-1]))


def _flights(flight) -> tuple:
    """(plan, replay): the circuit along the result's dense interpolant (the plan's power
    model) and along the open-loop replay (:func:`flown_pack`, the motors' e*i), memoised
    on the flight."""
    cached = getattr(flight, "_battery_flights", None)
    if cached is not None:
        return cached
    p = flight.problem
    u_dense = flight.result.sample(flight.dense_t)[1]
    plan = pack_flight(pack(p), flight.dense_t, electrical_power(
        p.vehicle, flight.dense_x, u_dense, regeneration=p.regeneration, motor_model=False))
    sim = flight.sim
    replay = flown_pack(p, sim["t"], sim["x"], sim["u"])
    flight._battery_flights = (plan, replay)
    return plan, replay


def flown_pack(problem, t, x, u, vehicle=None) -> dict:
    """The pack along a flight that flew: the equivalent circuit (:func:`pack_flight`, from
    the problem's start charge, the RC pair at rest) loaded by :func:`electrical_power` at
    the flown states ``x`` (M, n_x) and rotor accelerations ``u`` (M, n_u) at times ``t``
    -- the motors' e*i (drawn only, per motor, without the problem's regeneration) plus
    the avionics once.  The one computation of a flown flight's pack: the verification's
    replay (``solve``'s battery line) and the closed-loop flight (``track``'s) both call
    it.  ``vehicle``: the one that flew (a disturbance's errors applied; default the
    problem's).  :func:`pack_flight`'s dict plus ``load_J`` [J] (the load's energy, motors
    and avionics), ``avionics_J`` [J] and, with motor constants, the motors' voltage
    against the pack's (:func:`_motor_headroom`)."""
    v = problem.vehicle if vehicle is None else vehicle
    t = np.asarray(t, float)
    load = electrical_power(v, x, u, regeneration=problem.regeneration)
    out = pack_flight(pack(problem), t, load)
    out.update(load_J=float(dyn.cumulative_trapezoid(load, t)[-1]),
               avionics_J=avionics_W(v) * float(t[-1] - t[0]))
    out.update(_motor_headroom(v, dict(x=x, u=u), out))
    return out


def battery_block(replay: dict, battery: Battery) -> dict:
    """The result's ``battery`` block from a :func:`flown_pack` circuit: the charge, the
    least voltage, the energy out of the cells (``battery_energy_J``, the load plus the
    internal losses) for the motors' (``motor_energy_J``) and the avionics'
    (``avionics_energy_J``), and the motors' voltage headroom where it is known."""
    block = dict(final_soc_pct=100.0 * replay["final_soc"],
                 start_soc_pct=100.0 * battery.soc0,
                 min_voltage_V=replay["min_voltage_V"],
                 charge_drawn_As=replay["charge_drawn_As"],
                 battery_energy_J=replay["battery_energy_J"],
                 motor_energy_J=replay["load_J"] - replay["avionics_J"],
                 avionics_energy_J=replay["avionics_J"],
                 R_internal_Ohm=battery.R_internal, cells=battery.cells)
    block.update({k: replay[k] for k in HEADROOM if k in replay})
    return block


# _motor_headroom's fields
HEADROOM = ("max_motor_voltage_V", "motor_voltage_over_pack_V",
            "top_speed_at_lowest_voltage_rad_s")


def charge_needed(battery: Battery, energy_J: float) -> float:
    """The least charge [A s] that delivers ``energy_J`` [J] from the start charge: the
    cells at their open-circuit voltage (no internal loss), E = int_0^q V_oc(soc0 - q'/C)
    dq' solved for q (rigorous: the terminal voltage never exceeds V_oc).  Inf when the
    pack's whole charge is not enough."""
    q = np.linspace(0.0, battery.soc0 * battery.C, 4001)
    e = dyn.cumulative_trapezoid(dyn.battery_ocv(battery, battery.soc0 - q / battery.C), q)
    return float(np.interp(energy_J, e, q)) if energy_J <= e[-1] else math.inf


def check_reserve(problem, energy_J: float, tf_s: float) -> None:
    """Refuse (InputError, both numbers) a flight whose least energy ``energy_J`` [J] in
    ``tf_s`` [s] (plus the avionics) cannot leave the reserve in the pack, or whose final
    hover, at the most charge that can remain, sags below the least voltage."""
    plan = problem.battery
    if plan is None:
        return
    b = pack(problem)
    total = energy_J + avionics_W(problem.vehicle) * tf_s
    # Two lower bounds of the charge: the energy at the cells' open-circuit voltage, and
    # the series resistance's loss -- the current is convex in the load, so by Jensen a
    # flight of tf_s draws at least tf_s I(E / tf_s) at the start's (highest) voltage.
    rested = replace(b, R1=0.0, C1=0.0)
    steady = float(dyn.pack_current(rested, b.soc0, total / tf_s)) * tf_s
    q = max(charge_needed(b, total), steady if math.isfinite(steady) else math.inf)
    most = b.soc0 - q / b.C
    if plan.min_voltage_V is not None:  # the final hover at the most charge that can remain
        _check_hover_voltage(problem, max(most, 0.0), "at the goal")
    if plan.reserve is None:
        return
    if most < plan.reserve:
        raise InputError(
            f"this flight cannot keep its reserve: it needs at least "
            f"{100 * min(q / b.C, b.soc0):.1f} % of the pack ({total:.0f} J, its least energy"
            f" in {tf_s:.2f} s, through {b.R_internal:g} Ohm), so at most "
            f"{100 * max(most, 0.0):.1f} % can remain from the start {100 * b.soc0:g} %; "
            f"--reserve is {100 * plan.reserve:g} %")


@dataclass(frozen=True)
class BatteryStates(Term):
    """The pack's state of charge (and RC voltage) as variables at every knot and its
    current at the nodes inside every interval: the transcription's extension "battery",
    which the other battery terms then use (the state of charge is its state "soc").  Its
    check: the
    charge the plan draws (the circuit along the dense interpolant) against the replay's,
    within the energy tolerance; it fills ``result.battery``."""

    problem: object

    def add_to(self, tr) -> None:
        tr.extension("battery", pack(self.problem), self.problem)

    def check(self, flight, tol) -> tuple[dict, dict]:
        plan, replay = _flights(flight)
        b = pack(self.problem)
        block = battery_block(replay, b)
        block.update(plan_final_soc_pct=100.0 * plan["final_soc"],
                     plan_charge_drawn_As=plan["charge_drawn_As"])
        flight.result.battery = {**(flight.result.battery or {}), **block}
        q_plan, q_sim = plan["charge_drawn_As"], replay["charge_drawn_As"]
        rel = abs(q_sim - q_plan) / max(abs(q_sim), 1e-12)
        fields = dict(battery_final_soc_pct=block["final_soc_pct"],
                      battery_min_voltage_V=block["min_voltage_V"],
                      battery_charge_drawn_As=q_sim, battery_energy_J=block["battery_energy_J"],
                      battery_plan_charge_drawn_As=q_plan, battery_charge_rel_error=rel)
        ok = bool(np.all(np.isfinite(replay["voltage"])) and np.all(np.isfinite(plan["voltage"]))
                  and rel <= tol.energy_rel)
        checks = dict(battery_charge=ok)
        more, check = motor_voltage_check(block, tol)
        fields.update(more)
        checks.update(check)
        return fields, checks


def motor_voltage_check(block: dict, tol) -> tuple[dict, dict]:
    """The check ``motor_voltage`` of a :func:`_motor_headroom` block (none without motor
    constants): the ESCs give the motors at most the pack's voltage, so a flight whose
    motors need more is not flyable on it, whatever its charge (tolerance: the
    verification's relative energy error on the voltage).  :class:`BatteryStates` and the
    farthest flight (``modes.MaxRange``, on the vehicle's pack) check it alike."""
    if "motor_voltage_over_pack_V" not in block:
        return {}, {}
    fields = dict(max_motor_voltage_V=block["max_motor_voltage_V"],
                  motor_voltage_over_pack_V=block["motor_voltage_over_pack_V"])
    return fields, dict(motor_voltage=bool(block["motor_voltage_over_pack_V"] <= (
        tol.energy_rel * block["max_motor_voltage_V"])))


def pack_motor_voltage_check(flight, tol) -> tuple[dict, dict]:
    """:func:`motor_voltage_check` along the replay's circuit on the problem's pack (the
    vehicle's, at its start charge, for a problem without a battery plan)."""
    _, replay = _flights(flight)
    return motor_voltage_check(replay, tol)


def _motor_headroom(vehicle, sim: dict, replay: dict) -> dict:
    """Where the motor constants are known: the motors' voltage e = R i + K_E w (eq. 3)
    against the pack's terminal voltage along the replay, and the no-load top speed
    K_V V_t at the lowest voltage [rad/s].  :class:`BatteryStates` checks the first (the
    Phantom 2's morbidi2016 motor needs 14.1 V in hover, above a full 3S pack's 12.6 V:
    refused before the solve, :func:`validate`)."""
    if vehicle.motor is None:
        return {}
    from ..models import model_of
    r = model_of(vehicle).rotors
    w, a = np.asarray(sim["x"], float)[:, r].T, np.asarray(sim["u"], float).T
    e = dyn.motor_voltage(w, dyn.motor_current(w, a, vehicle), vehicle.motor).max(axis=0)
    over = float(np.max(e - replay["voltage"]))
    kv = vehicle.motor.K_V * math.pi / 30.0  # [rad/s per V]
    return dict(max_motor_voltage_V=float(np.max(e)), motor_voltage_over_pack_V=over,
                top_speed_at_lowest_voltage_rad_s=kv * replay["min_voltage_V"])


def _charge_slack(b: Battery, plan: dict, tol) -> float:
    """What the energy tolerance allows the state of charge to differ by [-]."""
    return tol.energy_rel * abs(b.soc0 - plan["final_soc"]) + 1e-6


@dataclass(frozen=True)
class Reserve(Term):
    """The state of charge at the end at least the plan's reserve.  Check: on the dense
    interpolant's circuit and on the replay's, within what the energy tolerance allows."""

    problem: object

    def add_to(self, tr) -> None:
        tr.subject_to(["soc"], self.problem.battery.reserve, 1.0, grid="final")

    def check(self, flight, tol) -> tuple[dict, dict]:
        plan, replay = _flights(flight)
        reserve = self.problem.battery.reserve
        slack = _charge_slack(pack(self.problem), plan, tol)
        fields = dict(battery_reserve_pct=100.0 * reserve,
                      battery_final_soc_interpolant_pct=100.0 * plan["final_soc"],
                      battery_final_soc_replay_pct=100.0 * replay["final_soc"])
        return fields, dict(reserve_interpolant=plan["final_soc"] >= reserve - slack,
                            reserve_replay=replay["final_soc"] >= reserve - slack)


def min_voltage_slack(problem, tol) -> float:
    """How far below ``--min-voltage`` [V] a flight's least voltage may be and still keep it:
    what the energy tolerance allows the load to differ, on the pack's span above the floor
    (:class:`MinVoltage`'s check; ``track`` says a flown pack below it)."""
    b = pack(problem)
    return tol.energy_rel * max(float(dyn.battery_ocv(b, b.soc0))
                                - problem.battery.min_voltage_V, 0.0) + 1e-6


@dataclass(frozen=True)
class MinVoltage(Term):
    """The terminal voltage under load at least ``min_voltage_V`` at the interval's
    Gauss-Legendre nodes and at every knot (a current variable per knot, its load that of
    w_k, a_k).  Check: the least voltage of the dense interpolant's circuit and of the
    replay's, allowed below by what the energy tolerance allows the load to differ;
    ``refine``: the intervals where the interpolant dips below."""

    problem: object

    def add_to(self, tr) -> None:
        tr.extension("battery").min_voltage(self.problem.battery.min_voltage_V)

    def _slack(self, flight, tol) -> float:
        return min_voltage_slack(self.problem, tol)

    def check(self, flight, tol) -> tuple[dict, dict]:
        plan, replay = _flights(flight)
        vmin, slack = self.problem.battery.min_voltage_V, self._slack(flight, tol)
        fields = dict(battery_min_voltage_bound_V=vmin,
                      battery_min_voltage_interpolant_V=plan["min_voltage_V"],
                      battery_min_voltage_replay_V=replay["min_voltage_V"])
        return fields, dict(min_voltage_interpolant=plan["min_voltage_V"] >= vmin - slack,
                            min_voltage_replay=replay["min_voltage_V"] >= vmin - slack)

    def refine(self, flight, tol) -> np.ndarray | None:
        plan, _ = _flights(flight)
        vmin, slack = self.problem.battery.min_voltage_V, self._slack(flight, tol)
        n = len(flight.result.t) - 1
        v = np.asarray(plan["voltage"][:-1], float).reshape(n, -1)
        return np.maximum(vmin - v.min(axis=1), 0.0) / slack


@dataclass(frozen=True)
class ChargeObjective(Term):
    """Minimize the charge drawn from the pack, C (soc0 - s_N) [A s], instead of the
    motors' energy: the time mode minimizes ``tr.energy_final``, here that charge times
    the nominal voltage (in the transcription's energy unit).  The losses I^2 R and the sagging
    voltage make it another optimum where the pack has resistance.  Check: the optimum's
    charge (its objective) against the replay's."""

    problem: object

    def add_to(self, tr) -> None:
        tr.extension("battery").charge_objective()

    def check(self, flight, tol) -> tuple[dict, dict]:
        plan, replay = _flights(flight)
        rel = abs(replay["charge_drawn_As"] - plan["charge_drawn_As"]) / max(
            abs(replay["charge_drawn_As"]), 1e-12)
        return (dict(objective="battery charge [A s] (x nominal voltage in objective_J)",
                     battery_objective_charge_As=plan["charge_drawn_As"]),
                dict(charge_objective=rel <= tol.energy_rel))
