"""Flight logs read into a :class:`FlightLog` (SI units, world frame east-north-up).

The formats (``m100``, ``ulog``, ``columns``), their frames and the data set they come from
are described in :mod:`drake_energy.performance.flightlogs`, which prices and fits them.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.errors import InputError, not_a_file

FORMATS = ("m100", "ulog", "columns")
R_EARTH = 6378137.0  # WGS-84 equatorial radius [m]: the local projection of lon/lat
HALF_WINDOW = 0.6  # [s] of the local-linear derivative of the velocity
PHASES = ("takeoff", "cruise", "landing", "hover")
CRUISE_SPEED = 1.0  # horizontal speed above which a sample is cruise [m/s]
CLIMB_SPEED = 0.5  # vertical speed beyond which a sample is take-off / landing [m/s]
# The airborne window from the motion (FlightLog.airborne): lift-off and touch-down are
# where the speed falls below MOVING_SPEED before the first climb and after the last descent.
MOVING_SPEED = 0.3  # [m/s]
LIFT_SPEED = 0.25  # vertical speed of a lift-off or a touch-down [m/s]
AIRBORNE_HEIGHT = 0.1  # height above the take-off point of an airborne sample (ULog) [m]
M100_COLUMNS = ("time", "battery_voltage", "battery_current", "position_x", "position_y",
                "position_z", "orientation_x", "orientation_y", "orientation_z",
                "orientation_w", "velocity_x", "velocity_y", "velocity_z")
CITATION = ("Rodrigues et al., Data Collected with Package Delivery Quadcopter Drone, "
            "Carnegie Mellon University 2020, doi 10.1184/R1/12683453 (CC BY 4.0)")


@dataclass(frozen=True)
class FlightLog:
    """One flight: motion in a local world frame (east, north, up) and, where measured, the
    battery's power."""

    name: str
    fmt: str
    t: np.ndarray  # time [s] (n), increasing
    pos: np.ndarray  # position [m] (n, 3), local, z up
    v: np.ndarray  # ground velocity [m/s] (n, 3), smoothed
    a: np.ndarray  # acceleration [m/s^2] (n, 3), the velocity's local-linear slope
    power: np.ndarray | None = None  # battery voltage x current [W] (n), None: not logged
    attitude: np.ndarray | None = None  # body -> world rotations (n, 3, 3), None: not logged
    wind: tuple = (0.0, 0.0, 0.0)  # the air's velocity [m/s, world]
    payload_kg: float | None = None  # from the data set's parameters, None: not known
    meta: dict = field(default_factory=dict)  # the data set's row for this flight
    notes: tuple = ()  # what reading it found (gaps, an airborne start, ...)
    height: bool = False  # pos z is the height above the ground (a ULog's local frame)

    @property
    def airborne(self) -> slice:
        """The airborne window from the motion alone: from the lift-off (the last sample
        slower than ``MOVING_SPEED`` before the first climb faster than ``LIFT_SPEED``) to
        the touch-down (the first slow sample after the last such descent).  A log whose
        first vertical motion is a descent starts in the air, one whose last is a climb
        (or that never descends) ends in it; one with no vertical motion never flew.  A
        vehicle carried on the ground after landing
        (slow, horizontal) stays outside; GNSS altitudes, which drift by metres on the
        ground, are not used.  A ULog, whose local frame starts on the ground, is airborne
        where its height exceeds ``AIRBORNE_HEIGHT``."""
        n = len(self.t)
        if self.height:  # the height above the take-off point is known: the samples above
            up = np.flatnonzero(self.pos[:, 2] > AIRBORNE_HEIGHT)
            return slice(int(up[0]), int(up[-1]) + 1) if len(up) else slice(0, 0)
        slow = np.linalg.norm(self.v, axis=1) < MOVING_SPEED
        up = np.flatnonzero(self.v[:, 2] > LIFT_SPEED)
        down = np.flatnonzero(self.v[:, 2] < -LIFT_SPEED)
        if not len(up) and not len(down):
            return slice(0, 0)  # no vertical motion at all: never flew (a ground test)
        if len(up) and (not len(down) or up[0] < down[0]):
            before = np.flatnonzero(slow[:up[0]])
            start = int(before[-1]) if len(before) else 0
        else:
            start = 0
        if len(down) and (not len(up) or down[-1] > up[-1]):
            after = np.flatnonzero(slow[down[-1]:])
            stop = int(down[-1] + after[0]) + 1 if len(after) else n
        else:
            stop = n
        return slice(start, stop)

    @property
    def phase(self) -> np.ndarray:
        """Each sample's phase (``PHASES``) by its velocity."""
        horizontal = np.hypot(self.v[:, 0], self.v[:, 1])
        out = np.full(len(self.t), "hover", dtype=object)
        out[self.v[:, 2] > CLIMB_SPEED] = "takeoff"
        out[self.v[:, 2] < -CLIMB_SPEED] = "landing"
        out[horizontal > CRUISE_SPEED] = "cruise"
        return out


def local_linear(t, y, half_window: float = HALF_WINDOW):
    """Value and slope of ``y`` (n, k) at each time ``t`` (n) [s] by a local-linear least
    squares over +-``half_window`` [s] with Epanechnikov weights (a window of one sample
    has slope 0)."""
    t = np.asarray(t, float)
    y = np.asarray(y, float).reshape(len(t), -1)
    lo = np.searchsorted(t, t - half_window, "left")
    hi = np.searchsorted(t, t + half_window, "right")
    width = int((hi - lo).max())
    idx = lo[:, None] + np.arange(width)[None, :]
    inside = idx < hi[:, None]
    idx = np.minimum(idx, len(t) - 1)
    tau = np.where(inside, t[idx] - t[:, None], 0.0)
    w = np.where(inside, 1.0 - (tau / (half_window * 1.0001)) ** 2, 0.0)
    s0, s1, s2 = w.sum(1), (w * tau).sum(1), (w * tau * tau).sum(1)
    yy = y[idx]  # (n, width, k)
    sy = (w[:, :, None] * yy).sum(1)
    sty = ((w * tau)[:, :, None] * yy).sum(1)
    det = s0 * s2 - s1 * s1
    ok = det > 1e-12 * np.maximum(s0 * s2, 1e-300)
    slope = np.where(ok[:, None], (s0[:, None] * sty - s1[:, None] * sy)
                     / np.where(ok, det, 1.0)[:, None], 0.0)
    value = (sy - slope * s1[:, None]) / s0[:, None]
    return value, slope


def quaternion_matrices(qx, qy, qz, qw) -> np.ndarray:
    """(n, 3, 3) rotations of Hamilton quaternions (normalised first)."""
    q = np.column_stack([qx, qy, qz, qw]).astype(float)
    q /= np.linalg.norm(q, axis=1)[:, None]
    x, y, z, w = q.T
    return np.stack([
        np.column_stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)]),
        np.column_stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)]),
        np.column_stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]),
    ], axis=1)


def lonlat_to_local(lon_deg, lat_deg) -> tuple:
    """East and north [m] about the first fix (equirectangular: exact to mm over a few km)."""
    lon, lat = np.radians(lon_deg), np.radians(lat_deg)
    return R_EARTH * np.cos(lat[0]) * (lon - lon[0]), R_EARTH * (lat - lat[0])


def _checked_time(t, name: str) -> np.ndarray:
    t = np.asarray(t, float)
    if len(t) < 2:
        raise InputError(f"{name}: a flight of {len(t)} row(s); a flight log needs at least "
                         "two")
    back = np.flatnonzero(np.diff(t) <= 0)
    if len(back):
        i = int(back[0])
        raise InputError(f"{name}: time goes backwards (or repeats) at row {i + 2}: "
                         f"{t[i]:g} s then {t[i + 1]:g} s")
    return t


def _read_csv(path: Path) -> dict:
    """A CSV's columns as float arrays (header row first); NaN rows refused."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            head = [h.strip() for h in next(csv.reader(fh), [])]
            text = fh.read()
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text CSV file") from None
    lines = [r for r in text.splitlines() if r.strip()]
    if not head or not lines:
        raise InputError(f"{path}: no data rows (a header and at least one row needed)")
    try:  # numpy's parser first (fast); the row-by-row one names what it cannot read
        data = np.loadtxt(lines, delimiter=",", ndmin=2)
    except ValueError:
        try:
            data = np.array([[float(c) if c.strip() else np.nan for c in r.split(",")]
                             for r in lines], float)
        except ValueError as e:
            raise InputError(f"{path}: a value is not a number ({e})") from None
    if data.ndim != 2 or data.shape[1] != len(head):
        raise InputError(f"{path}: rows of different lengths (the header has {len(head)} "
                         "columns)")
    bad = np.flatnonzero(~np.isfinite(data).all(axis=1))
    if len(bad):
        raise InputError(f"{path}: row {bad[0] + 2} has an empty or NaN value ({len(bad)} "
                         "such rows)")
    return {h: data[:, k] for k, h in enumerate(head)}


def _require(cols: dict, names, path) -> None:
    missing = [n for n in names if n not in cols]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)}")


def read_parameters(path) -> dict:
    """The M100 data set's ``parameters.csv``: flight -> its row (speed [m/s], payload [kg],
    altitude [m], date, route)."""
    out = {}
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            out[int(row["flight"])] = dict(speed=float(row["speed"]),
                                           payload_kg=float(row["payload"]) / 1000.0,
                                           altitude=float(row["altitude"]), date=row["date"],
                                           route=row["route"])
    return out


def _motion(name, fmt, t, pos, v_world, power, attitude, notes, **kw) -> FlightLog:
    """The log's smoothed velocity and acceleration, and the gaps noted."""
    v, a = local_linear(t, v_world)
    gaps = np.diff(t) > 0.5
    if gaps.any():
        notes = notes + (f"{int(gaps.sum())} gap(s) > 0.5 s (longest "
                         f"{float(np.diff(t).max()):.2f} s)",)
    return FlightLog(name=name, fmt=fmt, t=t, pos=pos, v=v, a=a, power=power,
                     attitude=attitude, notes=notes, **kw)


def read_m100(path, parameters: dict | None = None) -> FlightLog:
    """One flight of the CMU M100 data set (module docstring); its payload from
    ``parameters`` or the data set's ``parameters.csv`` beside it."""
    path = Path(path)
    cols = _read_csv(path)
    _require(cols, M100_COLUMNS, path)
    t = _checked_time(cols["time"], str(path))
    east, north = lonlat_to_local(cols["position_x"], cols["position_y"])
    pos = np.column_stack([east, north, cols["position_z"] - cols["position_z"][0]])
    R = quaternion_matrices(*(cols[f"orientation_{c}"] for c in "xyzw"))
    v_body = np.column_stack([cols[f"velocity_{c}"] for c in "xyz"])
    v_world = np.einsum("nij,nj->ni", R, v_body)
    power = cols["battery_voltage"] * cols["battery_current"]
    if parameters is None and (path.parent / "parameters.csv").is_file():
        parameters = read_parameters(path.parent / "parameters.csv")
    meta = (parameters or {}).get(int(path.stem), {}) if path.stem.isdigit() else {}
    return _motion(path.stem, "m100", t, pos, v_world, power, R, (),
                   payload_kg=meta.get("payload_kg"), meta=meta)


# --columns QUANTITY=COLUMN[:UNIT]: the quantities of a generic flight log and their units
COLUMN_UNITS = {"time": {"s": 1.0, "ms": 1e-3, "us": 1e-6},
                "x": {"m": 1.0}, "y": {"m": 1.0}, "z": {"m": 1.0},
                "lon": {"deg": 1.0}, "lat": {"deg": 1.0},
                "vx": {"m/s": 1.0}, "vy": {"m/s": 1.0}, "vz": {"m/s": 1.0},
                "voltage": {"V": 1.0, "mV": 1e-3}, "current": {"A": 1.0, "mA": 1e-3},
                "power": {"W": 1.0}}


def parse_columns(spec: str) -> dict:
    """``--columns`` "time=t:s,x=px,y=py,z=alt,voltage=vbat:V,current=ibat:A" -> quantity ->
    (column, factor to SI).  Positions as x/y [m, east/north] or lon/lat [deg], z [m, up];
    velocities vx/vy/vz [m/s, east/north/up] (else the positions' slope); power directly or
    voltage and current."""
    out = {}
    for item in (spec or "").split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise InputError(f"--columns: '{item}' is not QUANTITY=COLUMN[:UNIT]")
        q, col = (s.strip() for s in item.split("=", 1))
        col, _, unit = col.partition(":")
        if q not in COLUMN_UNITS:
            raise InputError(f"--columns: unknown quantity '{q}'; known: "
                             + ", ".join(COLUMN_UNITS))
        units = COLUMN_UNITS[q]
        unit = unit or next(iter(units))
        if unit not in units:
            raise InputError(f"--columns: {q} in '{unit}' is not known; units: "
                             + ", ".join(units))
        out[q] = (col, units[unit])
    need = [q for q in ("time", "z") if q not in out]
    if not ({"x", "y"} <= set(out) or {"lon", "lat"} <= set(out)):
        need.append("x,y or lon,lat")
    if need:
        raise InputError("--columns needs " + ", ".join(need))
    return out


def read_columns(path, columns: dict) -> FlightLog:
    """A generic CSV flight log through ``columns`` (:func:`parse_columns`)."""
    path = Path(path)
    cols = _read_csv(path)
    _require(cols, [c for c, _ in columns.values()], path)

    def get(q):
        c, f = columns[q]
        return cols[c] * f

    t = _checked_time(get("time"), str(path))
    if "lon" in columns:
        east, north = lonlat_to_local(get("lon"), get("lat"))
    else:
        east, north = get("x"), get("y")
    pos = np.column_stack([east, north, get("z")])
    if {"vx", "vy", "vz"} <= set(columns):
        v_world = np.column_stack([get("vx"), get("vy"), get("vz")])
    else:
        v_world = local_linear(t, pos)[1]
    power = get("power") if "power" in columns else (
        get("voltage") * get("current") if {"voltage", "current"} <= set(columns) else None)
    return _motion(path.stem, "columns", t, pos, v_world, power, None, ())


def read_ulog(path) -> FlightLog:
    """A PX4 ULog (``pyulog``): positions and velocities of ``vehicle_local_position`` (NED
    -> ENU), the attitude of ``vehicle_attitude``, the power of ``battery_status`` (refused
    when its current is not measured, as in simulation), interpolated to the positions'
    times."""
    path = Path(path)
    try:
        from pyulog import ULog
    except ImportError:
        raise InputError("reading a ULog needs pyulog (pip install pyulog)") from None
    errors = (OSError, ValueError, IndexError, TypeError, EOFError)  # pyulog's on bad files
    try:
        from pyulog.core import ULogException
        errors += (ULogException,)
    except ImportError:  # older pyulog: no exception class of its own
        pass
    try:
        log = ULog(str(path), ["vehicle_local_position", "battery_status",
                               "vehicle_attitude", "wind", "wind_estimate"])
    except errors as e:
        raise InputError(f"{path}: not a readable ULog ({e})") from None
    topics = {d.name: d.data for d in log.data_list if d.multi_id == 0}
    if "vehicle_local_position" not in topics:
        raise InputError(f"{path}: no vehicle_local_position topic (no motion logged)")
    lp = topics["vehicle_local_position"]
    t = _checked_time(lp["timestamp"] * 1e-6, str(path))
    pos = np.column_stack([lp["y"], lp["x"], -lp["z"]])  # NED -> ENU
    v_world = np.column_stack([lp["vy"], lp["vx"], -lp["vz"]])
    if not np.isfinite(pos).all() or not np.isfinite(v_world).all():
        raise InputError(f"{path}: vehicle_local_position has NaN rows (no position fix)")
    packs = [d.data for d in log.data_list if d.name == "battery_status"]
    if not packs:
        raise InputError(f"{path}: no battery_status topic: no power to compare or fit")
    power, measured = np.zeros(len(t)), 0
    for bs in packs:  # every pack instance: their powers add
        current = np.asarray(bs["current_a"], float)
        good = np.isfinite(current) & (current >= 0.0)  # PX4 logs -1 when not measured
        if good.sum() < 2 or current[good].max() <= 0.05:
            continue
        tb = bs["timestamp"] * 1e-6
        power += np.interp(t, tb[good], (bs["voltage_v"] * current)[good])
        measured += 1
    if not measured:
        raise InputError(f"{path}: battery_status has no measured current (a simulated "
                         "(SITL) log?): no power to compare or fit")
    R = None
    if "vehicle_attitude" in topics:
        at = topics["vehicle_attitude"]
        ta = at["timestamp"] * 1e-6
        q = [np.interp(t, ta, at[f"q[{k}]"]) for k in range(4)]  # w x y z, body FRD -> NED
        R_ned = quaternion_matrices(q[1], q[2], q[3], q[0])
        ned_enu = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]], float)
        frd_flu = np.diag([1.0, -1.0, -1.0])
        R = ned_enu @ R_ned @ frd_flu
    notes = (f"battery_status ({measured} pack(s)) interpolated to the {len(t)} position "
             "samples",)
    wind = (0.0, 0.0, 0.0)
    for name in ("wind", "wind_estimate"):
        if name in topics and "windspeed_north" in topics[name]:
            w = topics[name]
            wind = (float(np.median(w["windspeed_east"])),
                    float(np.median(w["windspeed_north"])), 0.0)
            notes += (f"wind from {name}: median ({wind[0]:.1f}, {wind[1]:.1f}) m/s",)
    return _motion(path.stem, "ulog", t, pos, v_world, power, R, notes, wind=wind,
                   height=True)


def read_log(path, fmt: str | None = None, *, columns: str | None = None,
             parameters: dict | None = None) -> FlightLog:
    """One flight log in ``fmt`` (``FORMATS``; None: from the file: .ulg is a ULog, a CSV
    with the M100 columns is one)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"flight log {path} {not_a_file(path)}")
    if fmt is None:
        if path.suffix.lower() == ".ulg":
            fmt = "ulog"
        elif columns:
            fmt = "columns"
        else:
            fmt = "m100"
    if fmt not in FORMATS:
        raise InputError(f"--format '{fmt}' is not a flight-log format; known: "
                         + ", ".join(FORMATS))
    if fmt == "ulog":
        return read_ulog(path)
    if fmt == "columns":
        if not columns:
            raise InputError("--format columns needs --columns QUANTITY=COLUMN[:UNIT],...")
        return read_columns(path, parse_columns(columns))
    return read_m100(path, parameters)
