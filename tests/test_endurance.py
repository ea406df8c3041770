"""Endurance and range: steady level flight of the 3D quadrotor on its battery
(drake_energy.performance.endurance, drake-energy endurance)
and the max-range OCP (solve --max-range)."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from drake_energy import InputError
from drake_energy.models import dynamics as dyn
from drake_energy.cli import main
from drake_energy.performance.endurance import (discharge, endurance, max_payload, power_curve,
                                                trim, trim_discharge)
from drake_energy.models.quadrotor3d import rhs
from drake_energy.vehicles.params import Battery
from drake_energy.vehicles.files import get_vehicle, hover_power
from conftest import message_lines

PRESETS = Path(__file__).parents[1] / "drake_energy" / "vehicles"

fast = pytest.mark.fast

# Förster 2015 (Crazyflie 2.0 system identification, ETH BSc thesis): rotor drag
# K_aero = diag(9.1785, 9.1785, 10.311) 1e-7 kg/rad times the sum of the rotor speeds; at
# crazyflie21's hover (4 x 1776 rad/s) over its 27 g: 0.2415, 0.2415, 0.2713 1/s.
CF_DRAG = (0.2415, 0.2415, 0.2713)


def _flat_pack(vehicle, R=0.0):
    """The vehicle with an 'ideal' pack: the open-circuit voltage flat at the nominal one
    (the same per cell everywhere) and series resistance R [Ohm]."""
    b = vehicle.battery
    flat = Battery(C=b.C, voltage=b.voltage, cells=b.cells, R_internal=R,
                   ocv_cell_V=(b.voltage / b.cells,) * len(b.ocv_soc))
    return dataclasses.replace(vehicle, battery=flat)


def _on_4s(vehicle):
    """The Phantom 2 on a 4-cell pack: its morbidi2016 motors need 14.11 V in hover, above
    the 12.59 V of its own full 3S pack, which every use of the pack refuses
    (``check_pack_hovers``); 4 cells give 16.8 V full."""
    return dataclasses.replace(vehicle, battery=dataclasses.replace(vehicle.battery,
                                                                    voltage=14.8, cells=4))


def _phantom2_4s_file(tmp_path) -> str:
    """The preset's file with a 4S pack (14.8 V nominal), for the commands."""
    text = (PRESETS / "phantom2.toml").read_text()
    assert "voltage = 11.1 " in text
    out = tmp_path / "phantom2-4s.toml"
    out.write_text(text.replace("voltage = 11.1 ", "voltage = 14.8 "))
    return str(out)


@fast
def test_trim_is_an_equilibrium_of_the_model():
    """The trim at speed V, put into the model's own rhs (with its body drag): no
    acceleration, no rotation."""
    v = get_vehicle("phantom2").in_air(drag=(0.3, 0.25, 0.4))
    for V in (0.0, 3.0, 12.0, 20.0):
        tr = trim(v, V)
        x = np.zeros(16)
        x[1], x[8], x[12:] = V, tr.pitch_rad, tr.rotor_speed_rad_s
        xdot = rhs(x, np.zeros(4), v)
        assert np.max(np.abs(xdot[[1, 3, 5, 7, 9, 11]])) < 1e-9, (V, xdot)
    assert trim(v, 0.0).power_W == pytest.approx(hover_power(v), rel=1e-12)


@fast
def test_hover_time_is_pack_energy_over_hover_power_for_an_ideal_pack():
    v = _flat_pack(_on_4s(get_vehicle("phantom2")))
    for reserve in (0.0, 25.0):
        e = endurance(v, reserve_pct=reserve)
        expected = (1 - reserve / 100) * v.battery.energy_J / hover_power(v)
        assert e.hover_time_s == pytest.approx(expected, rel=1e-9)
    # the avionics count: crazyflie21's 0.687 W are in its hover power
    cf = _flat_pack(get_vehicle("crazyflie21"))
    e = endurance(cf)
    assert e.avionics_power_W == pytest.approx(0.687)
    assert e.hover_power_W == pytest.approx(hover_power(cf), rel=1e-12)
    assert e.hover_time_s == pytest.approx(cf.battery.energy_J / hover_power(cf), rel=1e-9)


@fast
def test_the_sag_shortens_the_flight_and_the_cutoff_can_end_it():
    v = get_vehicle("phantom2")
    P = hover_power(v)
    ideal, curve = discharge(_flat_pack(v), P), discharge(v, P)
    sag = discharge(_flat_pack(v, R=0.005), P)
    assert sag.time_s < ideal.time_s  # the resistance's losses
    assert sag.charge_As == pytest.approx(v.battery.C)  # to the reserve, all the charge
    # the LiPo curve averages more than its 3.7 V nominal per cell: a longer flight
    assert curve.time_s > ideal.time_s
    # more resistance on the LiPo curve: the 3.0 V/cell cut-off comes before the reserve
    # (the Phantom 2's model draws 115-160 A)
    cut = discharge(dataclasses.replace(v, battery=dataclasses.replace(v.battery,
                                                                       R_internal=0.01)), P)
    assert cut.ended_by == "voltage cut-off" and cut.min_voltage_V == pytest.approx(9.0)
    assert cut.charge_As < v.battery.C
    # the RC pair in the limit of a tiny time constant: the series resistance alone
    rc = dataclasses.replace(v, battery=dataclasses.replace(v.battery, R_internal=0.005,
                                                            R1=1e-6, C1=1.0))
    series = dataclasses.replace(v, battery=dataclasses.replace(v.battery, R_internal=0.005))
    assert discharge(rc, P).time_s == pytest.approx(discharge(series, P).time_s, rel=1e-3)


@fast
def test_best_speeds_are_the_optima_of_the_power_curve():
    """Best endurance: the least power over speeds (the model has no translational lift, so
    it is hover); best range: the most distance over speeds."""
    for name, drag in (("phantom2", None), ("crazyflie21", CF_DRAG)):
        v = _on_4s(get_vehicle(name)) if name == "phantom2" else get_vehicle(name)
        e = endurance(v, drag=drag)
        speeds = np.linspace(0.0, e.max_speed_m_s, 200)
        P = power_curve(v, speeds, e.drag_1_s)
        assert np.all(np.diff(P) > 0)  # the power rises with speed
        assert e.best_endurance_power_W <= P.min() * (1 + 1e-12)
        assert e.best_endurance_speed_m_s == 0.0
        # each speed's flight down to the cut-off or the motors' voltage at that speed
        dist = [V * trim_discharge(v, trim(v, V, e.drag_1_s), 0.0).time_s for V in speeds]
        assert e.best_range_m >= max(dist) * (1 - 1e-9)
        assert e.best_range_power_W > e.hover_power_W
        assert e.energy_per_km_J == pytest.approx(1e6 * e.best_range_power_W
                                                  / (1000 * e.best_range_speed_m_s))


@fast
def test_with_a_speed_bound_the_range_optimum_is_interior():
    """A bound below the fastest level flight caps the cruise: the range's optimum is then
    at the bound; without one it is where P/V is least (here the fastest flight)."""
    v = _on_4s(get_vehicle("phantom2"))
    capped = dataclasses.replace(v, state_bounds=(("vx", -10.0, 10.0),))
    e = endurance(capped)
    assert e.max_speed_m_s == pytest.approx(10.0)
    assert e.best_range_speed_m_s == pytest.approx(10.0, rel=1e-4)
    assert e.best_range_m < endurance(v).best_range_m


@fast
def test_range_and_hover_time_fall_with_the_reserve_and_the_payload():
    v = _on_4s(get_vehicle("phantom2"))
    runs = [endurance(v, reserve_pct=r) for r in (0.0, 10.0, 30.0, 60.0, 90.0)]
    # a reserve below the charge where the pack stops driving the motors (4S: 2.71 km at
    # 15.7 m/s, ended by the motors' voltage for 0 and 10 %) leaves the range as it is
    assert all(b.best_range_m < a.best_range_m if b.ended_by == "reserve" else
               b.best_range_m == pytest.approx(a.best_range_m, rel=1e-9)
               for a, b in zip(runs, runs[1:]))
    assert [r.ended_by for r in runs[:2]] == ["motors' voltage"] * 2
    assert all(b.hover_time_s < a.hover_time_s for a, b in zip(runs, runs[1:]))
    heavy = endurance(v, payload_kg=0.2)
    assert heavy.hover_power_W > runs[0].hover_power_W
    assert heavy.hover_time_s < runs[0].hover_time_s


@fast
def test_no_drag_has_no_range_optimum_and_says_so():
    import dataclasses
    still = dataclasses.replace(get_vehicle("crazyflie21"), reference_drag=(0.0, 0.0, 0.0))
    e = endurance(still)
    assert e.best_range_m is None and e.energy_per_km_J is None
    assert any("range is unbounded" in n for n in e.notes)
    assert e.reference["flight_time_min"] == 7.0 and "Bitcraze" in e.reference["source"]
    from drake_energy.problems import max_range_problem
    with pytest.raises(InputError, match="no drag"):
        max_range_problem(still)


@fast
def test_the_crazyflie_preset_has_foersters_drag_and_a_range(capsys):
    # the preset had no drag, so its range was unbounded and --max-range refused
    v = get_vehicle("crazyflie21")
    assert v.reference_drag == CF_DRAG and not any(v.drag)  # the plan's own drag stays 0
    # Förster's K_aero times the hover's rotor speeds over the mass gives the file's numbers
    assert 9.1785e-7 * 4 * v.hover_speed_exact / v.m == pytest.approx(CF_DRAG[0], abs=1e-4)
    assert 10.311e-7 * 4 * v.hover_speed_exact / v.m == pytest.approx(CF_DRAG[2], abs=1e-4)
    e = endurance(v)
    assert e.drag_1_s == CF_DRAG and e.best_range_m is not None and e.best_range_m > 0
    from drake_energy.problems import max_range_problem
    assert max_range_problem(v, reserve_pct=90.0).vehicle.drag == CF_DRAG


@fast
@pytest.mark.parametrize("name", ["crazyflie21", "phantom2"])
def test_endurance_warns_where_its_speeds_leave_the_model(name, capsys, tmp_path):
    # Beyond the rotors' hover induced velocity the static thrust-stand power (no
    # translational lift) plus linear drag is no longer what the rotors draw: the
    # best-range speeds (49 and 28 m/s) are far beyond it (3.9 and 5.4 m/s), said so.
    v = _on_4s(get_vehicle(name)) if name == "phantom2" else get_vehicle(name)
    cli_name = _phantom2_4s_file(tmp_path) if name == "phantom2" else name
    from drake_energy.performance.endurance import hover_induced_velocity, rotor_radius
    r = rotor_radius(v)
    thrust = v.m * v.g / 4
    v_h = hover_induced_velocity(v)
    assert v_h == pytest.approx(math.sqrt(thrust / (2 * 1.225 * math.pi * r * r)), rel=0.01)
    assert 2.0 < v_h < 8.0  # a small rotor's induced velocity in hover
    e = endurance(v)
    assert e.model_valid_speed_m_s == v_h and e.best_range_speed_m_s > v_h
    assert len(e.warnings) == 1 and "hover induced velocity" in e.warnings[0]
    assert "--power-model forward-flight" in e.warnings[0]
    assert main(["endurance", "--vehicle", cli_name]) == 0
    out = capsys.readouterr().out
    assert out.count("warning: best range") == 1
    assert main(["endurance", "--vehicle", cli_name, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["warnings"] == list(e.warnings) and d["model_valid_speed_m_s"] == v_h


@fast
def test_a_forward_flight_vehicle_has_no_static_model_warning(capsys):
    # the m100 flies the forward-flight rotor model (translational lift, CdA drag): the
    # static model's validity warning, pointing at --power-model forward-flight, is not its
    assert endurance(get_vehicle("m100")).warnings == ()
    assert main(["endurance", "--vehicle", "m100"]) == 0
    assert "warning:" not in capsys.readouterr().out


@fast
def test_endurance_json_has_the_keys(capsys, tmp_path):
    assert main(["endurance", "--vehicle", _phantom2_4s_file(tmp_path), "--reserve", "20",
                 "--json"]) == 0
    out = capsys.readouterr().out
    assert len(out.strip().splitlines()) == 1
    d = json.loads(out)
    for key in ("hover_time_s", "hover_power_W", "best_endurance_speed_m_s",
                "best_endurance_time_s", "best_range_speed_m_s", "best_range_m",
                "energy_per_min_J", "charge_per_min_As", "energy_per_km_J",
                "charge_per_km_As", "reference", "battery_model"):
        assert key in d, key
    assert d["reference"]["flight_time_min"] == 25.0  # DJI's figure, its [reference]
    assert d["reserve_pct"] == 20.0 and "equivalent circuit" in d["battery_model"]
    assert d["charge_per_min_As"] > 0 and math.isfinite(d["best_range_m"])


@fast
def test_endurance_table_prints(capsys):
    assert main(["endurance", "--vehicle", "crazyflie21", "--drag", *map(str, CF_DRAG)]) == 0
    out = capsys.readouterr().out
    assert "hover" in out and "best range" in out and "7 min (Bitcraze" in out


@fast
@pytest.mark.parametrize("args, message", [
    (["--vehicle", "q1"], "vehicle 'q1' has no battery"),
    (["--payload", "-1"], "the payload (--payload) must be >= 0 kg"),
    (["--reserve", "100"], "must be a percentage in [0, 100)"),
    (["--reserve", "-5"], "must be a percentage in [0, 100)"),
    (["--vehicle", "phantom2", "--payload", "5"],
     "cannot lift 5 kg: its full thrust (16.8 N) lifts at most 0.413 kg"),
    (["--vehicle", "planar-morbidi2021"], "flies the planar model"),
    (["--vehicle", "phantom2", "--drag", "0", "0", "0"], "--drag needs three coefficients >= 0"),
])
def test_endurance_refusals_are_one_line(args, message, capsys):
    assert main(["endurance", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert len(message_lines(err)) == 1


@fast
def test_max_payload_is_where_full_thrust_meets_the_weight():
    v = get_vehicle("phantom2")
    m = max_payload(v)
    heavy = v.with_mass(v.m + m)
    assert v.n_rotors * v.kappa_b * v.w_max**2 == pytest.approx(heavy.m * v.g)
    assert dyn.rotor_power(v.w_max, 0.0, v.energy) > 0


def test_max_range_flies_farther_than_nothing_and_no_farther_than_steady_flight():
    """A real max-range solve on a tenth of a 4S Phantom 2 pack (reserve 90 %), along 30
    degrees: the replay's energy within the budget, the end on the heading's line, hover at
    both ends; its range below the steady best-range flight on the same energy (it must
    speed up and stop) but not far below it.  At w_max, reached in bursts of rotor
    acceleration, its motors need more than the pack's voltage (22.9 V against 16.5 V
    along 0 degrees): not a success, by the rule of every flight on the pack.  With
    --headroom 10 the slower flight is within the pack's voltage and verified."""
    from drake_energy import SolveOptions, solve
    from drake_energy.problems import max_range_problem
    v = _on_4s(get_vehicle("phantom2"))
    p = max_range_problem(v, heading_rad=math.radians(30.0), reserve_pct=90.0)
    assert p.vehicle.drag == (0.3, 0.3, 0.3)  # its reference drag: the plan has none
    r = solve(p, SolveOptions(knots=41))
    rep = r.verification
    failed = {k for k, ok in rep["checks"].items() if not ok}
    assert r.solver_converged and failed == {"motor_voltage"}, (r.solver_status, failed)
    assert not r.success and rep["motor_voltage_over_pack_V"] > 1.0  # volts, not noise
    assert rep["max_motor_voltage_V"] > v.battery.cells * 4.2  # above a full pack's OCV
    assert rep["energy_spent_J"] == pytest.approx(p.time.energy_J, rel=2e-3)  # all of it
    end = r.x[-1, [0, 2]]
    assert math.degrees(math.atan2(end[1], end[0])) == pytest.approx(30.0, abs=1e-3)
    assert np.linalg.norm(r.x[-1, [1, 3, 5]]) < 1e-6  # at rest at the end
    steady = endurance(p.vehicle, reserve_pct=90.0)
    cruise = p.time.energy_J * steady.best_range_speed_m_s / steady.best_range_power_W
    assert 0.5 * cruise < rep["range_m"] < cruise
    # the open-loop replay drifts with the flight's length (reported, not checked): 250.2
    # against 248.0 m on the 3S pack's 23.3 kJ, 378.1 against 373.3 m (1.3 %) on 4S's 31 kJ
    assert rep["range_replay_m"] == pytest.approx(rep["range_m"], rel=0.025)
    slower = solve(max_range_problem(v, heading_rad=math.radians(30.0), reserve_pct=90.0,
                                     headroom=0.1), SolveOptions(knots=41))
    assert slower.success, slower.verification["checks"]
    assert slower.verification["motor_voltage_over_pack_V"] < 0  # 1.4 V to spare
    assert 0.3 * cruise < slower.verification["range_m"] < rep["range_m"]


def test_the_full_pack_farthest_flight_converges_within_an_iteration_budget():
    """The farthest flight of a Phantom 2 on a whole 4S pack (250 kJ: the steady best-range
    discharge, which ends where the pack stops driving its motors) on 31 knots converges
    within 300 IPOPT iterations (44 measured; 34 on the 3S pack its motors cannot hover on).
    Its cruise guess is on a mesh dense on the ramps; when the guess's knots were sampled
    at even times on that mesh (90 m of position defects at the start) it ran to the
    3000-iteration limit."""
    from drake_energy import SolveOptions, solve
    from drake_energy.problems import max_range_problem
    p = max_range_problem(_on_4s(get_vehicle("phantom2")))
    r = solve(p, SolveOptions(knots=31, max_knots=31, max_iterations=300), verify=False)
    assert r.solver_converged, (r.solver_status, r.iterations)
    assert r.energy_J == pytest.approx(p.time.energy_J, rel=1e-6)  # the whole budget
    # the OCP does not bound the motors' voltage (its verification checks it): it cruises
    # at the fastest level flight, so its range is that cruise's on the budget, less the
    # speeding up and the stop (3958 m against 4107 m measured)
    steady = endurance(p.vehicle)
    top = trim(p.vehicle, steady.max_speed_m_s, steady.drag_1_s)
    cruise = p.time.energy_J * steady.max_speed_m_s / top.power_W
    along = float(r.x[-1, 0])
    assert 0.9 * cruise < along < cruise


@fast
def test_a_guess_on_an_uneven_mesh_puts_each_knot_at_its_own_time():
    """The cruise mesh is dense on the ramps; each knot's guessed state is the guess at
    that knot's time (Drake's SetInitialTrajectory alone samples even times)."""
    from dataclasses import replace
    from drake_energy.problems import max_range_problem
    from drake_energy.transcription import (SolveOptions, Transcription, cruise_guess,
                                            cruise_mesh)
    p = max_range_problem(_on_4s(get_vehicle("phantom2")))
    mesh = cruise_mesh(p, 11)
    assert np.ptp(mesh) > 0.01  # uneven
    tr = Transcription(p, replace(SolveOptions(knots=11), mesh=mesh))
    tf = p.tf_guess()
    t, x, _ = cruise_guess(p, tf)
    tr.set_initial_guess(t, x, _)
    times = tf * np.concatenate([[0.0], np.cumsum(mesh)])
    got = np.array([tr.prog.GetInitialGuess(tr.mt.state(k))[0] for k in range(11)])
    np.testing.assert_allclose(got, np.interp(times, t, x[:, 0]), atol=1e-6 * tf * 30)
    h = [tr.prog.GetInitialGuess(tr.mt.time_step(k)[0]) for k in range(10)]
    np.testing.assert_allclose(h, tf * np.asarray(mesh), rtol=1e-12)


@fast
def test_a_free_end_is_not_measured_from_the_goal_in_the_summary():
    # a max-range problem's goal is its guess's end (the end is free along the heading):
    # the summary names it so, and the verification's end is on the states imposed there
    from drake_energy import Result
    from drake_energy.cli.report import summary
    r = Result.load(Path(__file__).parent / "data" / "result-before-type-keys.json")
    fixed = summary(r).splitlines()
    assert "goal [1.0, 0.5, 1.0] m" in fixed[0] and "end 0.0e+00 m from the goal" in fixed[4]
    r.problem["kind"] = "max_range"  # the same flight's lines, read as a free end
    free = summary(r).splitlines()
    assert "guess's end [1.0, 0.5, 1.0] m (x, y free)" in free[0] and "goal" not in free[0]
    assert "end 0.0e+00 m from the imposed end (x, y free)" in free[4]
    assert "from the goal" not in summary(r)


@fast
@pytest.mark.parametrize("args, message", [
    (["--max-range", "--goal", "1", "2", "3"], "--goal does not apply to --max-range"),
    (["--heading", "30"], "--heading is for --max-range"),
    (["--max-range", "--vehicle", "q1"], "vehicle 'q1' has no battery"),
    (["--max-range", "--reserve", "100"], "(--reserve) must be in [0, 100)"),
    (["--max-range", "--vehicle", "planar-morbidi2021"], "--max-range does not apply"),
    (["--max-range", "--vehicle", "m100"], "'m100' has drag (its [forward_flight] CdA"),
])
def test_max_range_refusals_are_one_line(args, message, capsys):
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert len(message_lines(err)) == 1


@fast
@pytest.mark.parametrize("args", [["solve", "--reserve", "20"],
                                  ["solve", "--max-range", "--reserve", "20"],
                                  ["endurance", "--vehicle", "phantom2", "--reserve", "20"],
                                  ["endurance", "--vehicle", "phantom2", "--json"]])
def test_a_pack_the_motors_cannot_hover_on_is_refused_by_every_command(args, capsys):
    # (endurance's own default, m100, flies on its pack: test_the_default_endurance_runs)
    # The Phantom 2's morbidi2016 motors need 14.11 V in hover (e = R i + K_E w), its full
    # 3S pack gives 12.59 V under that load: solve --reserve refused it, while --max-range
    # planned (success True) and endurance reported flights on the same pack.  One rule now.
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(message_lines(err)) == 1 and "Traceback" not in err, err
    assert "cannot hover on its pack: its motors need 14.11 V in hover" in err
    assert "1.53 V more than the pack's 12.59 V" in err and "at least 4 cells" in err


@fast
def test_the_pack_check_reads_the_payload_and_passes_a_pack_that_hovers():
    from drake_energy.performance.endurance import check_pack_hovers, hover_motor_voltage
    v = get_vehicle("phantom2")
    e0 = hover_motor_voltage(v)
    assert e0 == pytest.approx(14.11, abs=0.005)
    heavy = _on_4s(v).with_mass(v.m + 0.3)
    assert hover_motor_voltage(heavy) > e0  # a faster hover needs more voltage
    check_pack_hovers(_on_4s(v))  # 16.8 V full: passes
    with pytest.raises(InputError, match="cannot hover on its pack"):
        check_pack_hovers(v)
    assert hover_motor_voltage(get_vehicle("crazyflie21")) is None  # no motor constants


@fast
def test_track_says_before_flying_that_a_farthest_flight_needs_headroom():
    # The farthest flight cruises with every rotor at w_max: tracked as planned it left the
    # 1 m tube by 252 m (the 41-knot reserve-90 plan, 80 % of it riding the limit); with
    # --headroom 10 it was flown to 0.2 cm.  track's line before the flight names the flag.
    from drake_energy import SolveOptions, solve
    from drake_energy.flight.tracking import RIDES_SHARE, limit_share, limit_warning
    from drake_energy.problems import max_range_problem
    v = _on_4s(get_vehicle("phantom2"))
    runs = {}
    for headroom in (0.0, 0.1):
        p = max_range_problem(v, reserve_pct=95.0, headroom=headroom)
        r = solve(p, SolveOptions(knots=21, max_knots=21), verify=False)
        assert r.solver_converged, (headroom, r.solver_status)
        runs[headroom] = r
    assert limit_share(runs[0.0], v.w_max) > 2 * RIDES_SHARE  # 46 % measured
    line = limit_warning(runs[0.0])
    assert line is not None and line.endswith("re-plan with --headroom 10"), line
    assert limit_share(runs[0.1], v.w_max) == 0.0 and limit_warning(runs[0.1]) is None


@fast
def test_a_steady_flight_ends_where_the_pack_stops_driving_its_motors():
    # The pack rule along the discharge: on 4S the Phantom 2's motors need 16.15 V at w_max
    # (the fastest level flight) and 14.11 V in hover, the pack falls from 16.78 V to 13.08 V;
    # the steady flights ended at the 12 V cut-off, the best range at w_max (4.76 km).  Now
    # each speed's flight ends where the terminal voltage meets what its motors need.
    from drake_energy.performance.endurance import motor_floor
    v = _on_4s(get_vehicle("phantom2"))
    e = endurance(v)
    best = trim(v, e.best_range_speed_m_s, e.drag_1_s)
    floor = motor_floor(v, best.rotor_speed_rad_s)
    assert e.ended_by == "motors' voltage" and e.min_voltage_V == pytest.approx(floor, rel=1e-6)
    assert motor_floor(v, v.w_max) == pytest.approx(16.15, abs=0.01)
    assert e.best_range_speed_m_s < 0.9 * e.max_speed_m_s  # no longer the fastest flight
    assert motor_floor(v, v.hover_speed_exact) == pytest.approx(14.11, abs=0.01)
    assert motor_floor(get_vehicle("crazyflie21"), 2000.0) is None  # no motor constants


@fast
def test_the_default_endurance_runs(capsys):
    # `drake-energy endurance` alone exited 2 once the pack rule reached it (its default was
    # the Phantom 2, whose motors its own pack cannot drive): the default is a vehicle it flies.
    assert main(["endurance"]) == 0
    out = capsys.readouterr().out
    assert "m100" in out and "hover" in out
