"""Trajectories out: the result's interpolants are the transcription's own (Drake's
ReconstructStateTrajectory), and the CSV / NPZ / setpoint (ENU, NED) / QGC WPL mission / QGC
.plan exports sample them."""

import math

import numpy as np
import pytest

from drake_energy import FixedTime, Problem, Result, SolveOptions, solve
from drake_energy.apps import scenarios
from drake_energy.core.interpolation import ZERO_ORDER_HOLD
from drake_energy.cli import main
from drake_energy.transcription import Transcription


@pytest.fixture
def s1(scenario1_file):
    """Scenario 1 at 101 knots (h = 0.2 s), saved (conftest)."""
    return scenario1_file


def test_state_trajectory_is_drakes_collocation_interpolant():
    p = scenarios.scenario1()
    tr = Transcription(p, SolveOptions(knots=21))
    tr.set_initial_guess(*p.model.flat_guess(p, 20.0))
    res = tr.solve()
    r = tr.extract(res)
    drake = tr.mt.ReconstructStateTrajectory(res.drake)
    u_drake = tr.mt.ReconstructInputTrajectory(res.drake)
    mid = 0.5 * (r.t[:-1] + r.t[1:]) + 0.013
    ours = r.state_trajectory().vector_values(mid)
    theirs = drake.vector_values(mid)
    theirs[12:16] *= tr.w_ref  # the program's rotor speeds are relative to hover
    theirs[16] *= tr.energy_unit  # and its energy in the scaling's unit
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(r.input_trajectory().vector_values(mid),
                               u_drake.vector_values(mid) * tr.w_ref, rtol=1e-12, atol=1e-9)
    # np.interp (straight lines) would differ from the Hermite by far more than that
    lin = np.interp(mid, r.t, r.state("x"))
    assert np.max(np.abs(lin - ours[0])) > 1e-4


def test_euler_results_hold_their_inputs():
    p = Problem(scenarios.scenario1().vehicle, (1.0, 0.0, 1.0), time=FixedTime(4.0))
    r = solve(p, SolveOptions(knots=21, method="transcription"))
    assert r.input_interpolation is ZERO_ORDER_HOLD and r.xdot is None
    mid = 0.5 * (r.t[:-1] + r.t[1:])
    np.testing.assert_array_equal(r.input_trajectory().vector_values(mid).T, r.u[:-1])
    np.testing.assert_allclose(r.state_trajectory().vector_values(mid).T,
                               0.5 * (r.x[:-1] + r.x[1:]), atol=1e-12)


def test_xdot_survives_the_json_round_trip(s1):
    r, path = s1
    assert r.xdot is not None and r.xdot.shape == r.x.shape
    # the energy rate at the knots is the motors' power: 4 P(w_hover) ~ 1312 W at rest
    assert r.xdot[0, -1] == pytest.approx(1311.8, rel=0.01)


@pytest.mark.fast
def test_csv_samples_at_the_knots_are_the_knot_values(s1, tmp_path, capsys):
    r, path = s1
    out = tmp_path / "flight.csv"
    assert main(["export", str(path), "--format", "csv", "--rate", "5", "--out", str(out)]) == 0
    assert "101 samples" in capsys.readouterr().out
    lines = out.read_text().splitlines()
    assert lines[0].startswith("t,x,vx,y,")
    assert "x [m]" in lines[1] and "w1 [rad/s]" in lines[1] and "power_W [W]" in lines[1]
    assert lines[2].startswith("# drake_energy export: phantom2, morbidi2016 scenario 1")
    data = np.genfromtxt(out, delimiter=",", names=True, comments="#")
    assert data.dtype.names[0] == "t"
    np.testing.assert_allclose(data["t"], r.t, atol=1e-9)
    for name in r.state_names:
        np.testing.assert_allclose(data[name], r.state(name), rtol=1e-9, atol=1e-6)
    for name in r.input_names:
        np.testing.assert_allclose(data[name], r.input(name), rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(data["power_W"], r.xdot[:, -1], rtol=1e-9)


@pytest.mark.fast
def test_npz_and_setpoints(s1, tmp_path):
    r, path = s1
    npz = tmp_path / "flight.npz"
    assert main(["export", str(path), "--format", "npz", "--out", str(npz)]) == 0
    d = np.load(npz)
    assert len(d["t"]) == 1001 and d["t"][-1] == pytest.approx(20.0)
    assert dict(zip(d["names"], d["units"]))["vz"] == "m/s"
    sp = tmp_path / "sp.csv"
    assert main(["export", str(path), "--format", "setpoints", "--rate", "10", "--out",
                 str(sp)]) == 0
    s = np.genfromtxt(sp, delimiter=",", names=True, comments="#")
    assert s.dtype.names == ("t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "yaw")
    assert (s["x"][-1], s["y"][-1], s["z"][-1]) == pytest.approx((4, 5, 6), abs=1e-6)
    assert s["yaw"][-1] == pytest.approx(math.pi / 4, abs=1e-6)
    # the acceleration is the derivative of the velocity column
    dv = np.gradient(s["vz"], s["t"])
    assert np.max(np.abs(dv[2:-2] - s["az"][2:-2])) < 2e-3


def _enu(lat, lon, alt, home):
    """East, north, up [m] of a latitude, longitude [deg], altitude [m] from ``home``."""
    north = math.radians(lat - home[0]) * 6378137.0
    east = math.radians(lon - home[1]) * 6378137.0 * math.cos(math.radians(home[0]))
    return np.array([east, north, alt])


def _metres(wp, home):
    """East, north, up [m] of a mission item from ``home`` (lat, lon, alt)."""
    return _enu(wp.x, wp.y, wp.z, home)


def _compass_gap(a, b):
    """|a - b| on the compass [deg]."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


@pytest.fixture(scope="module")
def north(tmp_path_factory):
    """A flight from rest facing east (yaw 0) to [0, 5, 2] facing north (psi = pi/2), inside
    a geofence, solved by the CLI (~2 s): ``(path, result)``."""
    path = tmp_path_factory.mktemp("north") / "north.json"
    assert main(["solve", "--goal", "0", "5", "2", "--goal-yaw", "1.5707963", "--tf", "8",
                 "--knots", "31", "--geofence", "-2", "2", "-1", "6", "-1", "4",
                 "--out", str(path)]) == 0
    return path, Result.load(path)


HOME = (48.8584, 2.2945, 35.0)


def _mission(path, tmp_path, *args):
    from pymavlink import mavwp  # a test extra
    out = tmp_path / "m.waypoints"
    assert main(["export", str(path), "--format", "mission", "--home", *map(str, HOME),
                 *args, "--out", str(out)]) == 0
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(out))
    return [loader.wp(i) for i in range(n)]


@pytest.mark.fast
def test_mission_file_loads_in_pymavlink(s1, tmp_path, capsys):
    r, path = s1
    items = _mission(path, tmp_path)
    assert f"{len(items)} mission items" in capsys.readouterr().out
    home, takeoff = items[0], items[1]
    assert (home.x, home.y, home.z) == pytest.approx(HOME)
    assert home.command == 16 and home.frame == 0  # absolute altitude
    # home, take-off, then waypoints and speed changes
    assert takeoff.command == 22 and takeoff.frame == 3
    assert set(w.command for w in items[2:]) == {16, 178}
    waypoints = [w for w in items[2:] if w.command == 16]
    speeds = [w for w in items[2:] if w.command == 178]
    assert items[2].command == 178  # the first leg's speed is set before it is flown
    assert takeoff.z == pytest.approx(waypoints[0].z)  # to the first waypoint's altitude
    assert np.allclose(_metres(takeoff, HOME)[:2], 0.0, atol=1e-3)  # above the start
    assert all(w.frame == 3 and w.param2 == 0.5 for w in waypoints)  # relative alt, 0.5 m
    for s in speeds:
        assert s.frame == 2 and s.param1 == 1 and 0 < s.param2 < 2.0  # ground speed [m/s]
    # speeds are carried where they change: the slow first leg, then the cruise
    assert len(speeds) >= 2 and max(s.param2 for s in speeds) > 0.4
    # thinned: consecutive waypoints at least the acceptance radius apart, not every 20 ms
    p = np.array([_metres(w, HOME) for w in waypoints])
    gaps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.linalg.norm(p[0]) >= 0.5 - 1e-3 and np.all(gaps >= 0.5 - 1e-3)
    assert 10 < len(waypoints) < 30  # a path of ~9 m
    # the last waypoint is the goal [4, 5, 6] m east / north / up of home
    np.testing.assert_allclose(p[-1], (4.0, 5.0, 6.0), atol=0.01)
    # compass headings: the start faces east (yaw 0), the goal yaw pi/4 is north-east
    assert takeoff.param4 == pytest.approx(90.0, abs=1e-3)
    assert waypoints[-1].param4 == pytest.approx(45.0, abs=1e-3)


@pytest.mark.fast
def test_mission_headings_are_compass_headings(north, tmp_path):
    path, r = north
    items = _mission(path, tmp_path, "--acceptance-radius", "1")
    waypoints = [w for w in items if w.command == 16][1:]
    assert _compass_gap(items[1].param4, 90.0) < 1e-3  # at the start it faces east
    assert _compass_gap(waypoints[-1].param4, 0.0) < 1e-3  # at the goal, north: heading 0
    p = np.array([_metres(w, HOME) for w in waypoints])
    assert np.all(np.linalg.norm(np.diff(p, axis=0), axis=1) >= 1.0 - 1e-3)
    np.testing.assert_allclose(p[-1], (0.0, 5.0, 2.0), atol=0.01)
    # the yaw turns from east to north (psi 0 -> pi/2): the headings go from 90 to 0
    assert all(_compass_gap(w.param4, 45.0) <= 46.0 for w in waypoints)


@pytest.mark.fast
def test_plan_file_has_qgcs_fields_the_missions_items_and_the_geofence(north, tmp_path):
    import json
    path, r = north
    out = tmp_path / "n.plan"
    assert main(["export", str(path), "--format", "plan", "--home", *map(str, HOME),
                 "--out", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert (plan["fileType"], plan["version"], plan["groundStation"]) == (
        "Plan", 1, "QGroundControl")
    m = plan["mission"]
    assert m["version"] == 2 and m["vehicleType"] == 2 and "firmwareType" in m
    assert m["plannedHomePosition"] == pytest.approx(list(HOME))
    assert 0 < m["hoverSpeed"] == m["cruiseSpeed"] < 5
    for i, it in enumerate(m["items"], start=1):
        assert it["type"] == "SimpleItem" and it["doJumpId"] == i and it["autoContinue"]
        assert len(it["params"]) == 7
        if it["frame"] == 3:
            assert it["Altitude"] == it["params"][6] and it["AltitudeMode"] == 1
            assert "AMSLAltAboveTerrain" in it
    # the WPL mission's items after home, the same waypoints
    wpl = _mission(path, tmp_path)
    assert [it["command"] for it in m["items"]] == [w.command for w in wpl[1:]]
    for it, w in zip(m["items"], wpl[1:]):
        assert it["frame"] == w.frame
        np.testing.assert_allclose(it["params"], [w.param1, w.param2, w.param3, w.param4,
                                                  w.x, w.y, w.z], rtol=0, atol=1e-8)
    # the geofence x in [-2, 2], y in [-1, 6] m as an inclusion polygon
    fence = plan["geoFence"]
    assert fence["version"] == 2 and fence["circles"] == []
    (poly,) = fence["polygons"]
    assert poly["inclusion"] is True
    corners = {tuple(np.round(_enu(lat, lon, 0.0, HOME)[:2], 3))
               for lat, lon in poly["polygon"]}
    assert corners == {(-2.0, -1.0), (2.0, -1.0), (2.0, 6.0), (-2.0, 6.0)}
    assert plan["rallyPoints"] == {"version": 2, "points": []}


@pytest.mark.fast
def test_plan_without_a_geofence_has_no_polygon(s1, tmp_path):
    import json
    r, path = s1
    out = tmp_path / "s1.plan"
    assert main(["export", str(path), "--format", "plan", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["geoFence"]["polygons"] == []


@pytest.mark.fast
def test_ned_setpoints_are_the_enu_ones_turned(s1, tmp_path):
    r, path = s1
    files = {}
    for frame in ("enu", "ned"):
        files[frame] = tmp_path / f"{frame}.csv"
        assert main(["export", str(path), "--format", "setpoints", "--frame", frame,
                     "--rate", "10", "--out", str(files[frame])]) == 0
    header = files["ned"].read_text().splitlines()[2]
    assert "frame NED (x north, y east, z down; yaw from north, clockwise)" in header
    assert "frame ENU" in files["enu"].read_text().splitlines()[2]
    enu, ned = (np.genfromtxt(files[f], delimiter=",", names=True, comments="#")
                for f in ("enu", "ned"))
    for p in ("", "v", "a"):
        np.testing.assert_array_equal(ned[p + "x"], enu[p + "y"])
        np.testing.assert_array_equal(ned[p + "y"], enu[p + "x"])
        np.testing.assert_array_equal(ned[p + "z"], -enu[p + "z"])
    np.testing.assert_allclose(ned["yaw"], math.pi / 2 - enu["yaw"], atol=1e-9)
    assert ned["yaw"][-1] == pytest.approx(math.pi / 4)  # north-east either way
    assert ned["z"][-1] == pytest.approx(-6.0, abs=1e-6)


@pytest.mark.fast
def test_every_table_says_its_frame_and_an_unnamed_flight_its_start_and_goal(north,
                                                                            tmp_path):
    path, r = north
    assert not r.problem.get("name")
    for fmt in ("csv", "setpoints"):
        out = tmp_path / f"n.{fmt}"
        assert main(["export", str(path), "--format", fmt, "--out", str(out)]) == 0
        header = out.read_text().splitlines()[2]
        assert header.startswith("# drake_energy export: phantom2, (0, 0, 0) -> (0, 5, 2) m, ")
        assert ", ," not in header
        assert header.endswith("frame ENU (x east, y north, z up; yaw from east, "
                               "counter-clockwise)")
    npz = tmp_path / "n.npz"
    assert main(["export", str(path), "--format", "npz", "--out", str(npz)]) == 0
    assert "frame ENU" in str(np.load(npz)["header"])


@pytest.mark.fast
def test_a_long_mission_is_warned_about_in_one_line(s1, tmp_path, capsys):
    r, path = s1
    out = tmp_path / "long.waypoints"
    assert main(["export", str(path), "--format", "mission", "--acceptance-radius", "0.02",
                 "--out", str(out)]) == 0
    captured = capsys.readouterr()
    n = len(out.read_text().splitlines()) - 1  # items: the lines after "QGC WPL 110"
    assert n > 300 and f"{n} mission items" in captured.out
    assert captured.err.count("\n") == 1
    assert f"the mission holds {n} items, more than 300" in captured.err
    # at the default radius: no warning
    assert main(["export", str(path), "--format", "mission", "--out", str(out)]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--rate", "0"], "--rate must be a positive number of Hz"),
    (["--format", "mission", "--home", "95", "0", "0"], "--home needs a latitude"),
    (["--format", "plan", "--acceptance-radius", "0"], "--acceptance-radius must be a"),
    (["--format", "csv", "--frame", "ned"], "--frame ned is for --format setpoints only"),
])
def test_bad_export_options_are_one_line(s1, tmp_path, args, message, capsys):
    r, path = s1
    assert main(["export", str(path), *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_thrust_torque_result_plots_replays_exports_and_is_refused_by_track(tmp_path,
                                                                             capsys):
    """OCP-II has no rotor states: the figures leave that panel empty, the replay does not
    spin the propellers, the export writes its states, and tracking is refused in one line."""
    out = tmp_path / "tt.json"
    assert main(["solve", "--vehicle", "q1", "--goal", "0", "0", "5", "--free-time",
                 "--inputs", "thrust-torque", "--knots", "21", "--out", str(out)]) in (0, 1)
    r = Result.load(out)
    assert "w1" not in r.state_names and r.input_names[0] == "T"
    assert main(["plot", str(out), "--out", str(tmp_path)]) == 0
    assert main(["replay", str(out), "--html", str(tmp_path / "tt.html")]) == 0
    assert main(["export", str(out), "--out", str(tmp_path / "tt.csv")]) == 0
    header = (tmp_path / "tt.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["t", "x"] and "T" in header
    capsys.readouterr()
    assert main(["track", str(out)]) == 2
    assert "has no rotor states to track" in capsys.readouterr().err


@pytest.mark.fast
def test_position_targets_of_a_flight_that_turns_upside_down_come_with_a_warning():
    """The largest tilt from each attitude form (quaternion of any norm, roll and pitch,
    the planar pitch) and the warning beyond 90 degrees that setpoints and missions keep
    the path only (the benchmark's flip exported as setpoints had said nothing)."""
    from types import SimpleNamespace

    from drake_energy.outputs.exports import FORMATS, attitude_warning, largest_tilt_deg

    def flight(names, rows):
        return SimpleNamespace(state_names=names, x=np.array(rows, float))

    q = ["x", "qw", "qx", "qy", "qz"]
    flip = flight(q, [[0, 1, 0, 0, 0], [0, 0, 2, 0, 0], [0, 1, 0, 0, 0]])  # |q| = 2 at the top
    assert largest_tilt_deg(flip) == pytest.approx(180.0)
    assert "tilts up to 180 degrees" in attitude_warning(flip)
    yawed = flight(q, [[0, np.cos(1.0), 0, 0, np.sin(1.0)]])  # a yaw turn tilts nothing
    assert largest_tilt_deg(yawed) == pytest.approx(0.0, abs=1e-6)
    euler = flight(["phi", "theta"], [[0.3, 0.4]])
    assert largest_tilt_deg(euler) == pytest.approx(np.degrees(np.arccos(np.cos(0.3)
                                                                         * np.cos(0.4))))
    assert attitude_warning(euler) is None
    assert attitude_warning(flight(["x", "theta"], [[0, np.radians(100)]])) is not None
    assert largest_tilt_deg(flight(["x", "vx"], [[0, 0]])) is None
    assert {k for k, f in FORMATS.items() if f.positions} == {"setpoints", "mission", "plan"}


@pytest.mark.fast
def test_an_exported_quaternion_stays_on_the_unit_sphere_between_knots():
    """The dense export of a fast flip (0.65 rad a step, the benchmark's): the interpolated
    quaternion is put back to |q| = 1 (it was 0.99 between knots), at the knots unchanged."""
    from types import SimpleNamespace

    from drake_energy.apps.rehberg import as_result
    from drake_energy.outputs.exports import dense
    from drake_energy.problems.benchmark import PROBLEMS
    p = PROBLEMS["flip"]
    angle = np.linspace(0.0, 0.65 * (p.steps - 1), p.steps)  # about the body x axis
    x = np.tile(np.asarray(p.x0, float), (p.steps, 1))
    x[:, 6], x[:, 7] = np.cos(angle / 2), np.sin(angle / 2)
    s = SimpleNamespace(problem=p, t=p.times, x=x, u=np.full((p.steps - 1, 4), 0.08),
                        checks={"success": True}, status="Solve_Succeeded", iterations=1,
                        solve_seconds=0.0, converged=True, cost=0.0, guess="test", starts=(),
                        blocks="compiled")
    cols = dense(as_result(s), 50.0)
    q = np.stack([cols[n] for n in ("qw", "qx", "qy", "qz")], axis=1)
    assert np.abs(np.linalg.norm(q, axis=1) - 1).max() < 1e-12
    at_knots = np.isin(np.round(cols["t"], 9), np.round(p.times, 9))
    assert at_knots.sum() >= 2
    assert np.allclose(q[at_knots, 1], np.interp(cols["t"][at_knots], p.times, x[:, 7]),
                       atol=1e-9)
