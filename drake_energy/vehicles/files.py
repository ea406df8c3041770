"""Vehicle files (TOML) and the presets, which are such files shipped in ``vehicles/``.

A file gives a vehicle in one of the two forms the papers use: ``form = "physical"``
(motor, propeller and airframe, morbidi2016 Table I; the energy coefficients are derived)
or ``form = "coefficients"`` (the energy coefficients given, ganchaudhuri Table I).  The
presets' files are the documented examples: each field has its unit and source in a
comment.  Any unknown key, missing key or invalid value is refused with one line that
names the file and the key.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from importlib import resources
from pathlib import Path

from ..core.errors import InputError, read_document
from .params import (POWER_MODELS, Airframe, Battery, EnergyCoefficients, ForwardFlight,
                     MotorParams, PlanarVehicle, PropellerParams, Reference, Vehicle,
                     load_inertia, vehicle_from_physical)

PRESET_DIR = resources.files("drake_energy") / "vehicles"
PRESETS = ("phantom2", "q1", "q2", "planar-morbidi2021", "crazyflie21", "m100")
FORMS = ("physical", "coefficients")
# every number of a vehicle file is 0 or of a magnitude in this range (the smallest, an
# energy coefficient c5 ~ 1e-12; the largest, a capacity ~ 1e5 A s): beyond it the derived
# figures (w_max^4, 1/K_T^2) overflow or divide by zero
MAGNITUDES = (1e-30, 1e12)
# the states a [state_bounds] table may name, per model: the models' STATE_NAMES, written
# here so that reading a vehicle file loads no model (the models load pydrake); a test
# keeps them the same
STATE_NAMES = {
    "quadrotor3d": tuple("x vx y vy z vz phi phi_dot theta theta_dot psi psi_dot "
                         "w1 w2 w3 w4".split()),
    "planar": ("x", "vx", "z", "vz", "theta", "theta_dot", "w_r", "w_l"),
}


class _Table:
    """One TOML table being read: typed, range-checked values; leftover keys refused."""

    def __init__(self, data, name: str, file: str):
        if not isinstance(data, dict):
            raise InputError(f"{file}: [{name}] must be a table")
        self.data, self.name, self.file, self.used = data, name, file, set()
        self.asked = set()  # every key read or looked for: the known keys, for the hints

    def _where(self, key):
        return f"{self.file}: [{self.name}] {key}" if self.name else f"{self.file}: {key}"

    def has(self, key) -> bool:
        self.asked.add(key)
        return key in self.data

    def raw(self, key, default=dataclasses.MISSING):
        self.asked.add(key)
        if key not in self.data:
            if default is dataclasses.MISSING:
                raise InputError(f"{self._where(key)} is missing"
                                 + _hint(key, set(self.data) - self.used, "is '{}' it, renamed?"))
            return default
        self.used.add(key)
        return self.data[key]

    def number(self, key, unit: str, *, low: float = 0.0, strict: bool = True,
               default=dataclasses.MISSING) -> float:
        """A finite number > low (>= low when not ``strict``) [unit]."""
        v = self.raw(key, default)
        if v is default and key not in self.data:
            return v
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if not ok or (v <= low if strict else v < low):
            cmp = ">" if strict else ">="
            raise InputError(f"{self._where(key)} must be a finite number {cmp} {low:g} "
                             f"[{unit}], got {v!r}")
        if not (v == 0 or MAGNITUDES[0] <= abs(v) <= MAGNITUDES[1]):
            raise InputError(f"{self._where(key)} = {v!r} [{unit}] is no physical magnitude "
                             f"of these vehicles (0, or {MAGNITUDES[0]:g} to {MAGNITUDES[1]:g})")
        return float(v)

    def integer(self, key, unit: str) -> int:
        v = self.raw(key)
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise InputError(f"{self._where(key)} must be a positive integer [{unit}], got {v!r}")
        return v

    def text(self, key, default=dataclasses.MISSING) -> str:
        v = self.raw(key, default)
        if not isinstance(v, str):
            raise InputError(f"{self._where(key)} must be a string, got {v!r}")
        return v

    def vector(self, key, n: int, unit: str, default=None) -> tuple:
        v = self.raw(key, default)
        if v is default and key not in self.data:
            return v
        if not (isinstance(v, list) and len(v) == n
                and all(isinstance(c, (int, float)) and not isinstance(c, bool)
                        and math.isfinite(c) for c in v)):
            raise InputError(f"{self._where(key)} must be a list of {n} finite numbers "
                             f"[{unit}], got {v!r}")
        return tuple(float(c) for c in v)

    def table(self, key, optional: bool = False):
        if optional and key not in self.data:
            return None
        return _Table(self.raw(key), key, self.file)

    def done(self):
        extra = sorted(set(self.data) - self.used)
        if extra:
            where = f"[{self.name}]" if self.name else "the top level"
            raise InputError(f"{self.file}: unknown key '{extra[0]}' in {where}"
                             + _hint(extra[0], self.asked - set(self.data), "did you mean '{}'?"))


def _hint(key: str, candidates: set, words: str) -> str:
    """"; " + ``words`` about the candidate most like ``key`` (difflib), or "" if none is."""
    import difflib
    close = difflib.get_close_matches(key, sorted(candidates), n=1, cutoff=0.6)
    if not close:  # case alone (k_v for K_V) is below difflib's cutoff
        close = [c for c in sorted(candidates) if c.lower() == key.lower()][:1]
    return "; " + words.format(close[0]) if close else ""


def _motor(t: _Table) -> MotorParams:
    m = MotorParams(K_V=t.number("K_V", "rpm/V"), T_f=t.number("T_f", "N m", strict=False),
                    D_f=t.number("D_f", "N m s/rad", strict=False), R=t.number("R", "Ohm"),
                    m_rot=t.number("m_rot", "kg"), r_rot=t.number("r_rot", "m"),
                    inertia_shape=t.number("inertia_shape", "-", default=1.0))
    t.done()
    return m


def _airframe_3d(t: _Table) -> Airframe:
    a = Airframe(m=t.number("m", "kg"), ell=t.number("ell", "m"),
                 I_x=t.number("I_x", "kg m^2"), I_y=t.number("I_y", "kg m^2"),
                 I_z=t.number("I_z", "kg m^2"))
    t.done()
    return a


def _limits(t: _Table) -> dict:
    out = dict(w_max=t.number("w_max", "rad/s"))
    accel = t.number("max_rotor_accel", "rad/s^2", default=None)
    if accel is not None:
        out["max_rotor_accel"] = accel
    return out


def _state_bounds(t: _Table | None, state_names: tuple) -> tuple:
    if t is None:
        return ()
    out = []
    for key in list(t.data):
        if key not in state_names:
            raise InputError(f"{t.file}: [state_bounds] unknown state '{key}'; states: "
                             + ", ".join(state_names))
        lo, hi = t.vector(key, 2, "SI")
        if not lo < hi:
            raise InputError(f"{t.file}: [state_bounds] {key} needs lower < upper, got "
                             f"[{lo:g}, {hi:g}]")
        out.append((key, lo, hi))
    t.done()
    return tuple(out)


def _rotor(t: _Table) -> dict:
    """[rotor] of the coefficient form: thrust and drag-torque factors, rotor inertia."""
    rotor = dict(kappa_b=t.number("kappa_b", "N s^2/rad^2"),
                 kappa_tau=t.number("kappa_tau", "N m s^2/rad^2"), J=t.number("J", "kg m^2"))
    t.done()
    return rotor


def _energy(t: _Table) -> EnergyCoefficients:
    # c6, c8, c9 (linear in the acceleration) may be omitted: 0, exact for hover-to-hover
    # flights (morbidi2016 Remark 2); ganchaudhuri Table I gives only c1..c5 and c7.
    units = ["W", "W/(rad/s)", "W/(rad/s)^2", "W/(rad/s)^3", "W/(rad/s)^4", "W/(rad/s^2)",
             "W/(rad/s^2)^2", "W/((rad/s)(rad/s^2))", "W/((rad/s)^2(rad/s^2))"]
    c = {}
    for i, unit in enumerate(units, start=1):
        optional = i in (6, 8, 9)
        v = t.raw(f"c{i}", 0.0 if optional else dataclasses.MISSING)
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
            raise InputError(f"{t.file}: [energy] c{i} must be a finite number [{unit}], "
                             f"got {v!r}")
        c[f"c{i}"] = float(v)
    if not (c["c1"] >= 0 and c["c5"] >= 0 and c["c7"] > 0):
        raise InputError(f"{t.file}: [energy] needs c1 >= 0, c5 >= 0 and c7 > 0 (the power "
                         "at rest, the aerodynamic and the acceleration terms)")
    t.done()
    return EnergyCoefficients(**c)


def _battery(t: _Table) -> Battery:
    """[battery]: the KiBaM (capacity, voltage, gamma, k_F) and the optional equivalent
    circuit (cells, R_internal, R1, C1, soc0); omitted circuit keys keep the KiBaM alone."""
    kw = dict(C=t.number("capacity_As", "A s"), voltage=t.number("voltage", "V"),
              gamma=t.number("gamma", "-", default=0.85),
              k_F=t.number("k_F", "1/s", default=4.5e-5),
              R_internal=t.number("R_internal", "Ohm", strict=False, default=0.0),
              R1=t.number("R1", "Ohm", strict=False, default=0.0),
              C1=t.number("C1", "F", strict=False, default=0.0),
              soc0=t.number("soc0", "- (fraction of full)", default=1.0))
    if t.has("cells"):
        kw["cells"] = t.integer("cells", "-")
    if kw["soc0"] > 1.0:
        raise InputError(f"{t.file}: [battery] soc0 is a fraction of the full charge, in "
                         f"(0, 1], got {kw['soc0']!r}")
    if (kw["R1"] > 0) != (kw["C1"] > 0):
        raise InputError(f"{t.file}: [battery] the RC pair needs both R1 > 0 [Ohm] and "
                         "C1 > 0 [F], or neither")
    t.done()
    return Battery(**kw)


FORWARD_FLIGHT_KEYS = (  # [forward_flight]: key, unit, strictly positive, default
    ("radius", "m", True, dataclasses.MISSING), ("P0", "W", False, dataclasses.MISSING),
    ("T_ref", "N", True, None), ("C_T", "-", True, None), ("CdA", "m^2", False,
                                                           dataclasses.MISSING),
    ("eta", "-", True, dataclasses.MISSING), ("kappa", "-", True, 1.15),
    ("k", "-", False, 4.65), ("c_vrs", "-", False, 0.18), ("rho", "kg/m^3", True, 1.225))


def _forward_flight(t: _Table, m: float, kappa_b: float, n_rotors: int, g: float):
    """[forward_flight]: the forward-flight model's parameters (``ForwardFlight``); T_ref
    defaults to the file's hover thrust per rotor m g / n, C_T to the one of its thrust
    factor, kappa_b / (rho pi R^4)."""
    kw = {key: t.number(key, unit, strict=strict, default=default)
          for key, unit, strict, default in FORWARD_FLIGHT_KEYS}
    kw["source"] = t.text("source", "")
    if kw["eta"] > 1.0:
        raise InputError(f"{t.file}: [forward_flight] eta is an efficiency, in (0, 1], got "
                         f"{kw['eta']!r}")
    if kw["T_ref"] is None:
        kw["T_ref"] = m * g / n_rotors
    if kw["C_T"] is None:
        kw["C_T"] = kappa_b / (kw["rho"] * math.pi * kw["radius"] ** 4)
    t.done()
    return ForwardFlight(**kw)


def forward_flight_toml(ff: ForwardFlight, comments: dict | None = None) -> list:
    """The lines of a ``[forward_flight]`` table for ``ff`` (the reader's keys), each with
    its unit and, from ``comments`` (key -> text), its source."""
    comments = comments or {}
    lines = ["[forward_flight]            # the forward-flight power model (models/aero.py)"]
    for key, unit, _, _ in FORWARD_FLIGHT_KEYS:
        note = comments.get(key, "")
        value = f"{key} = {float(f'{float(getattr(ff, key)):.6g}')!r}"
        lines.append(f"{value:<27} # [{unit}]" + (f" {note}" if note else ""))
    if ff.source:
        lines.append(f"source = {json.dumps(ff.source)}")
    return lines


def _quadrotor3d(top: _Table, name: str, source: str, form: str) -> Vehicle:
    a = top.table("airframe")
    radius = a.number("radius", "m", default=None)
    # the avionics' constant draw [W]; 0 (the papers' vehicles: motors only) by default
    avionics = a.number("avionics_power", "W", strict=False, default=0.0)
    airframe = _airframe_3d(a)
    lim = top.table("limits")
    limits = _limits(lim)
    limits["hover_rpm_step"] = lim.number("hover_rpm_step", "rpm", strict=False, default=0.0)
    lim.done()
    air = top.table("air", optional=True)
    bounds = _state_bounds(top.table("state_bounds", optional=True), STATE_NAMES["quadrotor3d"])
    extra = dict(state_bounds=bounds, source=source, radius=radius, **limits)
    if air is not None:
        extra["drag"] = air.vector("drag", 3, "1/s", default=(0.0, 0.0, 0.0))
        extra["wind"] = air.vector("wind", 3, "m/s", default=(0.0, 0.0, 0.0))
        extra["reference_drag"] = air.vector("reference_drag", 3, "1/s",
                                             default=(0.0, 0.0, 0.0))
        if min(extra["drag"] + extra["reference_drag"]) < 0:
            raise InputError(f"{top.file}: [air] drag coefficients must be >= 0 [1/s]")
        air.done()
    pack = top.table("battery", optional=True)
    if pack is not None:
        extra["battery"] = _battery(pack)
    ref = top.table("reference", optional=True)
    if ref is not None:
        extra["reference"] = Reference(flight_time_min=ref.number("flight_time_min", "min"),
                                       source=ref.text("source"))
        ref.done()
    power_model = top.text("power_model", "static")
    if power_model not in POWER_MODELS:
        raise InputError(f"{top.file}: power_model '{power_model}' must be one of "
                         + ", ".join(POWER_MODELS))
    ff_table = top.table("forward_flight", optional=True)
    if power_model == "forward-flight" and ff_table is None:
        raise InputError(f"{top.file}: power_model \"forward-flight\" needs a "
                         "[forward_flight] table (see vehicles/m100.toml)")
    v = _quadrotor3d_body(top, name, form, airframe, avionics, extra)
    if ff_table is not None:
        ff = _forward_flight(ff_table, v.m, v.kappa_b, v.n_rotors, v.g)
        v = dataclasses.replace(v, forward_flight=ff, power_model=power_model)
    return v


def _quadrotor3d_body(top: _Table, name: str, form: str, airframe, avionics, extra):
    """The 3D vehicle's propulsion (physical or coefficient form)."""
    if form == "physical":
        motor = _motor(top.table("motor"))
        p = top.table("propeller")
        prop = PropellerParams(n_B=p.integer("n_B", "-"), m_B=p.number("m_B", "kg"),
                               r=p.number("r", "m"), eps=p.number("eps", "m", strict=False),
                               C_T=p.number("C_T", "-"), rho=p.number("rho", "kg/m^3",
                                                                      default=1.225))
        p.done()
        if not prop.eps < prop.r:
            raise InputError(f"{top.file}: [propeller] eps must be smaller than r")
        v = vehicle_from_physical(name, motor, prop, airframe, **extra)
        return dataclasses.replace(v, energy=dataclasses.replace(v.energy,
                                                                 avionics_power=avionics))
    rotor = _rotor(top.table("rotor"))
    energy = dataclasses.replace(_energy(top.table("energy")), avionics_power=avionics)
    return Vehicle(name=name, airframe=airframe, energy=energy, **rotor, **extra)


def _planar(top: _Table, name: str, source: str, form: str) -> PlanarVehicle:
    a = top.table("airframe")
    body = dict(m=a.number("m", "kg"), I=a.number("I", "kg m^2"), d=a.number("d", "m"),
                beta_x=a.number("beta_x", "1/s", strict=False),
                beta_z=a.number("beta_z", "1/s", strict=False),
                radius=a.number("radius", "m", default=None))
    a.done()
    lim = top.table("limits")
    limits = _limits(lim)
    lim.done()
    bounds = _state_bounds(top.table("state_bounds", optional=True), STATE_NAMES["planar"])
    common = dict(name=name, source=source, state_bounds=bounds, **body, **limits)
    if form == "physical":
        motor = _motor(top.table("motor"))
        p = top.table("propeller")
        n_B, m_B = p.integer("n_B", "-"), p.number("m_B", "kg")
        r, eps = p.number("r", "m"), p.number("eps", "m", strict=False)
        kb, kt = p.number("kappa_b", "N s^2/rad^2"), p.number("kappa_tau", "N m s^2/rad^2")
        p.done()
        J = motor.J_m + load_inertia(n_B, m_B, r, eps)
        return PlanarVehicle(kappa_b=kb, kappa_tau=kt, J=J, motor=motor,
                             energy=EnergyCoefficients.from_motor(motor, kt, J), **common)
    rotor = _rotor(top.table("rotor"))
    return PlanarVehicle(energy=_energy(top.table("energy")), **rotor, **common)


# model name -> reader of its file; a new model registers its reader here.
READERS = {"quadrotor3d": _quadrotor3d, "planar": _planar}


def load_vehicle(path) -> Vehicle | PlanarVehicle:
    """Read a vehicle TOML file (see ``vehicles/phantom2.toml`` for the format)."""
    p = Path(path)
    doc = read_document(p, "vehicle", tomllib.loads, (tomllib.TOMLDecodeError,), "TOML")
    return vehicle_from_dict(doc, file=str(p), default_name=p.stem)


def vehicle_from_dict(doc: dict, *, file: str = "<vehicle>", default_name: str = "custom"):
    """A vehicle from the parsed contents of a vehicle file."""
    top = _Table(doc, "", file)
    name = top.text("name", default_name)
    source = top.text("source", "")
    model = top.text("model")
    form = top.text("form")
    if model not in READERS:
        raise InputError(f"{file}: model '{model}' is not known; known: "
                         + ", ".join(sorted(READERS)))
    if form not in FORMS:
        raise InputError(f"{file}: form '{form}' must be one of " + ", ".join(FORMS))
    try:
        vehicle = READERS[model](top, name, source, form)
        figures = dataclasses.astuple(vehicle.energy) + (vehicle.hover_speed_exact, vehicle.m,
                                                          hover_power(vehicle))
        describe_vehicle(vehicle)  # every figure `drake-energy vehicles` shows
    except ArithmeticError as e:  # finite values whose derived figures are not (1e300, 1e-300)
        raise InputError(f"{file}: its numbers give no finite vehicle ({e}): check their "
                         "magnitudes and units") from None
    if not all(isinstance(f, float) and math.isfinite(f) for f in map(float, figures)):
        raise InputError(f"{file}: its numbers give no finite vehicle (an energy coefficient, "
                         "the hover speed or power is not finite): check their magnitudes and "
                         "units")
    top.done()
    return vehicle


def preset_path(name: str):
    return PRESET_DIR / f"{name}.toml"


# The shipped vehicle files that put a preset on a bigger pack, all else the preset's, by
# the preset's name (paths from a checkout's root, where the docs' commands run).
MORE_CELLS_EXAMPLES = {"phantom2": "docs/examples/phantom2-4s.toml"}


def more_cells_hint(name: str, cells: int) -> str:
    """How to get a pack of ``cells`` cells for vehicle ``name`` (``endurance.
    check_pack_hovers``' refusal): the shipped example when it is a preset that has one with
    enough cells (read from the file: an installed package has no docs/), else its file
    with ``cells`` set."""
    example = MORE_CELLS_EXAMPLES.get(name)
    if example is not None:
        try:
            has = load_vehicle(Path(__file__).resolve().parents[2] / example).battery.cells
        except (OSError, InputError, AttributeError):
            has = 0
        if has >= cells:
            return f"--vehicle {example} (from the checkout's root) is the preset on {has} cells"
    return f"copy the vehicle file and set [battery] cells = {cells}"


def phantom2(m: float = 1.3) -> Vehicle:
    """DJI Phantom 2 (``vehicles/phantom2.toml``, morbidi2016 Table I), mass m [kg].

    The paper quotes hover speeds rounded to 10 rpm (912.109 rad/s = 8710 rpm at 1.3 kg,
    800.059 rad/s = 7640 rpm at 1.0 kg) while the exact equilibrium of eq. (9) is
    912.168 rad/s at 1.3 kg; the file keeps the paper's rounding (``hover_rpm_step = 10``)
    so that the boundary states are the paper's (a thrust deficit of 0.013 % of the weight,
    which the optimizer absorbs).
    """
    v = load_vehicle(preset_path("phantom2"))
    return v.with_mass(m) if m != 1.3 else v


def q1(horizontal_speed: float = 10.0) -> Vehicle:
    """Quadrotor Q1 (``vehicles/q1.toml``, ganchaudhuri Table I), horizontal speed bound
    [m/s]: Table II's 10 m/s by default (Table I says 15 m/s)."""
    v = load_vehicle(preset_path("q1"))
    if horizontal_speed != 10.0:
        bounds = tuple((n, -horizontal_speed, horizontal_speed) if n in ("vx", "vy")
                       else (n, lo, hi) for n, lo, hi in v.state_bounds)
        v = dataclasses.replace(v, state_bounds=bounds)
    return v


def q2() -> Vehicle:
    """Quadrotor Q2 (``vehicles/q2.toml``, ganchaudhuri Table I and Table II bounds)."""
    return load_vehicle(preset_path("q2"))


def planar_morbidi2021() -> PlanarVehicle:
    """The planar quadrotor of morbidi2021 (``vehicles/planar-morbidi2021.toml``, Table I;
    hover 357.89 rad/s, Sect. VI)."""
    return load_vehicle(preset_path("planar-morbidi2021"))


def get_vehicle(name: str, *, mass: float | None = None):
    """A preset by name, or a vehicle file by path; optionally with another mass [kg]."""
    key = str(name).strip()
    if key.lower() in PRESETS:
        v = load_vehicle(preset_path(key.lower()))
    elif key.endswith(".toml") or (key and Path(key).exists()):
        v = load_vehicle(key)  # (a folder: "is a folder, not a file")
    else:
        raise InputError(f"unknown vehicle '{name}'; presets: {', '.join(PRESETS)} "
                         "(or give the path of a vehicle .toml file)")
    return v.with_mass(mass) if mass is not None else v


def hover_power(vehicle) -> float:
    """Electrical power [W] of all rotors at the exact hover speed, and the avionics'."""
    c = vehicle.energy
    w = vehicle.hover_speed_exact
    return (vehicle.n_rotors * (c.c1 + c.c2 * w + c.c3 * w**2 + c.c4 * w**3 + c.c5 * w**4)
            + c.avionics_power)


def describe_vehicle(vehicle) -> list:
    """(label, value) rows of a vehicle's derived figures, for ``drake-energy vehicles``."""
    rpm = 30.0 / math.pi
    w = vehicle.hover_speed_exact
    rows = [("name", vehicle.name), ("model", vehicle.model_name),
            ("source", vehicle.source or "-"), ("mass [kg]", f"{vehicle.m:g}"),
            ("hover speed [rad/s]", f"{w:.3f} ({w * rpm:.0f} rpm)" + (
                f"; boundary states {vehicle.hover_speed:.3f} (rounded)"
                if abs(vehicle.hover_speed - w) > 1e-9 else "")),
            ("hover power [W]", f"{hover_power(vehicle):.2f}"),
            ("max rotor speed [rad/s]", f"{vehicle.w_max:g} ({vehicle.w_max * rpm:.0f} rpm)"),
            ("max rotor accel [rad/s^2]", f"{vehicle.max_rotor_accel or '-'}"),
            ("thrust/weight at w_max [-]", f"{(vehicle.w_max / w) ** 2:.2f}"),
            ("kappa_b [N s^2/rad^2]", f"{vehicle.kappa_b:.5g}"),
            ("kappa_tau [N m s^2/rad^2]", f"{vehicle.kappa_tau:.5g}"),
            ("rotor inertia J [kg m^2]", f"{vehicle.J:.5g}")]
    pack = getattr(vehicle, "battery", None)
    rows.append(("battery", f"{pack.energy_J:.0f} J in all ({pack.voltage:g} V x {pack.C:g} "
                 f"A s, {100 * pack.gamma:g} % of it available at once; "
                 f"{pack.energy_J / hover_power(vehicle) / 60:.1f} min of hover at the model's "
                 f"{hover_power(vehicle):.0f} W)" if pack else
                 "none given (its source has none; a [battery] section with capacity_As, "
                 "voltage, gamma, k_F as in phantom2.toml makes flights checked against it)"))
    rows += hover_time_rows(vehicle)
    letter = vehicle.coefficient_letter
    rows += [(f"{letter}{i} [{unit}]", f"{v:.6g}") for i, (v, unit) in enumerate(
        zip(vehicle.energy.as_tuple(), ["W", "W s", "W s^2", "W s^3", "W s^4", "W s^2",
                                        "W s^4", "W s^3", "W s^4"]), start=1)]
    for n, lo, hi in vehicle.state_bounds:
        rows.append((f"bound {n}", f"[{lo:g}, {hi:g}]"))
    return rows


def hover_time_s(vehicle) -> float | None:
    """The simple hover time [s]: the pack's nominal energy (voltage x capacity) over the
    hover power, no KiBaM, no voltage sag; None without a pack."""
    pack = getattr(vehicle, "battery", None)
    return pack.energy_J / hover_power(vehicle) if pack else None


def hover_time_rows(vehicle) -> list:
    """(label, value) rows: the hover time, the maker's figure, and a flag where the two
    differ by more than a factor of two."""
    t = hover_time_s(vehicle)
    P = hover_power(vehicle)
    if t is None:
        return [("hover time [min]", "- (no battery given)")]
    pack = vehicle.battery
    rows = [("hover time [min]", f"{t / 60:.1f} (pack {pack.energy_J:.0f} J / hover power "
             f"{P:.1f} W; nominal energy, no KiBaM, no voltage sag)")]
    ref = getattr(vehicle, "reference", None)
    if ref is not None:
        rows.append(("maker's figure [min]", f"{ref.flight_time_min:g} ({ref.source})"))
        ratio = t / 60 / ref.flight_time_min
        if not 0.5 <= ratio <= 2.0:
            implied = pack.energy_J / (60 * ref.flight_time_min)
            source = vehicle.source or "its source"
            rows.append(("flag", f"the model hovers {t / 60:.1f} min, the maker quotes "
                         f"{ref.flight_time_min:g} min: its coefficients ({source}) give "
                         f"{P:.0f} W in hover, where the maker's figure implies about "
                         f"{implied:.0f} W ({P / implied:.1f}x); kept, as they reproduce "
                         "the source"))
    return rows
