"""A result's flight written out for other tools: dense CSV / NPZ, offboard setpoints (ENU or
NED), a QGC WPL 110 waypoint mission and QGroundControl's ``.plan``.  Every sample comes
from the result's own interpolants (:meth:`Result.state_trajectory`,
:meth:`Result.input_trajectory`), never from straight lines between knots.

Frames: the package's world frame is ENU (x east, y north, z up; the yaw ``psi`` from east,
counter-clockwise); a planar result flies in the xz-plane (y = 0, no yaw: yaw 0, facing
east).  The CSV / NPZ / setpoint headers say the frame; ``--frame ned`` turns the setpoints
into PX4's offboard frame (x north, y east, z down; yaw from north, clockwise).  The
missions are in latitude, longitude and home-relative altitude, with compass headings
(from north, clockwise) in degrees."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..core.errors import InputError
from .results import Result

EARTH_RADIUS_M = 6378137.0  # WGS84 equatorial radius [m]; local flat-earth offsets
# Every state and input takes its unit from the result's model (``Model.state_units``,
# ``Model.input_units``); these are the columns an export adds itself.
DENSE_UNITS = {"t": "s", "energy_J": "J", "power_W": "W"}
SETPOINT_UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s",
                  "vz": "m/s", "ax": "m/s^2", "ay": "m/s^2", "az": "m/s^2", "yaw": "rad"}
FRAMES = {"enu": "frame ENU (x east, y north, z up; yaw from east, counter-clockwise)",
          "ned": "frame NED (x north, y east, z down; yaw from north, clockwise)"}

# Missions (MAVLink's MAV_CMD and MAV_FRAME numbers)
ACCEPTANCE_RADIUS_M = 0.5  # default: a waypoint each time the path has moved this far [m]
# a DO_CHANGE_SPEED item where the planned speed differs from the one set by more than
# 0.5 m/s or 25 % of it (whichever is less: a slow flight's speeds are followed too)
SPEED_STEP_M_S, SPEED_STEP_FRACTION = 0.5, 0.25
MISSION_ITEM_LIMIT = 300  # a common autopilot's mission size; more items are warned about
NAV_WAYPOINT, NAV_TAKEOFF, DO_CHANGE_SPEED = 16, 22, 178
FRAME_GLOBAL, FRAME_MISSION, FRAME_GLOBAL_RELATIVE_ALT = 0, 2, 3
SPEED_TYPE_GROUND = 1


def units(result: Result) -> dict:
    """Name -> SI unit of every column of a dense export of ``result``: its model's states
    and inputs (an OCP-II result's thrust and torques from that formulation, a benchmark
    result's rotor forces), time, energy and power."""
    from ..models import find_model
    table = {}
    model = find_model(result)
    if model is not None:
        table.update(model.units)
    from ..models.quadrotor3d import THRUST_TORQUE_INPUT_NAMES as names
    if tuple(result.input_names) == names:  # the OCP-II's inputs, not the model's
        from ..models.quadrotor3d import THRUST_TORQUE_INPUT_UNITS as units_
        table.update(zip(names, units_))
    from ..models.quaternion import BENCHMARK_INPUT_NAMES
    if tuple(result.input_names) == BENCHMARK_INPUT_NAMES:  # a Rehberg 2023 benchmark result
        table.update((n, "N") for n in BENCHMARK_INPUT_NAMES)  # its rotor forces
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
    of a collocation result).  The states are the model's own (ENU world frame); an
    attitude quaternion (qw, qx, qy, qz) is put back on the unit sphere after its
    interpolation, which shortens it between knots (to |q| = 0.99 in the benchmark's flip,
    turning 0.65 rad a step)."""
    t = sample_times(result, rate)
    x, u = result.sample(t)
    out = {"t": t}
    out.update({n: x[:, i] for i, n in enumerate(result.state_names)})
    from ..models.quaternion import ATTITUDE
    if set(ATTITUDE) <= set(out):
        norm = np.sqrt(sum(out[n]**2 for n in ATTITUDE))
        out.update({n: out[n] / np.maximum(norm, 1e-300) for n in ATTITUDE})
    out.update({n: u[:, i] for i, n in enumerate(result.input_names)})
    power = result.power(t)
    if power is not None:
        out["power_W"] = power
    return out


def _frame(frame: str) -> str:
    if frame not in FRAMES:
        raise InputError(f"--frame must be one of {', '.join(FRAMES)}, got '{frame}'")
    return frame


def setpoints(result: Result, rate: float, frame: str = "enu") -> dict:
    """What an offboard position controller consumes: t [s], position [m], velocity [m/s],
    acceleration [m/s^2] and yaw [rad] in the world ``frame`` (see :data:`FRAMES`): "enu",
    the package's (a planar flight in the xz-plane: y = 0, yaw = 0), or "ned", PX4's
    (x = north = y_enu, y = east = x_enu, z = -z_enu, likewise the velocities and
    accelerations; yaw = pi/2 - yaw_enu, continuous, not wrapped)."""
    _frame(frame)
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
    if "psi" in names:
        out["yaw"] = x[names.index("psi")]
    elif "qw" in names:  # a quaternion attitude: its yaw, unwrapped (continuous)
        i = names.index("qw")
        w, qx, qy, qz = x[i:i + 4] / np.linalg.norm(x[i:i + 4], axis=0)
        out["yaw"] = np.unwrap(np.arctan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)))
    else:
        out["yaw"] = zero
    if frame == "ned":
        enu = dict(out)
        for p in ("", "v", "a"):
            out[p + "x"], out[p + "y"] = enu[p + "y"], enu[p + "x"]
            out[p + "z"] = 0.0 - enu[p + "z"]  # 0.0 -: no "-0" in the file
        out["yaw"] = math.pi / 2 - enu["yaw"]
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


def heading_deg(yaw_rad: float) -> float:
    """The compass heading [deg, from north, clockwise, in [0, 360)] of the package's yaw
    [rad, from east, counter-clockwise]: (90 - yaw_deg) mod 360, to 1e-3 deg."""
    return round((90.0 - math.degrees(yaw_rad)) % 360.0, 3) % 360.0


class MissionItem(NamedTuple):
    """One MAVLink mission item: ``command`` (MAV_CMD), ``frame`` (MAV_FRAME) and its seven
    ``params`` (param1..4, latitude [deg], longitude [deg], altitude [m]), already rounded
    as written (lat/lon to 1e-8 deg, the others to 1e-3)."""

    command: int
    frame: int
    params: tuple


def _home(home) -> tuple:
    home = tuple(float(c) for c in (home or (0.0, 0.0, 0.0)))
    if not (-90 <= home[0] <= 90 and -180 <= home[1] <= 180):
        raise InputError(f"--home needs a latitude in [-90, 90] and a longitude in "
                         f"[-180, 180] degrees, got {home[0]:g} {home[1]:g}")
    return home


def _item(command: int, frame: int, p1=0.0, p2=0.0, p3=0.0, p4=0.0, lat=0.0, lon=0.0,
          alt=0.0) -> MissionItem:
    return MissionItem(command, frame, tuple(round(float(v), 3) for v in (p1, p2, p3, p4))
                       + (round(float(lat), 8), round(float(lon), 8), round(float(alt), 3)))


def keep_waypoints(points: np.ndarray, radius: float, clear=None) -> list:
    """Indices of the rows of ``points`` (N, 3) [m] a mission flies to, the first row (the
    take-off point) not among them: each row that is at least ``radius`` [m] from the last
    kept one (the first row to begin with), then the last row; kept rows closer than
    ``radius`` to the last row are dropped for it, so consecutive kept rows are all at
    least ``radius`` apart.  ``clear(a, b)``: whether the straight leg a -> b keeps the
    world's clearance; a row whose skipping would make the leg cut a corner of an obstacle
    is kept too, however near."""
    kept, corners = [0], set()
    for k in range(1, len(points)):
        if np.linalg.norm(points[k] - points[kept[-1]]) >= radius:
            kept.append(k)
        elif (clear is not None and k + 1 < len(points)
              and not clear(points[kept[-1]], points[k + 1])):
            kept.append(k)
            corners.add(k)
    last = len(points) - 1
    while (len(kept) > 1 and kept[-1] not in corners
           and np.linalg.norm(points[last] - points[kept[-1]]) < radius):
        kept.pop()
    return kept[1:] + [last]


def _world_clear(result: Result):
    """``clear(a, b)`` for the result's world: the straight leg keeps the clearance the plan
    kept (its required clearance, less 2 mm), stays inside the geofence and above the floor;
    None for empty space."""
    world = (result.problem or {}).get("world")
    if not world:
        return None
    from ..problems import Problem
    from ..problems.routing import segment_clear
    problem = Problem.from_dict(result.problem)
    if problem.world.is_empty:
        return None
    model = problem.model
    terms = problem.world.terms(problem)
    axes = [0, 1, 2] if model.dimension == 3 else [0, 2]  # planar: (x, z) of (x, 0, z)
    return lambda a, b: segment_clear(terms, a[axes], b[axes], -0.002)


def mission_items(result: Result, rate: float, home=None,
                  acceptance_radius: float = ACCEPTANCE_RADIUS_M) -> tuple:
    """``(home, items)``: the home point (lat, lon [deg], alt [m] AMSL) and the mission
    after it, the flight sampled at ``rate`` [Hz] and thinned:

    - NAV_TAKEOFF (22) at the start's latitude and longitude to the first waypoint's
      altitude, heading at the start as param 4;
    - NAV_WAYPOINT (16) each time the path has moved ``acceptance_radius`` [m] from the
      last one (:func:`keep_waypoints`), and at the goal: acceptance radius as param 2,
      the compass heading [deg] there as param 4 (:func:`heading_deg`);
    - DO_CHANGE_SPEED (178) before the first waypoint and before each waypoint whose
      planned ground speed (the path length of its leg over the leg's time [m/s]) differs
      from the last one set by more than :data:`SPEED_STEP_M_S` (0.5 m/s) or
      :data:`SPEED_STEP_FRACTION` (25 %) of it, whichever is less: speed type 1 (ground),
      the speed, throttle -1 (unchanged).

    Positions are in the home-relative-altitude frame (3): x east and y north of home,
    z up from it; the speed items in the mission frame (2).  A heading change where the
    position stands still (a turn on the spot) has no waypoint of its own."""
    home = _home(home)
    r = acceptance_radius
    if not (r > 0 and math.isfinite(r)):
        raise InputError(f"--acceptance-radius must be a positive number of metres, got {r}")
    sp = setpoints(result, rate)
    t = sp["t"]
    p = np.column_stack([sp["x"], sp["y"], sp["z"]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    kept = keep_waypoints(p, r, _world_clear(result))

    def at(k):
        return local_to_global(p[k, 0], p[k, 1], home) + (p[k, 2],)

    lat0, lon0, _ = at(0)
    items = [_item(NAV_TAKEOFF, FRAME_GLOBAL_RELATIVE_ALT, p4=heading_deg(sp["yaw"][0]),
                   lat=lat0, lon=lon0, alt=p[kept[0], 2])]
    speed, prev = None, 0
    for k in kept:
        leg = (s[k] - s[prev]) / (t[k] - t[prev]) if t[k] > t[prev] else 0.0
        if leg > 0 and (speed is None or abs(leg - speed)
                        > min(SPEED_STEP_M_S, SPEED_STEP_FRACTION * speed)):
            speed = leg
            items.append(_item(DO_CHANGE_SPEED, FRAME_MISSION, SPEED_TYPE_GROUND, leg, -1.0))
        lat, lon, alt = at(k)
        items.append(_item(NAV_WAYPOINT, FRAME_GLOBAL_RELATIVE_ALT, 0.0, r, 0.0,
                           heading_deg(sp["yaw"][k]), lat, lon, alt))
        prev = k
    return home, items


def mission_lines(result: Result, rate: float, home=None,
                  acceptance_radius: float = ACCEPTANCE_RADIUS_M) -> list:
    """QGC WPL 110 lines: the home point (item 0, absolute altitude, frame 0), then
    :func:`mission_items` (seq, current, frame, command, param1..4, lat, lon, alt,
    autocontinue; tab-separated)."""
    home, items = mission_items(result, rate, home, acceptance_radius)
    lines = ["QGC WPL 110",
             f"0\t1\t{FRAME_GLOBAL}\t{NAV_WAYPOINT}\t0\t0\t0\t0\t{home[0]:.8f}\t"
             f"{home[1]:.8f}\t{home[2]:.3f}\t1"]
    for i, it in enumerate(items, start=1):
        q = it.params
        lines.append(f"{i}\t0\t{it.frame}\t{it.command}\t"
                     + "\t".join(f"{v:.3f}" for v in q[:4])
                     + f"\t{q[4]:.8f}\t{q[5]:.8f}\t{q[6]:.3f}\t1")
    return lines


def _mav_type(result: Result) -> int:
    """MAV_TYPE of the result's vehicle: quadrotor (2), hexarotor (13) or octorotor (14)."""
    from ..models import find_model
    model = find_model(result)
    return {6: 13, 8: 14}.get(model.n_rotors if model is not None else 4, 2)


def geofence_polygon(result: Result, home) -> list:
    """The result's geofence box as [lat, lon] corners (south-west, south-east, north-east,
    north-west), or [] where it has none or it is planar (x and z only: no north bounds).
    Its altitude bounds have no place in a QGC polygon."""
    g = ((result.problem or {}).get("world") or {}).get("geofence")
    if not g or len(g) != 6:
        return []
    xmin, xmax, ymin, ymax = g[:4]
    return [[round(c, 8) for c in local_to_global(x, y, home)]
            for x, y in ((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax))]


def plan(result: Result, rate: float, home=None,
         acceptance_radius: float = ACCEPTANCE_RADIUS_M) -> dict:
    """QGroundControl's ``.plan`` (its "Plan File Format") of :func:`mission_items`:

    - ``fileType`` "Plan", ``version`` 1, ``groundStation`` "QGroundControl";
    - ``mission``: ``version`` 2, ``firmwareType`` 0 (MAV_AUTOPILOT_GENERIC: any
      autopilot), ``vehicleType`` (MAV_TYPE: 2 quadrotor, 13 hexarotor, 14 octorotor),
      ``cruiseSpeed`` and ``hoverSpeed`` (both the flight's mean ground speed [m/s]),
      ``globalPlanAltitudeMode`` 1 (relative), ``plannedHomePosition`` [lat, lon, alt]
      (the WPL file's item 0) and ``items``: one ``SimpleItem`` per WPL item after home,
      with ``command``, ``frame``, ``params`` (7), ``autoContinue`` true, ``doJumpId``
      (1, 2, ...) and, for the take-off and the waypoints, ``Altitude`` (param 7),
      ``AltitudeMode`` 1 (relative to home) and ``AMSLAltAboveTerrain`` null;
    - ``geoFence``: ``version`` 2, ``circles`` [], ``polygons``: the result's geofence as
      one inclusion polygon (``inclusion`` true, ``polygon`` [[lat, lon], ...], ``version``
      1; :func:`geofence_polygon`) where it has one, else [];
    - ``rallyPoints``: ``version`` 2, ``points`` []."""
    home, items = mission_items(result, rate, home, acceptance_radius)
    out = []
    for i, it in enumerate(items, start=1):
        d = {"type": "SimpleItem", "command": it.command, "frame": it.frame,
             "params": list(it.params), "autoContinue": True, "doJumpId": i}
        if it.frame == FRAME_GLOBAL_RELATIVE_ALT:
            d.update(Altitude=it.params[6], AltitudeMode=1, AMSLAltAboveTerrain=None)
        out.append(d)
    sp = setpoints(result, rate)
    p = np.column_stack([sp["x"], sp["y"], sp["z"]])
    length = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    mean = round(length / result.tf_s, 3) if result.tf_s > 0 else 0.0
    polygon = geofence_polygon(result, home)
    return {
        "fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
        "mission": {"version": 2, "firmwareType": 0, "vehicleType": _mav_type(result),
                    "cruiseSpeed": mean, "hoverSpeed": mean, "globalPlanAltitudeMode": 1,
                    "plannedHomePosition": list(home), "items": out},
        "geoFence": {"version": 2, "circles": [],
                     "polygons": [{"inclusion": True, "polygon": polygon, "version": 1}]
                     if polygon else []},
        "rallyPoints": {"version": 2, "points": []},
    }


def largest_tilt_deg(result: Result) -> float | None:
    """The largest angle [deg] between the body's thrust axis and the world's up at the
    result's states: from the quaternion (w, x, y, z; any norm), else roll and pitch, else
    the planar pitch; None for a result with no attitude."""
    from ..models.quaternion import ATTITUDE, thrust_axes
    names, x = list(result.state_names), np.asarray(result.x, float)
    if set(ATTITUDE) <= set(names):
        cos = thrust_axes(x[:, [names.index(n) for n in ATTITUDE]])[:, 2]
    elif {"phi", "theta"} <= set(names):
        cos = np.cos(x[:, names.index("phi")]) * np.cos(x[:, names.index("theta")])
    elif "theta" in names:
        cos = np.cos(x[:, names.index("theta")])
    else:
        return None
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).max())


def attitude_warning(result: Result) -> str | None:
    """One line when the flight tilts beyond 90 degrees (a flip, a recovery): position and
    yaw targets keep its path, not how it turns, so an autopilot flies another flight."""
    tilt = largest_tilt_deg(result)
    if tilt is None or tilt <= 90.0:
        return None
    return (f"warning: the flight tilts up to {tilt:.0f} degrees (upside down); position and "
            "yaw targets keep its path, not its attitude, so an autopilot's position "
            "controller will not fly this maneuver")


def mission_warning(n_items: int) -> str | None:
    """One line when a mission of ``n_items`` (home included) exceeds
    :data:`MISSION_ITEM_LIMIT`, else None."""
    if n_items <= MISSION_ITEM_LIMIT:
        return None
    return (f"warning: the mission holds {n_items} items, more than {MISSION_ITEM_LIMIT} (a "
            f"common autopilot limit); a larger --acceptance-radius thins it")


def _write_dense_csv(result: Result, path, rate: float, header: str, **_) -> int:
    cols = dense(result, rate)
    write_table(cols, path, header, _units(result, cols))
    return len(cols["t"])


def _write_dense_npz(result: Result, path, rate: float, header: str, **_) -> int:
    cols = dense(result, rate)
    with open(path, "wb") as f:  # np.savez would append .npz to a name without it
        np.savez(f, **cols, units=np.array(_units(result, cols)),
                 names=np.array(list(cols)), header=np.array(header),
                 frame=np.array(FRAMES["enu"]))
    return len(cols["t"])


def _write_setpoints(result: Result, path, rate: float, header: str, frame: str = "enu",
                     **_) -> int:
    cols = setpoints(result, rate, frame)
    write_table(cols, path, header, [SETPOINT_UNITS[n] for n in cols])
    return len(cols["t"])


def _write_mission(result: Result, path, rate: float, header: str, home=None,
                   acceptance_radius: float = ACCEPTANCE_RADIUS_M, **_) -> int:
    lines = mission_lines(result, rate, home, acceptance_radius)
    Path(path).write_text("\n".join(lines) + "\n")
    return len(lines) - 1


def _write_plan(result: Result, path, rate: float, header: str, home=None,
                acceptance_radius: float = ACCEPTANCE_RADIUS_M, **_) -> int:
    d = plan(result, rate, home, acceptance_radius)
    Path(path).write_text(json.dumps(d, indent=4) + "\n")
    return len(d["mission"]["items"]) + 1


class Format(NamedTuple):
    """An export format: its writer ``write(result, path, rate, header, **options)``
    (options: ``frame``, ``home``, ``acceptance_radius``; each writer takes those it uses)
    returning how many ``counts`` it wrote, its default ``rate`` [Hz], what it ``holds``
    (the CLI's help) and whether it is a mission (``home``, ``acceptance_radius``)."""

    write: Callable
    counts: str
    rate: float
    holds: str
    mission: bool = False
    positions: bool = False  # an autopilot's position (and yaw) targets, no attitude


_DENSE = "every state, input, power and energy with units"
_ITEMS = "mission items, home included"
FORMATS = {
    "csv": Format(_write_dense_csv, "samples", 50.0, _DENSE),
    "npz": Format(_write_dense_npz, "samples", 50.0, _DENSE),
    "setpoints": Format(_write_setpoints, "samples", 50.0,
                        "t, position, velocity, acceleration, yaw (an offboard position "
                        "controller's input; --frame enu or ned)", positions=True),
    "mission": Format(_write_mission, _ITEMS, 50.0,
                      "a QGC WPL 110 waypoint list (take-off, speed changes, waypoints "
                      "--acceptance-radius apart)", True, True),
    "plan": Format(_write_plan, _ITEMS, 50.0, "QGroundControl's .plan JSON (the same "
                   "items, the geofence)", True, True),
}


def describe_flight(result: Result) -> str:
    """The problem's name, or its start -> goal [m] where it has none."""
    p = result.problem or {}
    if p.get("name"):
        return str(p["name"])

    def point(c):
        return "(" + ", ".join(f"{float(v):g}" for v in c) + ")"
    if p.get("start") is not None and p.get("goal") is not None:
        return f"{point(p['start'])} -> {point(p['goal'])} m"
    return "unnamed flight"


def export(result: Result, path, *, fmt: str = "csv", rate: float | None = None,
           home=None, frame: str = "enu",
           acceptance_radius: float = ACCEPTANCE_RADIUS_M) -> int:
    """Write ``result`` to ``path`` in one of :data:`FORMATS` (csv | npz | setpoints |
    mission | plan); the number of samples (mission items, home included, for a mission
    or a plan: see :func:`mission_warning`) written.  ``rate`` [Hz]: the samples (for a
    mission, those its waypoints are kept from), default 50.  ``frame``: "enu" or "ned",
    for setpoints only.  ``home`` (lat, lon [deg], alt [m]) and ``acceptance_radius`` [m]:
    for the missions."""
    if fmt not in FORMATS:
        raise InputError(f"unknown export format '{fmt}'; formats: {', '.join(FORMATS)}")
    _frame(frame)
    if frame != "enu" and fmt != "setpoints":
        raise InputError(f"--frame {frame} is for --format setpoints only (the other "
                         f"formats are ENU or latitude/longitude)")
    f = FORMATS[fmt]
    rate = rate if rate is not None else f.rate
    header = (f"drake_energy export: {result.vehicle}, {describe_flight(result)}, "
              f"{result.tf_s:.3f} s, energy {result.energy_J:.2f} J, {rate:g} Hz, "
              f"{FRAMES[frame]}")
    return f.write(result, path, rate, header, home=home, frame=frame,
                   acceptance_radius=acceptance_radius)
