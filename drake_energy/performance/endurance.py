"""Endurance and range in steady level flight: the trim of the 3D quadrotor at a speed, its
electrical power, and how long and how far the battery lasts at it (compute only).

Steady level flight at speed V along the body x axis (still air, zero yaw): the linear
body-frame drag of the model (``dynamics.body_drag``, -R diag(d) R' v) and gravity are held
by the thrust, tilted by the pitch theta.  With the body axes b1 = (cos, 0, -sin), b3 =
(sin, 0, cos) the two force balances are

    a sin(theta) = V (d1 cos^2 + d3 sin^2),   a cos(theta) = g - V (d1 - d3) sin cos,

a = T / m; all rotors turn at w = sqrt(T / (n kappa_b)) and draw n P(w) (eq. 7 at zero
rotor acceleration) plus the avionics.  The model's rotors have no translational lift (the
thrust factor does not depend on the inflow), so the power only rises with speed: its
best-endurance speed is hover.  The drag is linear in V, so the power grows more slowly
than V and the best range is at the fastest level flight (the rotors at w_max, or a speed or
pitch bound of the vehicle's ``state_bounds``).  With zero drag the power is flat in V and
the range has no optimum: the vehicle's ``reference_drag`` is used then, and said so, or
(without one) the range is left out (None).

The battery: with the equivalent circuit (``dynamics.pack_current``, when the vehicle's
``Battery`` has one) the state of charge is integrated at constant load power down to the
reserve, the voltage cut-off or, with motor constants, the terminal voltage the motors need
at that speed (e = R i + K_E w: an ESC gives them at most the pack's; ``trim_discharge``),
whichever comes first; otherwise the pack's nominal energy (voltage x capacity) is
shared out at the nominal voltage (an ideal battery), and the result says which.

A vehicle with the forward-flight power model (``models.aero``, ``power_model =
"forward-flight"``) flies instead against its quadratic drag 1/2 rho CdA V^2, and its power
is the model's (``aero.level_power``): the induced power falls with speed (translational
lift) while the profile and parasite powers rise, so both optima are at finite speeds.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..models import aero
from ..models import dynamics as dyn
from ..core.errors import InputError
from ..vehicles.files import more_cells_hint


@dataclass(frozen=True)
class Trim:
    """Steady level flight at ``speed_m_s``: thrust [N], pitch [rad], rotor speed [rad/s],
    the motors' and the total electrical power [W] (total = motors + avionics)."""

    speed_m_s: float
    thrust_N: float
    pitch_rad: float
    rotor_speed_rad_s: float
    motor_power_W: float
    power_W: float


@dataclass(frozen=True)
class Discharge:
    """A constant-power discharge of the pack down to the reserve (or the cut-off): its
    duration [s], the charge [A s] drawn, the energy at the terminals [J] (the load's), the
    lowest terminal voltage [V], the mean current [A] and what ended it."""

    time_s: float
    charge_As: float
    load_energy_J: float
    min_voltage_V: float
    mean_current_A: float
    ended_by: str  # "reserve" or "voltage cut-off" (or MOTORS_ENDED, trim_discharge's)


def drag_of(vehicle) -> tuple[tuple, str]:
    """The body drag [1/s] the steady flight uses and where it comes from: the vehicle's
    drag, or its ``reference_drag`` when the plan's drag is zero; refused when it has
    neither (the range would be unbounded)."""
    if any(vehicle.drag):
        return tuple(vehicle.drag), "the vehicle's [air] drag"
    if any(vehicle.reference_drag):
        return tuple(vehicle.reference_drag), ("the vehicle's [air] reference_drag (its plan's "
                                               "drag is zero)")
    raise InputError(f"vehicle '{vehicle.name}' has no drag ([air] drag and reference_drag are "
                     "zero): with no drag the steady power does not grow with speed and the "
                     "range is unbounded; give the drag (--drag BX BY BZ [1/s])")


def avionics_power(vehicle) -> float:
    """The avionics' constant draw [W] (a vehicle file's ``[airframe] avionics_power``, held
    in its energy coefficients; 0 when absent)."""
    return float(getattr(vehicle.energy, "avionics_power", 0.0) or 0.0)


def hover_motor_voltage(vehicle) -> float | None:
    """The motor voltage e = R i + K_E w (morbidi2016 eq. 3) in hover [V]; None without
    motor constants (a coefficient-form vehicle's motors are not modelled)."""
    if getattr(vehicle, "motor", None) is None:
        return None
    w = vehicle.hover_speed_exact
    return float(dyn.motor_voltage(w, dyn.motor_current(w, 0.0, vehicle), vehicle.motor))


def check_pack_hovers(vehicle, battery=None) -> None:
    """Refuse a pack (``battery``, default the vehicle's, at its ``soc0``) whose terminal
    voltage under the hover load is below what the motors need to hover: every flight on it
    starts in hover and an ESC cannot give a motor more than the pack's voltage.  The one
    rule for every use of the pack: ``solve --reserve`` (problems.battery), ``solve
    --battery``, the farthest flight and ``endurance`` (:func:`endurance`)."""
    b = vehicle.battery if battery is None else battery
    e = hover_motor_voltage(vehicle)
    if e is None or b is None:
        return
    p = aero.hover_power(vehicle)
    v = float(dyn.terminal_voltage(b, b.soc0, dyn.pack_current(b, b.soc0, p)))
    if not v >= e:
        cells = math.ceil(e / float(dyn.battery_ocv(replace(b, cells=1), b.soc0)))
        raise InputError(
            f"vehicle '{vehicle.name}' cannot hover on its pack: its motors need "
            f"{e:.2f} V in hover (e = R i + K_E w), {e - v:.2f} V more than the pack's "
            f"{v:.2f} V under the hover load at {100 * b.soc0:g} % charge ({b.cells} cells, "
            f"{b.R_internal:g} Ohm); a pack of at least {cells} cells, or a motor of higher "
            f"K_V, is needed: {more_cells_hint(vehicle.name, cells)}")


def max_thrust(vehicle) -> float:
    """All rotors at w_max [N]."""
    return vehicle.n_rotors * vehicle.kappa_b * vehicle.w_max**2


def max_payload(vehicle) -> float:
    """The payload [kg] at which full thrust just equals the weight (no margin to fly)."""
    return max_thrust(vehicle) / vehicle.g - vehicle.m


def _pitch_and_accel(V: float, drag, g: float) -> tuple[float, float]:
    """(theta [rad], a = T/m [m/s^2]) of level flight at V [m/s] (the module docstring)."""
    from scipy.optimize import brentq
    d1, _, d3 = drag
    if V == 0.0 or d1 == 0.0:
        return 0.0, g

    def balance(th):
        s, c = math.sin(th), math.cos(th)
        return s * (g - V * (d1 - d3) * s * c) - c * V * (d1 * c * c + d3 * s * s)

    th = brentq(balance, 0.0, 0.5 * math.pi - 1e-9, xtol=1e-14)
    s, c = math.sin(th), math.cos(th)
    return th, (g - V * (d1 - d3) * s * c) / c


def _forward_pitch_and_accel(vehicle, V: float) -> tuple[float, float]:
    """(theta [rad], a = T/m [m/s^2]) of level flight at V [m/s] against the forward-flight
    model's quadratic drag (``aero.drag_force``)."""
    D = float(aero.drag_force((float(V), 0.0, 0.0), vehicle.forward_flight)[0])
    W = vehicle.m * vehicle.g
    return math.atan2(D, W), math.hypot(D, W) / vehicle.m


def _level(vehicle, V: float, drag) -> tuple[float, float]:
    if aero.flies_forward(vehicle):
        return _forward_pitch_and_accel(vehicle, V)
    return _pitch_and_accel(V, drag, vehicle.g)


def trim(vehicle, speed: float, drag=None) -> Trim:
    """The steady level flight of ``vehicle`` at ``speed`` [m/s] with body ``drag`` [1/s]
    (None: :func:`drag_of`; a forward-flight vehicle: its own drag and power); rotor speed
    beyond w_max is refused."""
    forward = aero.flies_forward(vehicle)
    drag = (0.0, 0.0, 0.0) if forward else drag_of(vehicle)[0] if drag is None else tuple(drag)
    th, a = _level(vehicle, float(speed), drag)
    T = vehicle.m * a
    w = math.sqrt(T / (vehicle.n_rotors * vehicle.kappa_b))
    if w > vehicle.w_max * (1 + 1e-12):
        raise InputError(f"vehicle '{vehicle.name}' cannot fly level at {speed:g} m/s: its "
                         f"rotors would need {w:.0f} rad/s, beyond w_max {vehicle.w_max:g}")
    if forward:
        total = float(aero.level_power(vehicle, float(speed)))
        return Trim(float(speed), T, th, w, total - avionics_power(vehicle), total)
    motors = vehicle.n_rotors * float(dyn.rotor_power(w, 0.0, vehicle.energy))
    return Trim(float(speed), T, th, w, motors, motors + avionics_power(vehicle))


def max_speed(vehicle, drag) -> float:
    """The fastest level flight [m/s]: the rotors at w_max, or the vehicle's bound on the
    horizontal speed or the pitch (its ``state_bounds``), whichever comes first."""
    from scipy.optimize import brentq
    bounds = {name: (lo, hi) for name, lo, hi in vehicle.state_bounds}
    a_max = max_thrust(vehicle) / vehicle.m

    def room(V):
        return a_max - _level(vehicle, V, drag)[1]

    hi = 1.0
    while room(hi) > 0 and hi < 1e4:
        hi *= 2.0
    V = brentq(room, 0.0, hi, xtol=1e-10) if room(hi) <= 0 else hi
    for name in ("vx", "vy"):
        if name in bounds:
            V = min(V, abs(bounds[name][0]), abs(bounds[name][1]))
    if "theta" in bounds:
        th_max = min(abs(bounds["theta"][0]), abs(bounds["theta"][1]))
        if _level(vehicle, V, drag)[0] > th_max:
            V = brentq(lambda v: _level(vehicle, v, drag)[0] - th_max, 0.0, V, xtol=1e-10)
    return float(V)


# A LiPo cell is discharged no lower than 3.0 V under load (the usual cut-off; the OCV
# table's 0 % entry, 3.27 V, is where such a cell rests afterwards, params.LIPO_OCV_CELL_V).
CUTOFF_CELL_V = 3.0


def battery_model(battery) -> str:
    """What the discharge uses: the equivalent circuit (its cells, resistance, RC pair) or,
    for a pack without one, its nominal energy."""
    if not _has_circuit(battery):
        return "ideal (nominal energy: voltage x capacity)"
    rc = (f", RC pair {battery.R1:g} Ohm / {battery.C1:g} F" if battery.has_rc
          else ", no RC pair")
    cells = f"{battery.cells} LiPo cell" + ("s" if battery.cells > 1 else "")
    return (f"equivalent circuit ({cells} on the OCV curve, "
            f"R_internal {battery.R_internal:g} Ohm{rc})")


def _has_circuit(battery) -> bool:
    return hasattr(dyn, "pack_current") and getattr(battery, "cells", 0) >= 1


def cutoff_voltage(battery) -> float:
    """The lowest terminal voltage [V] a discharge may reach: ``CUTOFF_CELL_V`` per cell."""
    return CUTOFF_CELL_V * getattr(battery, "cells", 0) if _has_circuit(battery) else 0.0


def discharge(vehicle, power_W: float, reserve: float = 0.0,
              min_voltage: float | None = None) -> Discharge:
    """The pack of ``vehicle`` at a constant load ``power_W`` [W] from its starting charge
    down to ``reserve`` (a fraction of the capacity, in [0, 1)) or the terminal voltage
    ``min_voltage`` [V] (None: :func:`cutoff_voltage`), whichever comes first."""
    b = vehicle.battery
    if _has_circuit(b):
        return _circuit_discharge(b, power_W, reserve,
                                  cutoff_voltage(b) if min_voltage is None else min_voltage)
    usable = (1.0 - reserve) * b.C  # [A s], at the nominal voltage
    current = power_W / b.voltage
    t = usable / current
    return Discharge(t, usable, power_W * t, b.voltage, current, "reserve")


MOTORS_ENDED = "motors' voltage"  # Discharge.ended_by: the pack can no longer drive them


def motor_floor(vehicle, rotor_speed: float) -> float | None:
    """The least terminal voltage [V] at which the pack still drives the motors at
    ``rotor_speed`` [rad/s] in steady flight: their e = R i + K_E w (eq. 3, at zero rotor
    acceleration), where it is above the cut-off; None without motor constants or below
    it (the cut-off ends the discharge first)."""
    if getattr(vehicle, "motor", None) is None or not _has_circuit(vehicle.battery):
        return None
    w = float(rotor_speed)
    e = float(dyn.motor_voltage(w, dyn.motor_current(w, 0.0, vehicle), vehicle.motor))
    return e if e > cutoff_voltage(vehicle.battery) else None


def trim_discharge(vehicle, tr: Trim, reserve: float) -> Discharge:
    """The discharge of steady flight at the trim ``tr``: down to the reserve, the cut-off
    or the terminal voltage its motors need (:func:`motor_floor`: the pack rule along the
    discharge, as ``check_pack_hovers`` is at its start), whichever comes first."""
    import dataclasses
    floor = motor_floor(vehicle, tr.rotor_speed_rad_s)
    d = discharge(vehicle, tr.power_W, reserve, floor)
    if floor is not None and d.ended_by == "voltage cut-off":
        d = dataclasses.replace(d, ended_by=MOTORS_ENDED)
    return d


def _circuit_discharge(b, power_W: float, reserve: float, v_min: float) -> Discharge:
    """The equivalent circuit at constant load power until the reserve or the cut-off:
    without an RC pair the current is a function of soc alone, so the time is the integral
    C ds / I(s) (:func:`_quadrature_discharge`); with one, soc and the RC voltage are
    integrated (``dynamics.battery_rates`` with ``dynamics.pack_current``; LSODA, stiff or
    not, with events)."""
    from scipy.integrate import solve_ivp
    soc0 = b.soc0
    if soc0 <= reserve:
        raise InputError(f"the battery starts at {100 * soc0:.0f} % (its soc0), not above "
                         f"the reserve {100 * reserve:g} %")

    def current(soc, v_rc):
        return float(dyn.pack_current(b, soc, power_W, v_rc))

    def voltage(soc, v_rc):
        i = current(soc, v_rc)
        if not math.isfinite(i):  # beyond the pack's most power: no voltage holds
            return -1.0
        return float(dyn.terminal_voltage(b, soc, i, v_rc))

    v_start = voltage(soc0, 0.0)
    if v_start < v_min:
        why = ("more than the pack can deliver" if v_start < 0 else
               f"the terminal voltage would start at {v_start:.2f} V, below the cut-off")
        raise InputError(f"the battery cannot deliver {power_W:.1f} W: {why} ({v_min:.2f} V "
                         f"= {CUTOFF_CELL_V:g} V x {b.cells} cells)")

    if not b.has_rc:
        return _quadrature_discharge(b, power_W, reserve, v_min, voltage)

    def rates(t, y):
        i = current(y[0], y[1])
        dsoc, dv = dyn.battery_rates(b, y[0], y[1], i)
        return [float(dsoc), float(dv), i, float(dyn.battery_ocv(b, y[0])) * i]

    def at_reserve(t, y):
        return y[0] - reserve

    def at_cutoff(t, y):
        return voltage(y[0], y[1]) - v_min

    for event in (at_reserve, at_cutoff):
        event.terminal, event.direction = True, -1
    # time scale: the charge at the current drawn at the start
    horizon = 2.0 * (soc0 - reserve) * b.C / current(soc0, 0.0) + 10.0
    sol = solve_ivp(rates, (0.0, horizon), [soc0, 0.0, 0.0, 0.0], method="LSODA",
                    events=(at_reserve, at_cutoff), rtol=1e-9, atol=[1e-12, 1e-9, 1e-6, 1e-3],
                    dense_output=False)
    if sol.t_events[0].size:
        t_end, y_end, ended = sol.t_events[0][0], sol.y_events[0][0], "reserve"
    elif sol.t_events[1].size:
        t_end, y_end, ended = sol.t_events[1][0], sol.y_events[1][0], "voltage cut-off"
    else:  # pragma: no cover - the horizon is twice the charge at the largest current
        raise RuntimeError("the discharge reached neither the reserve nor the cut-off")
    v_end = voltage(y_end[0], y_end[1])
    charge = float(y_end[2])
    return Discharge(float(t_end), charge, power_W * float(t_end), float(v_end),
                     charge / float(t_end), ended)


GAUSS_NODES = 64  # Gauss-Legendre nodes of the discharge integral (smooth integrand)


def _quadrature_discharge(b, power_W, reserve, v_min, voltage) -> Discharge:
    """Without an RC pair: the discharge ends at the reserve or where the terminal voltage
    (rising with soc) meets ``v_min`` (brentq); its time is C int ds / I(s) and the charge
    C (soc0 - s_end) (Gauss-Legendre)."""
    from scipy.optimize import brentq
    soc0, end, ended = b.soc0, reserve, "reserve"
    if voltage(reserve, 0.0) < v_min:
        end = brentq(lambda s: voltage(s, 0.0) - v_min, reserve, b.soc0, xtol=1e-12)
        ended = "voltage cut-off"
    x, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    s = end + (soc0 - end) * 0.5 * (x + 1.0)
    current = np.asarray(dyn.pack_current(b, s, power_W), float)
    t = float(b.C * (soc0 - end) * 0.5 * np.sum(w / current))
    charge = float(b.C * (soc0 - end))
    return Discharge(t, charge, power_W * t, float(voltage(end, 0.0)), charge / t, ended)


@dataclass(frozen=True)
class Endurance:
    """What ``drake-energy endurance`` prints (SI units): the hover and best-endurance
    flight, the best-range flight, the rates per minute and per km, the maker's figure."""

    vehicle: str
    mass_kg: float
    payload_kg: float
    max_payload_kg: float
    reserve_pct: float
    battery_model: str
    drag_1_s: tuple
    drag_source: str
    avionics_power_W: float
    hover_power_W: float
    hover_time_s: float
    best_endurance_speed_m_s: float
    best_endurance_power_W: float
    best_endurance_time_s: float
    best_range_speed_m_s: float | None
    best_range_power_W: float | None
    best_range_time_s: float | None
    best_range_m: float | None
    max_speed_m_s: float | None
    energy_per_min_J: float  # at the best-endurance speed, at the terminals
    charge_per_min_As: float
    energy_per_km_J: float | None  # at the best-range speed (None: no drag, no optimum)
    charge_per_km_As: float | None
    min_voltage_V: float  # the lowest terminal voltage of the best-range (or hover) discharge
    ended_by: str  # what ends the best-range flight: "reserve", "voltage cut-off" or
    # MOTORS_ENDED (the pack's voltage below what the motors need at that speed)
    reference: dict | None  # the maker's figure: flight_time_min, source (or None)
    notes: tuple = ()
    # the speed [m/s] up to which the model's static power plus linear drag holds: the
    # rotors' hover induced velocity (None: no rotor radius known), and what is beyond it
    model_valid_speed_m_s: float | None = None
    warnings: tuple = ()

    def to_dict(self) -> dict:
        d = asdict(self)
        d["drag_1_s"], d["notes"] = list(self.drag_1_s), list(self.notes)
        d["warnings"] = list(self.warnings)
        return d


def rotor_radius(vehicle) -> float | None:
    """The propeller's radius [m]: the physical form's, else the vehicle files' convention
    that the bounding radius is the arm plus the propeller; None if neither is known."""
    prop = getattr(vehicle, "propeller", None)
    if prop is not None:
        return float(prop.r)
    radius, arm = getattr(vehicle, "radius", None), vehicle.airframe.ell
    return float(radius - arm) if radius is not None and radius > arm else None


def hover_induced_velocity(vehicle) -> float | None:
    """The rotors' induced velocity in hover, v_h = sqrt(T / (2 rho A)) [m/s] (momentum
    theory; Leishman, "Principles of Helicopter Aerodynamics", 2nd ed., 2006, ch. 2), T the
    thrust per rotor at hover, A its disk; None without a rotor radius.  Flying faster than
    about v_h, a rotor's induced power falls (translational lift, Leishman ch. 2, forward
    flight): the static thrust-stand power P(w) overstates the induced power there, and
    linear drag understates the parasite power, so its speeds and range are the model's,
    not the vehicle's (the forward-flight model, ``models.aero``, holds beyond it)."""
    r = rotor_radius(vehicle)
    if r is None:
        return None
    prop = getattr(vehicle, "propeller", None)
    rho = float(prop.rho) if prop is not None else 1.225  # ISA sea level [kg/m^3]
    thrust = vehicle.m * vehicle.g / vehicle.n_rotors
    return math.sqrt(thrust / (2.0 * rho * math.pi * r * r))


def _validity_warnings(v, speeds: dict) -> tuple:
    """One warning for the speeds (name -> m/s) beyond what the static model can claim
    (none for a forward-flight vehicle: its rotor model holds beyond the hover induced
    velocity)."""
    v_h = hover_induced_velocity(v)
    if v_h is None or aero.flies_forward(v):
        return ()
    beyond = {name: V for name, V in speeds.items() if V is not None and V > v_h}
    if not beyond:
        return ()
    said = ", ".join(f"{name} {V:.3g} m/s" for name, V in beyond.items())
    return (f"{said} beyond {v_h:.2g} m/s, the rotors' hover induced velocity: there the "
            "static model is no longer what the rotors draw (without translational lift it "
            "overstates the induced power; its linear drag understates the parasite power), "
            "so these speeds and the range are the model's, not the vehicle's; "
            "--power-model forward-flight flies the forward-flight rotor model",)


def reference_of(vehicle) -> dict | None:
    """The maker's flight-time figure a vehicle file cites (``[reference]``
    flight_time_min and source), or None."""
    ref = getattr(vehicle, "reference", None)
    if not ref:
        return None
    get = ref.get if isinstance(ref, dict) else (lambda k, d=None: getattr(ref, k, d))
    minutes = get("flight_time_min")
    if minutes is None:
        return None
    return dict(flight_time_min=float(minutes), flight_time_s=60.0 * float(minutes),
                source=str(get("source", "") or ""))


def endurance(vehicle, *, reserve_pct: float = 0.0, payload_kg: float = 0.0,
              drag=None) -> Endurance:
    """Hover time, the best-endurance and best-range speeds with their time and range, and
    the energy and charge per minute and per km of ``vehicle`` (a 3D quadrotor with a
    ``battery``), carrying ``payload_kg`` [kg] and landing with ``reserve_pct`` [%] of the
    charge; ``drag`` [1/s] replaces the vehicle's (None: :func:`drag_of`)."""
    from scipy.optimize import minimize_scalar

    from ..models import model_of
    if "steady-flight" not in model_of(vehicle).supports:
        raise InputError(f"endurance flies the 3D quadrotor in steady level flight; vehicle "
                         f"'{vehicle.name}' flies the {vehicle.model_name} model")
    if getattr(vehicle, "battery", None) is None:
        raise InputError(f"vehicle '{vehicle.name}' has no battery: give its file a [battery] "
                         "section (capacity_As, voltage) to compute its endurance")
    for label, value in (("--reserve", reserve_pct), ("--payload", payload_kg)):
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise InputError(f"{label} must be a finite number, got {value!r}")
    if not 0.0 <= reserve_pct < 100.0:
        raise InputError(f"the reserve (--reserve) must be a percentage in [0, 100), got "
                         f"{reserve_pct:g}")
    if payload_kg < 0:
        raise InputError(f"the payload (--payload) must be >= 0 kg, got {payload_kg:g}")
    most = max_payload(vehicle)
    if payload_kg >= most:
        raise InputError(f"vehicle '{vehicle.name}' cannot lift {payload_kg:g} kg: its full "
                         f"thrust ({max_thrust(vehicle):.3g} N) lifts at most {most:.3g} kg "
                         "of payload, with nothing left to fly")
    notes = []
    forward = aero.flies_forward(vehicle)
    if forward:
        if drag is not None:
            raise InputError(f"vehicle '{vehicle.name}' flies with the forward-flight power "
                             "model, whose drag is its [forward_flight] CdA: --drag is for "
                             "the static model (--power-model static)")
        ff = vehicle.forward_flight
        drag, source = (0.0, 0.0, 0.0), (f"forward-flight model: CdA {ff.CdA:g} m^2, "
                                         f"quadratic")
    elif drag is None:
        try:
            drag, source = drag_of(vehicle)
        except InputError:
            drag, source = (0.0, 0.0, 0.0), "none: [air] drag and reference_drag are zero"
    else:
        drag = tuple(float(c) for c in drag)
        if len(drag) != 3 or min(drag) < 0 or not any(drag):
            raise InputError(f"--drag needs three coefficients >= 0 [1/s], not all zero, got "
                             f"{drag}")
        source = "--drag"
    if any(vehicle.wind):
        notes.append("still air: the vehicle's [air] wind is not used")
    v = vehicle.with_mass(vehicle.m + payload_kg) if payload_kg else vehicle
    check_pack_hovers(v)  # the same rule as solve --reserve: the motors within the pack
    reserve = reserve_pct / 100.0
    hover = trim(v, 0.0, drag)
    hover_dis = trim_discharge(v, hover, reserve)
    out = dict(vehicle=vehicle.name, mass_kg=v.m, payload_kg=float(payload_kg),
               max_payload_kg=most, reserve_pct=float(reserve_pct),
               battery_model=battery_model(vehicle.battery), drag_1_s=drag,
               drag_source=source, avionics_power_W=avionics_power(vehicle),
               hover_power_W=hover.power_W, hover_time_s=hover_dis.time_s,
               reference=reference_of(vehicle))
    if not any(drag) and not forward:
        notes.append(f"no drag: the steady power is {hover.power_W:.3g} W at every speed, so "
                     "best endurance is any speed (hover shown) and the range is unbounded; "
                     "give --drag BX BY BZ [1/s] for the range")
        return Endurance(**out, best_endurance_speed_m_s=0.0,
                         best_endurance_power_W=hover.power_W,
                         best_endurance_time_s=hover_dis.time_s,
                         best_range_speed_m_s=None, best_range_power_W=None,
                         best_range_time_s=None, best_range_m=None, max_speed_m_s=None,
                         energy_per_min_J=60.0 * hover.power_W,
                         charge_per_min_As=60.0 * hover_dis.mean_current_A,
                         energy_per_km_J=None, charge_per_km_As=None,
                         min_voltage_V=hover_dis.min_voltage_V, ended_by=hover_dis.ended_by,
                         notes=tuple(notes), model_valid_speed_m_s=hover_induced_velocity(v))
    v_top = max_speed(v, drag)

    def power(V):
        return trim(v, V, drag).power_W

    # best endurance: the least power (the model's: hover, see the module docstring)
    opt = minimize_scalar(power, bounds=(0.0, v_top), method="bounded",
                          options=dict(xatol=1e-6))
    V_end = float(opt.x) if opt.fun < hover.power_W else 0.0
    end = trim(v, V_end, drag)
    end_dis = trim_discharge(v, end, reserve) if V_end else hover_dis
    if V_end == 0.0 and not forward:
        notes.append("best endurance is hover: the model's rotors have no translational lift, "
                     "so the steady power rises with speed")

    # best range: the most distance V t(P(V)) (ideal battery: the least P/V), searched with
    # the RC pair at its steady state (R1 in series: quasi-steady, the pair's time constant
    # being short against the flight), the final numbers with the full circuit
    fast = _quasi_steady(v)

    def minus_range(V):
        try:
            return -V * trim_discharge(fast, trim(v, V, drag), reserve).time_s
        except InputError:  # a power (or a voltage) the pack cannot give: no range there
            return 0.0

    rng = minimize_scalar(minus_range, bounds=(1e-3 * v_top, v_top), method="bounded",
                          options=dict(xatol=1e-6 * v_top))
    V_rng = float(rng.x)
    if minus_range(v_top) <= rng.fun:  # the optimum at the bound (the search stops short)
        V_rng = v_top
    if V_rng > 0.999 * v_top and not forward:
        notes.append(f"the best-range speed is the fastest level flight ({v_top:.3g} m/s): "
                     "with linear drag the power grows more slowly than the speed")
    best = trim(v, V_rng, drag)
    rng_dis = trim_discharge(v, best, reserve)
    return Endurance(
        **out, best_endurance_speed_m_s=V_end, best_endurance_power_W=end.power_W,
        best_endurance_time_s=end_dis.time_s,
        best_range_speed_m_s=V_rng, best_range_power_W=best.power_W,
        best_range_time_s=rng_dis.time_s, best_range_m=V_rng * rng_dis.time_s,
        max_speed_m_s=v_top,
        energy_per_min_J=60.0 * end.power_W,
        charge_per_min_As=60.0 * end_dis.mean_current_A,
        energy_per_km_J=1000.0 * best.power_W / V_rng,
        charge_per_km_As=1000.0 * rng_dis.mean_current_A / V_rng,
        min_voltage_V=rng_dis.min_voltage_V, ended_by=rng_dis.ended_by, notes=tuple(notes),
        model_valid_speed_m_s=hover_induced_velocity(v), warnings=_validity_warnings(v, {
            "best endurance": V_end or None, "best range": V_rng,
            "fastest level flight": v_top}))


def _quasi_steady(vehicle):
    """The vehicle with its RC pair, if any, at steady state: R1 in series with R_internal."""
    import dataclasses
    b = vehicle.battery
    if not (_has_circuit(b) and b.has_rc):
        return vehicle
    return dataclasses.replace(vehicle, battery=dataclasses.replace(
        b, R_internal=b.R_internal + b.R1, R1=0.0, C1=0.0))


def power_curve(vehicle, speeds, drag=None) -> np.ndarray:
    """The total electrical power [W] of level flight at each of ``speeds`` [m/s]."""
    return np.array([trim(vehicle, float(V), drag).power_W for V in speeds])
