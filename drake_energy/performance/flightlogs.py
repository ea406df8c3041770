"""Flight logs: read them, price their motion with the forward-flight model, fit the model.

A flight log gives the vehicle's motion (positions, velocities, attitude) and, where the
pack is instrumented, the battery's voltage and current.  Three formats:

* ``m100``: the CSV layout of the Carnegie Mellon DJI Matrice 100 delivery flights
  (Rodrigues et al., "Data Collected with Package Delivery Quadcopter Drone", CMU 2020,
  doi 10.1184/R1/12683453, CC BY 4.0; Scientific Data 8, 155, 2021).  What the data shows
  of its frames: ``position_x/_y`` are longitude/latitude [deg] (local metres by an
  equirectangular projection about the first fix), ``position_z`` a GNSS altitude that
  drifts by metres; ``velocity_*`` are in a body frame, rotated to the world (east, north,
  up) by the quaternion ``orientation_x/_y/_z/_w`` (they then match the differentiated
  positions to ~0.2 m/s rms; read as world velocities they are off by metres per second);
  ``linear_acceleration_*`` does not match the differentiated velocity and is not used;
  the anemometer rides on the vehicle, in its rotor wash, and is not used (zero wind).
  The payload of each flight is in the data set's ``parameters.csv`` beside the logs.
* ``ulog``: a PX4 ULog through ``pyulog``: ``vehicle_local_position`` (NED, turned to ENU),
  ``vehicle_attitude``, ``battery_status`` (voltage and current), ``wind`` where estimated.
* ``columns``: any CSV, its columns named by ``--columns`` (:func:`parse_columns`).

The readers are in ``flightlog_readers`` (their names importable from here too).

The acceleration is the slope of a local-linear fit of the velocity over +-``HALF_WINDOW``
(irregular sampling and gaps alike).  The model's energy uses the motion alone
(``models.aero.motion_power``); the battery columns give only the measured energy beside
it and the data of a fit.  SI units throughout.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import InputError
from ..models import aero
from ..vehicles.params import G, ForwardFlight
from .flightlog_readers import (AIRBORNE_HEIGHT, CITATION, CLIMB_SPEED,  # noqa: F401
                                COLUMN_UNITS, CRUISE_SPEED, FORMATS, HALF_WINDOW, LIFT_SPEED,
                                M100_COLUMNS, MOVING_SPEED, PHASES, R_EARTH, FlightLog,
                                local_linear, lonlat_to_local, parse_columns,
                                quaternion_matrices, read_columns, read_log, read_m100,
                                read_parameters, read_ulog)


# -- the model's power over a log ----------------------------------------------------------


@dataclass(frozen=True)
class Airframe:
    """What the log's motion is priced with: the forward-flight parameters, the all-up mass
    without payload, the rotors, the avionics' draw."""

    ff: ForwardFlight
    mass: float  # all-up mass without the payload [kg]
    n_rotors: int = 4
    avionics_power: float = 0.0  # [W]
    g: float = G

    @staticmethod
    def of(vehicle) -> "Airframe":
        if getattr(vehicle, "forward_flight", None) is None:
            raise InputError(f"vehicle '{vehicle.name}' has no forward-flight parameters (a "
                             "[forward_flight] table, see vehicles/m100.toml): a flight log's "
                             "motion needs them")
        return Airframe(vehicle.forward_flight, vehicle.m, vehicle.n_rotors,
                        vehicle.energy.avionics_power, vehicle.g)


def model_power(log: FlightLog, frame: Airframe, payload_kg: float = 0.0, window=None):
    """The model's battery power [W] over ``window`` of ``log`` (default: airborne), from
    the motion alone."""
    s = log.airborne if window is None else window
    return aero.motion_power(log.v[s].T, log.a[s].T, log.wind, frame.mass + payload_kg,
                             frame.ff, frame.n_rotors, frame.g, frame.avionics_power)


def _payload(log: FlightLog, payload_kg: float | None) -> float:
    if payload_kg is not None:
        return float(payload_kg)
    return float(log.payload_kg or 0.0)


@dataclass(frozen=True)
class Prediction:
    """A flight's energy, the model's beside the measured, per phase and in all."""

    name: str
    duration_s: float
    energy_J: float
    measured_energy_J: float | None
    phases: dict  # phase -> dict(duration_s, energy_J, measured_energy_J)
    payload_kg: float
    notes: tuple = ()

    @property
    def error_pct(self) -> float | None:
        if self.measured_energy_J is None:
            return None
        return 100.0 * (self.energy_J - self.measured_energy_J) / self.measured_energy_J

    def to_dict(self) -> dict:
        return dict(log=self.name, duration_s=self.duration_s, energy_J=self.energy_J,
                    measured_energy_J=self.measured_energy_J, error_pct=self.error_pct,
                    payload_kg=self.payload_kg, phases=self.phases, notes=list(self.notes))


# A log that cannot be of the vehicle predicted: on the same motion the model's mean power
# and the measured differ by more than MISMATCH_FACTOR either way.  Measured (the 28 flights
# of the CMU M100 data set the predict command reads, against the m100 preset): totals
# within -5.2 .. +7.0 %, hover phases within -7.1 .. +25.5 %; the phantom2 and crazyflie21
# presets on the same logs: +173 % and -98.5 %.  A factor of 2 is beyond any model error of
# the right vehicle, and at the same rotors it is a 1.6x mass (hover power ~ m^1.5).
MISMATCH_FACTOR = 2.0


def power_mismatch(prediction: Prediction) -> tuple | None:
    """(the model's, the measured) mean power [W] over the airborne window when they differ
    by more than :data:`MISMATCH_FACTOR` (the log cannot be of this vehicle), else None;
    None without a measured power."""
    p = prediction
    if not p.measured_energy_J or p.duration_s <= 0:
        return None
    model, measured = p.energy_J / p.duration_s, p.measured_energy_J / p.duration_s
    if measured <= 0 or 1 / MISMATCH_FACTOR <= model / measured <= MISMATCH_FACTOR:
        return None
    return model, measured



def base_mismatch(logs, frame: Airframe, payloads) -> list:
    """The logs that cannot be of the vehicle ``frame`` models, judged before any fit as
    ``predict`` judges one log (:func:`power_mismatch`), as (log name, what, the model's
    [W], the measured [W]) for each pair beyond :data:`MISMATCH_FACTOR`: what ``mean``, the
    mean power over the airborne window on the log's motion; ``hover``, the vehicle's hover
    power at rest (with the log's payload) against the log's mean power in its hover
    phase."""
    out = []
    for log, pay in zip(logs, payloads):
        p = predict(log, frame, pay)
        both = power_mismatch(p)
        if both is not None:
            out.append((log.name, "mean", *both))
        h = p.phases["hover"]
        if h["duration_s"] <= 0 or not h["measured_energy_J"]:
            continue
        rest = float(aero.motion_power((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), log.wind,
                                       frame.mass + pay, frame.ff, frame.n_rotors, frame.g,
                                       frame.avionics_power))
        measured = h["measured_energy_J"] / h["duration_s"]
        if rest > 0 and not 1 / MISMATCH_FACTOR <= rest / measured <= MISMATCH_FACTOR:
            out.append((log.name, "hover", rest, measured))
    return out


def _phase_energy(t, p, phase) -> dict:
    """Energy [J] by phase: each interval counted in the phase of its start."""
    dt = np.diff(t)
    mid = 0.5 * (p[1:] + p[:-1]) * dt
    return {ph: float(mid[phase[:-1] == ph].sum()) for ph in PHASES}


def predict(log: FlightLog, frame: Airframe, payload_kg: float | None = None) -> Prediction:
    """The model's energy for the motion of ``log`` (airborne window), beside the measured."""
    s = log.airborne
    if s.stop - s.start < 2:
        raise InputError(f"{log.name}: no climb or descent faster than {LIFT_SPEED} m/s in the "
                         "log: no flight to predict (a ground test?)")
    pay = _payload(log, payload_kg)
    t = log.t[s]
    P = np.asarray(model_power(log, frame, pay), float)
    phase = log.phase[s]
    model = _phase_energy(t, P, phase)
    dur = {ph: float(np.diff(t)[phase[:-1] == ph].sum()) for ph in PHASES}
    measured = None
    meas = dict.fromkeys(PHASES)
    if log.power is not None:
        meas = _phase_energy(t, log.power[s], phase)
        measured = float(np.trapezoid(log.power[s], t))
    phases = {ph: dict(duration_s=dur[ph], energy_J=model[ph], measured_energy_J=meas[ph])
              for ph in PHASES}
    return Prediction(log.name, float(t[-1] - t[0]), float(np.trapezoid(P, t)), measured,
                      phases, pay, log.notes)


# -- identification ------------------------------------------------------------------------

# The parameters a flight-log fit moves, with their bounds (physical: an induced factor of
# at least the ideal rotor's 1, an efficiency below 1, powers >= 0).
FIT_BOUNDS = {"kappa": (1.0, 3.0), "P0": (0.0, math.inf), "k": (0.0, 30.0),
              "avionics_power": (0.0, math.inf), "eta": (0.3, 1.0)}
FIT_NAMES = tuple(FIT_BOUNDS)
FIT_TOL = 1e-6  # relative tolerance of the cost and the parameters (least_squares ftol, xtol)


def drag_area_from_tilt(logs, mass: float, rho: float, g: float = G) -> float:
    """The body's drag area CdA [m^2] from the attitude alone: the thrust's horizontal part
    (along the body z axis, its vertical part holding m (g + a_z)) less m a_h is the drag,
    1/2 rho CdA |v| v_h, fitted by least squares (zero wind); independent of the power."""
    num = den = 0.0
    for log in logs:
        s = log.airborne
        if log.attitude is None or s.stop - s.start < 10:
            continue
        zb = log.attitude[s, :, 2]
        m = mass + float(log.payload_kg or 0.0)
        a, v = log.a[s], log.v[s]
        Fz = m * (g + a[:, 2])
        drag = Fz[:, None] * zb[:, :2] / zb[:, 2:3] - m * a[:, :2]
        basis = 0.5 * rho * np.linalg.norm(v, axis=1)[:, None] * v[:, :2]
        num += float((basis * drag).sum())
        den += float((basis * basis).sum())
    if den <= 0:
        raise InputError("no log has the attitude to take the drag area from: give --cda")
    return max(num / den, 0.0)


@dataclass(frozen=True)
class Fit:
    """A flight-log identification: the fitted parameters and their quality."""

    frame: Airframe
    names: tuple  # the fitted parameters' names
    std: dict  # their standard errors (from the Jacobian, inflated for correlated samples)
    at_bound: tuple  # the ones that ended on a bound
    rms_W: float  # in-sample power rms [W]
    samples: int



def fitted_value(fit: Fit, name: str) -> float:
    """The fitted value of parameter ``name`` (a :data:`FIT_BOUNDS` key or ``CdA``)."""
    return fit.frame.avionics_power if name == "avionics_power" else getattr(fit.frame.ff, name)


def undetermined(fit: Fit) -> tuple:
    """The fitted parameters the data does not determine, as (name, why): a standard error
    larger than the value itself (no significant digit) or a value on its bound (the
    optimum lies beyond what the model allows, or nowhere)."""
    out = []
    for n in fit.names:
        x, s = fitted_value(fit, n), fit.std.get(n, math.nan)
        lo, hi = FIT_BOUNDS[n]
        why = ([f"+- {s:.2g}" if math.isfinite(s) else "with no standard error (a singular "
                "fit)"] if not math.isfinite(s) or s > abs(x) else []) + (
            [f"on its bound of {lo:g} .. {hi:g}"] if n in fit.at_bound else [])
        if why:
            out.append((n, f"{x:.3g} " + ", ".join(why)))
    return tuple(out)


def _stack(logs, payloads):
    parts = {k: [] for k in ("v", "a", "m", "P", "w", "i")}
    for i, (log, pay) in enumerate(zip(logs, payloads)):
        s = log.airborne
        if log.power is None:
            raise InputError(f"{log.name}: no battery power in the log: nothing to fit to")
        if s.stop - s.start < 10:
            continue
        t = log.t[s]
        parts["v"].append(log.v[s])
        parts["a"].append(log.a[s])
        parts["m"].append(np.full(len(t), pay))
        parts["P"].append(log.power[s])
        parts["w"].append(np.gradient(t))  # trapezoid weights: residual^2 integrates in time
        parts["i"].append(np.full(len(t), i))
    if not parts["v"]:
        raise InputError("no log has an airborne window of at least 10 samples to fit")
    return {k: np.concatenate(v) for k, v in parts.items()}


def fit_logs(logs, frame: Airframe, payloads=None, names=FIT_NAMES) -> Fit:
    """Least squares of the model's power on the measured battery power over the logs'
    airborne samples (each sample weighted by its time step), the ``names`` parameters
    bounded by ``FIT_BOUNDS``, the others kept from ``frame``."""
    from scipy.optimize import least_squares
    payloads = [_payload(g, None) for g in logs] if payloads is None else payloads
    d = _stack(logs, payloads)
    names = tuple(names)
    sw = np.sqrt(d["w"])
    wind = logs[0].wind

    def unpack(x):
        kv = dict(zip(names, x))
        av = kv.pop("avionics_power", frame.avionics_power)
        return dataclasses.replace(frame, ff=dataclasses.replace(frame.ff, **kv),
                                   avionics_power=av)

    def residual(x):
        f = unpack(x)
        P = aero.motion_power(d["v"].T, d["a"].T, wind, f.mass + d["m"], f.ff, f.n_rotors,
                              f.g, f.avionics_power)
        return (P - d["P"]) * sw

    x0 = np.array([frame.avionics_power if n == "avionics_power" else getattr(frame.ff, n)
                   for n in names], float)
    lo = np.array([FIT_BOUNDS[n][0] for n in names])
    hi = np.array([FIT_BOUNDS[n][1] for n in names])
    x0 = np.clip(x0, lo + 1e-9, np.where(np.isfinite(hi), hi - 1e-9, np.inf))
    r = least_squares(residual, x0, bounds=(lo, hi), x_scale=np.maximum(np.abs(x0), 1e-2),
                      ftol=FIT_TOL, xtol=FIT_TOL)
    dof = max(len(r.fun) - len(r.x), 1)
    try:  # x 10: the samples are correlated over ~10 (the derivative's window)
        cov = np.linalg.inv(r.jac.T @ r.jac) * (2.0 * r.cost / dof) * 10.0
        std = dict(zip(names, np.sqrt(np.diag(cov)).tolist()))
    except np.linalg.LinAlgError:
        std = dict.fromkeys(names, math.nan)
    span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    bound = tuple(n for n, x, a, b, w in zip(names, r.x, lo, hi, span)
                  if x - a < 1e-4 * w or b - x < 1e-4 * w)
    rms = float(np.sqrt(np.sum((r.fun / sw) ** 2 * d["w"]) / d["w"].sum()))
    return Fit(unpack(r.x), names, std, bound, rms, len(d["P"]))


def naive_means(logs, payloads) -> dict:
    """The naive model: each payload's mean measured power over ``logs`` [W]."""
    acc = {}
    for log, pay in zip(logs, payloads):
        s = log.airborne
        if log.power is None or s.stop - s.start < 10:
            continue
        t = log.t[s]
        e, d = acc.get(pay, (0.0, 0.0))
        acc[pay] = (e + float(np.trapezoid(log.power[s], t)), d + float(t[-1] - t[0]))
    return {k: e / d for k, (e, d) in acc.items()}


@dataclass(frozen=True)
class Validation:
    """Flight-level cross-validation: each held-out flight's energy error, model and naive,
    and the power rms by phase over the held-out samples."""

    scheme: str
    flights: tuple  # (name, payload, model error [-], naive error [-] or nan)
    phase_rms_W: dict

    def summary(self, which: str = "model") -> dict:
        e = np.array([f[2] if which == "model" else f[3] for f in self.flights], float)
        e = e[np.isfinite(e)]
        if not len(e):
            return dict(n=0)
        return dict(n=len(e), median_pct=100 * float(np.median(np.abs(e))),
                    p90_pct=100 * float(np.percentile(np.abs(e), 90)),
                    bias_pct=100 * float(np.mean(e)), max_pct=100 * float(np.abs(e).max()))


def cross_validate(logs, frame: Airframe, payloads, groups, scheme: str,
                   names=FIT_NAMES) -> Validation:
    """Fit on all groups but one, predict the flights of the one held out, for each group
    (``groups``: one label per log; leave-one-out when every label differs)."""
    rows, sq = [], {p: [] for p in PHASES}
    labels = list(dict.fromkeys(groups))
    for g in labels:
        train = [i for i, h in enumerate(groups) if h != g]
        test = [i for i, h in enumerate(groups) if h == g]
        if not train:
            continue
        f = fit_logs([logs[i] for i in train], frame, [payloads[i] for i in train], names)
        naive = naive_means([logs[i] for i in train], [payloads[i] for i in train])
        for i in test:
            log = logs[i]
            s = log.airborne
            if log.power is None or s.stop - s.start < 10:
                continue
            t = log.t[s]
            P = np.asarray(model_power(log, f.frame, payloads[i]), float)
            meas = float(np.trapezoid(log.power[s], t))
            n = naive.get(payloads[i])
            rows.append((log.name, payloads[i], float(np.trapezoid(P, t)) / meas - 1.0,
                         n * float(t[-1] - t[0]) / meas - 1.0 if n else math.nan))
            ph = log.phase[s]
            for p in PHASES:
                sq[p].append((P - log.power[s])[ph == p])
    rms = {p: float(np.sqrt(np.mean(np.concatenate(v) ** 2))) for p, v in sq.items()
           if v and sum(len(x) for x in v)}
    return Validation(scheme, tuple(rows), rms)


def best_speeds(vehicle, payload_kg: float = 0.0, v_max: float = 40.0) -> dict:
    """Level flight in still air: the best-endurance speed (least power) and the best-range
    speed (least energy per metre) [m/s], their powers [W] and the hover power [W]."""
    v = vehicle.with_mass(vehicle.m + payload_kg) if payload_kg else vehicle
    V = np.linspace(0.0, v_max, 4001)
    P = np.asarray(aero.level_power(v, V), float)
    ie, ir = int(np.argmin(P)), 1 + int(np.argmin(P[1:] / V[1:]))
    return dict(hover_W=float(P[0]), endurance_speed=float(V[ie]), endurance_W=float(P[ie]),
                range_speed=float(V[ir]), range_W=float(P[ir]),
                range_J_per_m=float(P[ir] / V[ir]))


# -- forward-flight parameters of a vehicle known only by its static model -----------------

# Defaults of a derived [forward_flight] table (derive_forward_flight), with their sources:
FIGURE_OF_MERIT = 0.6  # hover figure of merit of a small fixed-pitch propeller [-]: the
# 0.5-0.65 of small UAV propellers measured by Bauersfeld and Scaramuzza 2022 ("Range,
# Endurance, and Optimal Speed Estimates for Multicopters", RA-L 7(2), Sect. IV)
KAPPA = 1.15  # induced-power factor [-]: Leishman 2006, Sect. 3.3
# The body's drag area per rotor disk area [-]: the M100's CdA 0.108 m^2 (from the tilt of
# the CMU flights, drag_area_from_tilt) over its 4 x pi 0.1651^2 m^2 of disks.
DRAG_AREA_PER_DISK = 0.108 / (4 * math.pi * 0.1651**2)


def derive_forward_flight(vehicle, radius: float, *, rho: float = 1.225,
                          figure_of_merit: float = FIGURE_OF_MERIT, kappa: float = KAPPA,
                          source: str = "") -> ForwardFlight:
    """A vehicle's forward-flight parameters from its own data: the rotor radius [m] and the
    static model's hover power.  The hover shaft power is the ideal induced power over the
    figure of merit, its part beyond kappa x ideal the profile power P0, the drag area the
    disks' area times ``DRAG_AREA_PER_DISK``, C_T that of kappa_b; the drive efficiency is
    the one that makes the model's hover power the static model's (the avionics apart)."""
    from scipy.optimize import brentq
    from ..vehicles.files import hover_power
    n = vehicle.n_rotors
    T = vehicle.m * vehicle.g / n
    area = math.pi * radius**2
    ideal = T**1.5 / math.sqrt(2.0 * rho * area)
    ff = ForwardFlight(radius=radius, P0=ideal / figure_of_merit - kappa * ideal, T_ref=T,
                       C_T=vehicle.kappa_b / (rho * math.pi * radius**4),
                       CdA=DRAG_AREA_PER_DISK * n * area, eta=0.5, kappa=kappa, rho=rho,
                       source=source)
    target = hover_power(vehicle)
    frame = Airframe(ff, vehicle.m, n, vehicle.energy.avionics_power, vehicle.g)

    def gap(eta):
        f = dataclasses.replace(frame, ff=dataclasses.replace(ff, eta=eta))
        return float(aero.motion_power((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                       f.mass, f.ff, n, f.g, f.avionics_power)) - target
    return dataclasses.replace(ff, eta=brentq(gap, 1e-3, 1.0))


@dataclass(frozen=True)
class Identification:
    """A flight-log identification: the fit on every log, its cross-validations, the
    steady speeds of the fitted vehicle."""

    files: tuple
    fit: Fit
    validations: tuple  # Validation
    skipped: tuple  # (name, why) of logs left out
    logs: tuple  # the FlightLogs fitted
    payloads: tuple
    folds: int = 5  # the k-fold cross-validation's k asked for (at most one fold per flight)


def identify_flights(paths, frame: Airframe, *, fmt: str | None = None,
                     columns: str | None = None, payload_kg: float | None = None,
                     folds: int = 5, fit_drag: bool = True) -> Identification:
    """Fit ``frame``'s forward-flight parameters (``FIT_NAMES``; the drag area from the
    tilt when the logs have the attitude and ``fit_drag``) to flight logs, then
    cross-validate on whole flights: ``folds`` folds (consecutive flights), and the day
    split when the logs carry dates (the M100 data set)."""
    logs, skipped = [], []
    for p in paths:
        if Path(p).name == "parameters.csv" and fmt in (None, "m100"):
            skipped.append(("parameters.csv", "the data set's flight table, not a log"))
            continue
        log = read_log(p, fmt, columns=columns)
        s = log.airborne
        if log.power is None:
            skipped.append((log.name, "no battery power"))
        elif s.stop - s.start < 10:
            skipped.append((log.name, "no flight (no climb or descent): a ground test?"))
        else:
            logs.append(log)
    if not logs:
        raise InputError("none of the logs has a flight with battery power to fit")
    payloads = [_payload(g, payload_kg) for g in logs]
    if fit_drag and all(g.attitude is not None for g in logs):
        cda = drag_area_from_tilt([dataclasses.replace(g, payload_kg=p)
                                   for g, p in zip(logs, payloads)], frame.mass, frame.ff.rho,
                                  frame.g)
        frame = dataclasses.replace(frame, ff=dataclasses.replace(frame.ff, CdA=cda))
        names = FIT_NAMES
    else:
        names = FIT_NAMES + ("CdA",)
    fit = fit_logs(logs, frame, payloads, names)
    vals = []
    k = min(folds, len(logs))
    if k >= 2:
        groups = [i * k // len(logs) for i in range(len(logs))]
        vals.append(cross_validate(logs, fit.frame, payloads, groups, f"{k}-fold", names))
    dates = [g.meta.get("date") for g in logs]
    if all(dates) and len(set(dates)) > 1:
        vals.append(cross_validate(logs, fit.frame, payloads, dates, "by day", names))
    return Identification(tuple(str(p) for p in paths), fit, tuple(vals), tuple(skipped),
                          tuple(logs), tuple(payloads), folds)


FIT_BOUNDS["CdA"] = (0.0, math.inf)


def plural(n: int, noun: str) -> str:
    """``n`` and ``noun``, its plural with an s unless ``n`` is 1."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def identification_lines(ident: Identification) -> list:
    """The readable report of a flight-log identification."""
    f = ident.fit
    ff = f.frame.ff
    out = [f"data     {plural(len(ident.logs), 'flight')}, {f.samples} airborne samples"
           + ("; left out: " + ", ".join(f"{n} ({w})" for n, w in ident.skipped)
              if ident.skipped else "")]
    vals = dict(kappa=ff.kappa, P0=ff.P0, k=ff.k, eta=ff.eta, CdA=ff.CdA,
                avionics_power=f.frame.avionics_power)
    units = dict(kappa="-", P0="W per rotor", k="-", eta="-", CdA="m^2", avionics_power="W")
    out.append("fit      " + ", ".join(
        f"{n} {vals[n]:.4g}" + (f" +- {f.std[n]:.2g}" if n in f.std else " (from the tilt)"
                                if n == "CdA" else "") + f" [{units[n]}]"
        for n in ("kappa", "P0", "k", "eta", "CdA", "avionics_power")))
    out.append(f"quality  in-sample power rms {f.rms_W:.1f} W"
               + (f"; on a bound: {', '.join(f.at_bound)}" if f.at_bound else ""))
    flights = len(ident.logs)
    if flights < 2:
        out.append(f"cv       none: cross-validation holds out whole flights and needs at least "
                   f"2 ({flights} fitted; --folds {ident.folds} asked, 0 folds used)")
    for v in ident.validations:
        m, n = v.summary(), v.summary("naive")
        asked = (f" (--folds {ident.folds} asked: one fold per flight)"
                 if v.scheme == f"{min(ident.folds, flights)}-fold" and ident.folds > flights
                 else "")
        if not m["n"]:
            out.append(f"cv       {v.scheme}{asked}: no held-out flight has battery power and "
                       "a flight to predict")
            continue
        naive = (f"naive (payload's mean power x duration) {n['median_pct']:.1f} %, "
                 f"{n['p90_pct']:.1f} %, {n['bias_pct']:+.1f} %" if n["n"] else
                 "naive: none (no training flight carries a held-out flight's payload)")
        out.append(f"cv       {v.scheme}{asked} ({plural(m['n'], 'flight')} held out): "
                   f"flight energy median {m['median_pct']:.1f} %, p90 {m['p90_pct']:.1f} %, bias "
                   f"{m['bias_pct']:+.1f} %, max {m['max_pct']:.1f} %; {naive}")
        out.append("cv       power rms by phase: " + ", ".join(
            f"{p} {w:.0f} W" for p, w in v.phase_rms_W.items()))
    return out
