"""Trajectories out: the result's interpolants are the transcription's own (Drake's
ReconstructStateTrajectory), and the CSV / NPZ / setpoint / QGC mission exports sample them."""

import math

import numpy as np
import pytest

from drake_energy import FixedTime, Problem, Result, SolveOptions, scenarios, solve
from drake_energy.cli import main
from drake_energy.transcription import E_REF, Transcription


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
    theirs[16] *= E_REF  # and its energy in kJ
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(r.input_trajectory().vector_values(mid),
                               u_drake.vector_values(mid) * tr.w_ref, rtol=1e-12, atol=1e-9)
    # np.interp (straight lines) would differ from the Hermite by far more than that
    lin = np.interp(mid, r.t, r.state("x"))
    assert np.max(np.abs(lin - ours[0])) > 1e-4


def test_euler_results_hold_their_inputs():
    p = Problem(scenarios.scenario1().vehicle, (1.0, 0.0, 1.0), time=FixedTime(4.0))
    r = solve(p, SolveOptions(knots=21, method="transcription"))
    assert r.input_interpolation == "zero_order_hold" and r.xdot is None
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
    assert lines[2].startswith("# drake_energy export: phantom2")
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


@pytest.mark.fast
def test_mission_file_loads_in_pymavlink(s1, tmp_path):
    from pymavlink import mavwp  # a test extra
    r, path = s1
    out = tmp_path / "s1.waypoints"
    home = (48.8584, 2.2945, 35.0)
    assert main(["export", str(path), "--format", "mission", "--rate", "1", "--home",
                 *map(str, home), "--out", str(out)]) == 0
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(out)) == 22  # home + 21 waypoints at 1 Hz over 20 s
    first, last = loader.wp(0), loader.wp(21)
    assert (first.x, first.y, first.z) == pytest.approx(home)
    assert last.command == 16 and last.frame == 3  # NAV_WAYPOINT, relative altitude
    # back to metres: the goal [4, 5, 6] m east / north / up of home
    north = math.radians(last.x - home[0]) * 6378137.0
    east = math.radians(last.y - home[1]) * 6378137.0 * math.cos(math.radians(home[0]))
    assert (east, north, last.z) == pytest.approx((4.0, 5.0, 6.0), abs=0.01)
    assert last.param4 == pytest.approx(45.0, abs=1e-3)  # yaw [deg]


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--rate", "0"], "--rate must be a positive number of Hz"),
    (["--format", "mission", "--home", "95", "0", "0"], "--home needs a latitude"),
])
def test_bad_export_options_are_one_line(s1, tmp_path, args, message, capsys):
    r, path = s1
    assert main(["export", str(path), *args, "--out", str(tmp_path / "o")]) == 2
    assert message in capsys.readouterr().err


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
