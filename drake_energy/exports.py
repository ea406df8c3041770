"""A result's flight written out for other tools: dense CSV / NPZ, offboard setpoints, and a
QGC WPL 110 waypoint mission.  Every sample comes from the result's own interpolants
(:meth:`Result.state_trajectory`, :meth:`Result.input_trajectory`), never from straight
lines between knots."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .errors import InputError
from .results import Result

EARTH_RADIUS_M = 6378137.0  # WGS84 equatorial radius [m]; local flat-earth offsets
# Every state and input takes its unit from the result's model (``Model.state_units``,
# ``Model.input_units``); these are the columns an export adds itself.
DENSE_UNITS = {"t": "s", "energy_J": "J", "power_W": "W"}
SETPOINT_UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s",
                  "vz": "m/s", "ax": "m/s^2", "ay": "m/s^2", "az": "m/s^2", "yaw": "rad"}


def units(result: Result) -> dict:
    """Name -> SI unit of every column of a dense export of ``result``: its model's states
    and inputs (an OCP-II result's thrust and torques from that formulation), time, energy
    and power."""
    from .models import find_model
    table = {}
    model = find_model(result)
    if model is not None:
        table.update(model.units)
    if result.problem.get("inputs") == "thrust-torque":
        from .thrust_torque import INPUT_NAMES, INPUT_UNITS
        table.update(zip(INPUT_NAMES, INPUT_UNITS))
    table.update(DENSE_UNITS)
    return table


def _units(result: Result, names) -> list:
    """The unit of each name ("-" where neither the model nor the export knows one)."""
    table = units(result)
    return [table.get(n, "-") for n in names]


def sample_times(result: Result, rate: float) -> np.ndarray:
    """0, 1/rate, ... up to and including the end time [s]."""
    if not (rate > 0 and math.isfinite(rate)):
        raise InputError(f"--rate must be a positive number of Hz, got {rate}")
    n = int(math.floor(result.tf_s * rate + 1e-9))
    t = result.t[0] + np.arange(n + 1) / rate
    if result.t[-1] - t[-1] > 1e-9:
        t = np.append(t, result.t[-1])
    return t


def dense(result: Result, rate: float) -> dict:
    """Name -> samples at ``rate`` [Hz]: t, every state and input, and the electrical power
    power_W = dE/dt of the energy interpolant (the motors' e*i of the dynamics at the knots
    of a collocation result)."""
    t = sample_times(result, rate)
    x, u = result.sample(t)
    out = {"t": t}
    out.update({n: x[:, i] for i, n in enumerate(result.state_names)})
    out.update({n: u[:, i] for i, n in enumerate(result.input_names)})
    power = result.power(t)
    if power is not None:
        out["power_W"] = power
    return out


def setpoints(result: Result, rate: float) -> dict:
    """What an offboard position controller consumes: t [s], position [m], velocity [m/s],
    acceleration [m/s^2] and yaw [rad] in the world frame (a planar flight in the xz-plane:
    y = 0, yaw = 0)."""
    t = sample_times(result, rate)
    X = result.state_trajectory()
    x, xd = X.vector_values(t), X.derivative(1).vector_values(t)
    names = result.state_names
    out = {"t": t}
    zero = np.zeros_like(t)
    for axis in ("x", "y", "z"):
        if axis in names:
            out[axis] = x[names.index(axis)]
            out["v" + axis] = x[names.index("v" + axis)]
            out["a" + axis] = xd[names.index("v" + axis)]
        else:
            out[axis], out["v" + axis], out["a" + axis] = zero, zero, zero
    out["yaw"] = x[names.index("psi")] if "psi" in names else zero
    order = ["t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "yaw"]
    return {k: out[k] for k in order}


def write_table(columns: dict, path, header: str, units: list) -> None:
    """CSV: the column names, then two ``#`` lines (the ``units`` of each column and
    ``header``), then the rows.  Reads with ``numpy.genfromtxt(path, delimiter=",",
    names=True)`` and ``pandas.read_csv(path, comment="#")``."""
    names = list(columns)
    units = ", ".join(f"{n} [{u}]" for n, u in zip(names, units))
    data = np.column_stack([columns[n] for n in names])
    np.savetxt(path, data, delimiter=",", comments="", fmt="%.10g",
               header=",".join(names) + f"\n# units: {units}\n# {header}")


def local_to_global(x: float, y: float, home: tuple) -> tuple:
    """Latitude, longitude [deg] of a point x east, y north [m] of ``home`` (lat, lon
    [deg], alt [m]) on a sphere of the WGS84 equatorial radius (flat earth locally:
    errors ~ (d / R)^2, below 1 mm for a 1 km flight)."""
    lat0 = math.radians(home[0])
    lat = home[0] + math.degrees(y / EARTH_RADIUS_M)
    lon = home[1] + math.degrees(x / (EARTH_RADIUS_M * math.cos(lat0)))
    return lat, lon


def mission_lines(result: Result, rate: float, home) -> list:
    """QGC WPL 110 lines: the home point (absolute altitude), then the flight sampled at
    ``rate`` [Hz] as NAV_WAYPOINT (16) items in the home-relative-altitude frame (3), yaw in
    degrees as param 4, acceptance radius 0.5 m."""
    home = tuple(float(c) for c in (home or (0.0, 0.0, 0.0)))
    if not (-90 <= home[0] <= 90 and -180 <= home[1] <= 180):
        raise InputError(f"--home needs a latitude in [-90, 90] and a longitude in "
                         f"[-180, 180] degrees, got {home[0]:g} {home[1]:g}")
    sp = setpoints(result, rate)
    lines = ["QGC WPL 110",
             f"0\t1\t0\t16\t0\t0\t0\t0\t{home[0]:.8f}\t{home[1]:.8f}\t{home[2]:.3f}\t1"]
    for i, k in enumerate(range(len(sp["t"])), start=1):
        lat, lon = local_to_global(sp["x"][k], sp["y"][k], home)
        yaw = math.degrees(sp["yaw"][k])
        lines.append(f"{i}\t0\t3\t16\t0\t0.5\t0\t{yaw:.3f}\t{lat:.8f}\t{lon:.8f}\t"
                     f"{sp['z'][k]:.3f}\t1")
    return lines


def _write_dense_csv(result: Result, path, rate: float, header: str, home) -> int:
    cols = dense(result, rate)
    write_table(cols, path, header, _units(result, cols))
    return len(cols["t"])


def _write_dense_npz(result: Result, path, rate: float, header: str, home) -> int:
    cols = dense(result, rate)
    with open(path, "wb") as f:  # np.savez would append .npz to a name without it
        np.savez(f, **cols, units=np.array(_units(result, cols)),
                 names=np.array(list(cols)), header=np.array(header))
    return len(cols["t"])


def _write_setpoints(result: Result, path, rate: float, header: str, home) -> int:
    cols = setpoints(result, rate)
    write_table(cols, path, header, [SETPOINT_UNITS[n] for n in cols])
    return len(cols["t"])


def _write_mission(result: Result, path, rate: float, header: str, home) -> int:
    lines = mission_lines(result, rate, home)
    Path(path).write_text("\n".join(lines) + "\n")
    return len(lines) - 2


class Format(NamedTuple):
    """An export format: its writer ``write(result, path, rate, header, home)`` returning
    how many ``counts`` it wrote, its default ``rate`` [Hz] and what it ``holds`` (the CLI's
    help)."""

    write: Callable
    counts: str
    rate: float
    holds: str


_DENSE = "every state, input, power and energy with units"
FORMATS = {
    "csv": Format(_write_dense_csv, "samples", 50.0, _DENSE),
    "npz": Format(_write_dense_npz, "samples", 50.0, _DENSE),
    "setpoints": Format(_write_setpoints, "samples", 50.0,
                        "t, position, velocity, acceleration, yaw (an offboard position "
                        "controller's input)"),
    "mission": Format(_write_mission, "waypoints", 1.0, "a QGC WPL 110 waypoint list"),
}


def export(result: Result, path, *, fmt: str = "csv", rate: float | None = None,
           home=None) -> int:
    """Write ``result`` to ``path`` in one of :data:`FORMATS` (csv | npz | setpoints |
    mission); the number of samples (waypoints for a mission) written.  ``rate`` [Hz]: the
    format's default (50; 1 for a mission)."""
    if fmt not in FORMATS:
        raise InputError(f"unknown export format '{fmt}'; formats: {', '.join(FORMATS)}")
    f = FORMATS[fmt]
    rate = rate if rate is not None else f.rate
    header = (f"drake_energy export: {result.vehicle}, {result.problem.get('name', '')}, "
              f"{result.tf_s:.3f} s, energy {result.energy_J:.2f} J, {rate:g} Hz")
    return f.write(result, path, rate, header, home)
