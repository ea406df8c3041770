"""The sagging battery: the equivalent circuit's equations, the vehicle file's [battery]."""

import casadi as ca
import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Evaluate, Expression, Variable

from drake_energy import InputError, phantom2
from drake_energy.models import dynamics as dyn
from drake_energy.vehicles.params import LIPO_OCV_CELL_V, LIPO_OCV_SOC, Battery
from drake_energy.vehicles.files import vehicle_from_dict

fast = pytest.mark.fast

# A plausible 3S 5200 mAh pack for the tests only (such packs measure 15..30 mOhm DC).
SAG = Battery(R_internal=0.02, R1=0.01, C1=3000.0)


@fast
def test_phantom2_pack_is_3s_and_keeps_the_kibam_numbers():
    b = phantom2().battery
    assert b.cells == 3 and b.R_internal == 0 and not b.has_rc and b.soc0 == 1.0
    assert b.energy_J == pytest.approx(11.1 * 18720.0)


@fast
def test_ocv_curve_follows_the_cited_chart():
    b = Battery()
    soc = np.asarray(LIPO_OCV_SOC)
    err = dyn.battery_ocv(b, soc) / 3 - np.asarray(LIPO_OCV_CELL_V)
    assert np.max(np.abs(err)) < 0.015  # the fit: 11 mV worst, the chart's 10 mV resolution
    fine = np.linspace(0, 1, 2001)
    assert np.all(np.diff(dyn.battery_ocv(b, fine)) > 0)  # monotone: no wiggle to exploit


@fast
def test_zero_resistance_current_is_power_over_voltage_exactly():
    b = Battery()
    for soc, p in [(1.0, 150.0), (0.37, 1312.0), (0.05, 1.0)]:
        assert dyn.pack_current(b, soc, p) == p / dyn.battery_ocv(b, soc)


@fast
def test_current_times_terminal_voltage_is_the_power():
    for soc, p, vrc in [(0.9, 300.0, 0.0), (0.5, 1312.0, 0.2), (0.2, 40.0, 0.05)]:
        i = dyn.pack_current(SAG, soc, p, vrc)
        v = dyn.terminal_voltage(SAG, soc, i, vrc)
        assert i * v == pytest.approx(p, rel=1e-12)
        assert v > (dyn.battery_ocv(SAG, soc) - vrc) / 2  # the low root: above max power
    pmax = dyn.battery_max_power(SAG, 0.5)
    assert np.isnan(dyn.pack_current(SAG, 0.5, 1.01 * pmax))


@fast
def test_the_equations_take_every_scalar_type():
    soc, p, vrc = 0.6, 500.0, 0.1
    ref = dyn.pack_current(SAG, soc, p, vrc)
    s = Variable("s")
    e = dyn.pack_current(SAG, Expression(s), p, vrc)
    assert Evaluate(np.array([e]), {s: soc})[0, 0] == pytest.approx(ref, rel=1e-13)
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [dyn.pack_current(SAG, x, p, vrc)])
    assert float(f(soc)) == pytest.approx(ref, rel=1e-13)
    ad = dyn.pack_current(SAG, AutoDiffXd(soc, [1.0]), p, vrc)
    h = 1e-6
    fd = (dyn.pack_current(SAG, soc + h, p, vrc) - dyn.pack_current(SAG, soc - h, p, vrc)) / 2 / h
    assert ad.derivatives()[0] == pytest.approx(fd, rel=1e-6)
    hess = ca.Function("h", [x], [ca.hessian(dyn.battery_ocv(SAG, x), x)[0]])
    assert np.isfinite(float(hess(0.0))) and np.isfinite(float(hess(1.0)))


@fast
def test_soc_rate_integrates_to_the_charge():
    # 200 W for 60 s through the sagging pack, Euler with small steps: the state of
    # charge falls by the charge drawn over C, and the RC voltage settles towards I R1.
    soc, vrc, q, e, dt = 1.0, 0.0, 0.0, 0.0, 0.01
    for _ in range(6000):
        i = dyn.pack_current(SAG, soc, 200.0, vrc)
        dsoc, dv = dyn.battery_rates(SAG, soc, vrc, i)
        e += dt * i * dyn.terminal_voltage(SAG, soc, i, vrc)
        soc, vrc, q = soc + dt * dsoc, vrc + dt * dv, q + dt * i
    assert (1.0 - soc) * SAG.C == pytest.approx(q, rel=1e-12)
    assert e == pytest.approx(200.0 * 60, rel=1e-12)
    assert 60 * 200 / 12.6 < q < 60 * 200 / 11.5
    tau = SAG.R1 * SAG.C1
    assert vrc == pytest.approx(i * SAG.R1 * (1 - np.exp(-60 / tau)), rel=0.02)


PACK = dict(capacity_As=18720.0, voltage=11.1)


def _file(**battery):
    from drake_energy.vehicles.files import preset_path
    import tomllib
    doc = tomllib.loads(preset_path("phantom2").read_text())
    doc["battery"] = {**PACK, **battery}
    return vehicle_from_dict(doc, file="v.toml")


@fast
def test_vehicle_file_reads_the_circuit():
    b = _file(cells=3, R_internal=0.02, R1=0.01, C1=3000.0, soc0=0.8).battery
    assert (b.cells, b.R_internal, b.R1, b.C1, b.soc0) == (3, 0.02, 0.01, 3000.0, 0.8)
    assert _file().battery == Battery(C=18720.0, voltage=11.1)


@fast
@pytest.mark.parametrize("bad, word", [(dict(R_internal=-1.0), "R_internal"),
                                       (dict(R1=0.02), "R1"), (dict(soc0=80.0), "soc0"),
                                       (dict(cells=0), "cells"), (dict(cells=2.5), "cells"),
                                       (dict(Rint=0.1), "Rint")])
def test_vehicle_file_refuses_a_bad_circuit(bad, word):
    with pytest.raises(InputError, match=word):
        _file(**bad)


@fast
def test_leaf_system_follows_the_core_equations():
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from drake_energy.problems.battery import pack_flight
    from drake_energy.models.systems import EquivalentCircuit, PackState
    b = Battery(R_internal=0.02, R1=0.01, C1=3000.0, soc0=0.9)
    builder = DiagramBuilder()
    cell = builder.AddSystem(EquivalentCircuit(b))
    src = builder.AddSystem(ConstantVectorSource([400.0]))
    builder.Connect(src.get_output_port(0), cell.get_input_port(0))
    sim = Simulator(builder.Build())
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.AdvanceTo(120.0)
    ctx = cell.GetMyContextFromRoot(sim.get_context())
    x = PackState(ctx.get_continuous_state_vector().CopyToVector())
    t = np.linspace(0, 120, 1201)
    ref = pack_flight(b, t, np.full_like(t, 400.0))
    assert x.soc == pytest.approx(ref["soc"][-1], abs=1e-9)
    assert x.v_rc == pytest.approx(ref["v_rc"][-1], rel=1e-6)
    v = cell.GetOutputPort("terminal_voltage").Eval(ctx)[0]
    i = cell.GetOutputPort("current").Eval(ctx)[0]
    assert v * i == pytest.approx(400.0, rel=1e-12)
    assert v == pytest.approx(ref["voltage"][-1], rel=1e-7)
    # scalar-convertible: the symbolic copy keeps the pack
    sym = cell.ToSymbolic()
    assert sym.battery == b
    assert ref["charge_drawn_As"] == pytest.approx((0.9 - x.soc) * b.C, rel=1e-6)


@fast
def test_flight_diagram_carries_the_circuit_beside_the_kibam():
    from drake_energy.models.systems import build_flight_diagram
    v = phantom2()
    diagram, parts = build_flight_diagram(v, battery=SAG)
    assert parts["circuit"] is not None and parts["battery"] is not None
    for name in ("pack_state", "terminal_voltage", "pack_current", "charge"):
        diagram.GetOutputPort(name)


@fast
def test_charge_needed_inverts_the_ocv_integral():
    from drake_energy.problems.battery import charge_needed
    b = Battery()
    q = charge_needed(b, 20000.0)
    # 20 kJ from a full 3S pack at 12.2..12.6 V: between E / 12.6 and E / 12.2
    assert 20000 / 12.6 < q < 20000 / 12.2
    assert charge_needed(b, 1e7) == float("inf")


# -- planned flights ------------------------------------------------------------------

# The Phantom 2 with a sagging pack (test vehicle, not the preset): 20 mOhm series and a
# 5 mOhm / 2000 F pair (10 s), plausible for a 5200 mAh LiPo; 4S, because morbidi2016's
# motor needs 14.1 V in hover, more than a full 3S pack gives (12.6 V), which is refused.
SAGGING_PACK = "\ncells = 4\nR_internal = 0.02\nR1 = 0.005\nC1 = 2000.0\n"


@pytest.fixture(scope="module")
def sagging_phantom(tmp_path_factory):
    from drake_energy.vehicles.files import preset_path
    text = preset_path("phantom2").read_text()
    text = text.replace("k_F = 4.5e-5                # well-to-well rate [1/s]\n",
                        "k_F = 4.5e-5                # well-to-well rate [1/s]" + SAGGING_PACK)
    text = text.replace("voltage = 11.1 ", "voltage = 14.8 ")  # 4S nominal
    assert "R_internal" in text and "voltage = 14.8" in text
    path = tmp_path_factory.mktemp("vehicle") / "phantom2-sag.toml"
    path.write_text(text)
    return path


def _problem(vehicle_file, tf=8.0, **plan):
    from drake_energy.problems import FixedTime, Problem
    from drake_energy.problems.battery import BatteryPlan
    from drake_energy.vehicles.files import load_vehicle
    return Problem(vehicle=load_vehicle(vehicle_file), goal=(2.0, 1.0, 1.5),
                   time=FixedTime(tf), battery=BatteryPlan(**plan))


@pytest.fixture(scope="module")
def reserve_flight(sagging_phantom):
    from drake_energy.pipeline import SolveOptions, solve
    p = _problem(sagging_phantom, reserve=0.88, min_voltage_V=14.0, soc0=0.95)
    return p, solve(p, SolveOptions(knots=41))


def test_a_planned_flight_keeps_its_reserve_on_the_replay(reserve_flight):
    p, r = reserve_flight
    assert r.success, r.verification.get("checks")
    checks = r.verification["checks"]
    for name in ("battery_charge", "reserve_interpolant", "reserve_replay",
                 "min_voltage_interpolant", "min_voltage_replay", "motor_voltage"):
        assert checks[name], name
    b = r.battery
    # 8 s at ~1.3 kW from a 95 % pack: ~10.5 kJ, some 900 A s of its 18720
    assert b["start_soc_pct"] == 95.0
    assert 88.0 <= b["final_soc_pct"] < 95.0
    assert b["charge_drawn_As"] == pytest.approx((95.0 - b["final_soc_pct"]) / 100 * 18720,
                                                 rel=1e-9)
    assert b["min_voltage_V"] >= 14.0 - 1e-3 and b["min_voltage_V"] < 15.0  # it sags
    # the motors' voltage stays below the pack's (measured: 14.34 V against 14.43 V at most)
    assert b["max_motor_voltage_V"] > 14.1 and b["motor_voltage_over_pack_V"] < 0
    # the cells give the motors' energy plus their own losses (I^2 R > 0)
    assert b["battery_energy_J"] > b["motor_energy_J"] * 1.05
    assert b["plan_charge_drawn_As"] == pytest.approx(b["charge_drawn_As"], rel=2e-3)


def test_the_battery_block_is_saved_and_loaded(reserve_flight, tmp_path):
    from drake_energy import Result
    _, r = reserve_flight
    r.save(tmp_path / "r.json")
    back = Result.load(tmp_path / "r.json")
    assert back.battery == pytest.approx(r.battery)
    from drake_energy.cli.report import summary
    text = summary(back)
    assert "lowest" in text and "A s drawn" in text


def test_a_flight_breaking_the_reserve_fails_its_check(reserve_flight):
    from dataclasses import replace

    from drake_energy.problems.battery import BatteryPlan, Reserve
    from drake_energy.verification.verify import Tolerances, verify_result
    p, r = reserve_flight
    # the same flight judged against a reserve above what it left
    left = r.battery["final_soc_pct"] / 100
    strict = replace(p, battery=BatteryPlan(reserve=left + 0.01, soc0=0.95))
    assert any(isinstance(t, Reserve) for t in strict.terms)
    r2 = type(r).from_dict(r.to_dict())
    verify_result(r2, strict, Tolerances())
    assert not r2.verification["checks"]["reserve_replay"]
    assert not r2.success


def test_a_flight_that_cannot_keep_its_reserve_is_refused_with_both_numbers(
        sagging_phantom):
    from drake_energy.pipeline import SolveOptions, solve
    p = _problem(sagging_phantom, tf=30.0, reserve=0.9, soc0=0.95)
    with pytest.raises(InputError, match=r"cannot keep its reserve: it needs at least "
                                         r"[0-9.]+ % .*--reserve is 90 %") as e:
        solve(p, SolveOptions(knots=41))
    needed = float(str(e.value).split("at least ")[1].split(" %")[0])
    # 30 s at ~1.3 kW: ~39 kJ, some 2400 A s at the 4S cells' ~16.2 V, 12.8 % of 18720 A s,
    # and more through the 20 mOhm (measured: 13.8 %)
    assert 12.8 < needed < 16.0
    with pytest.raises(InputError, match="sags to .* V in hover at the start"):
        _problem(sagging_phantom, min_voltage_V=15.5)


def test_a_flight_whose_motors_need_more_than_the_pack_gives_fails(reserve_flight,
                                                                   sagging_phantom, capsys):
    """Phantom 2 flights with --reserve noted that the motors need 1.9 V more than the pack
    gives and ended "success True" (issue 40, Why 6): the motors' voltage above the pack's
    terminal voltage fails the check, and a pack that cannot even hover is refused."""
    from dataclasses import replace

    from drake_energy.cli import main
    from drake_energy.problems.battery import BatteryPlan
    from drake_energy.verification.verify import Tolerances, verify_result
    p, r = reserve_flight
    # the same flight from 80 %: the pack holds the hover (14.25 V for 14.11 V) but sags
    # below what the climb's motors need
    low = replace(p, battery=BatteryPlan(soc0=0.8))
    r2 = type(r).from_dict(r.to_dict())
    verify_result(r2, low, Tolerances())
    v = r2.verification
    assert v["motor_voltage_over_pack_V"] > 0.05 and not v["checks"]["motor_voltage"]
    assert not r2.success
    # from 75 % not even the hover: refused before the solve, with the numbers
    with pytest.raises(InputError, match=r"its motors need 14.11 V in hover .* more than the "
                                         r"pack's 14.06 V under the hover load at 75 %"):
        replace(p, battery=BatteryPlan(soc0=0.75))
    # the preset's 3S pack: every flight with the battery in the plan is refused
    assert main(["solve", "--reserve", "20", "--goal", "1", "0", "1", "--tf", "3",
                 "--knots", "11"]) == 2
    err = capsys.readouterr().err
    assert ("vehicle 'phantom2' cannot hover on its pack: its motors need 14.11 V in hover "
            "(e = R i + K_E w), 1.53 V more than the pack's 12.59 V") in err, err
    assert "a pack of at least 4 cells" in err


def test_minimum_charge_differs_from_minimum_energy(sagging_phantom):
    from drake_energy.pipeline import SolveOptions, solve
    energy = solve(_problem(sagging_phantom, soc0=0.95), SolveOptions(knots=41))
    charge = solve(_problem(sagging_phantom, soc0=0.95, objective="battery-charge"),
                   SolveOptions(knots=41))
    assert energy.success and charge.success, (charge.verification.get("checks"))
    qe, qc = energy.battery["charge_drawn_As"], charge.battery["charge_drawn_As"]
    assert qc <= qe * (1 + 1e-6)  # not more charge
    assert charge.energy_J >= energy.energy_J * (1 - 1e-6)  # not less motor energy
    assert np.max(np.abs(charge.x - energy.x)) > 1e-3  # another flight


@fast
@pytest.mark.parametrize("args, message", [
    (["--reserve", "150"], "--reserve) must be in [0, 100) %"),
    (["--battery-soc", "0"], "--battery-soc) must be in (0, 100] %"),
    (["--min-voltage", "13"], "not below the pack's open-circuit 12.59 V"),
    (["--minimize", "battery-charge", "--min-time"], "--minimize battery-charge replaces"),
    (["--vehicle", "q1", "--reserve", "20"], "vehicle 'q1' has no [battery]"),
])
def test_bad_battery_flags_get_one_line(args, message, capsys):
    from conftest import message_lines

    from drake_energy.cli import main
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert len(message_lines(err)) == 1


def test_crazyflie_keeps_a_20_percent_reserve_on_the_replay():
    # issue 27 "Done when": a planned Crazyflie flight with --reserve 20 verifies its state
    # of charge and voltage on the replay; one that cannot keep it is refused.
    from drake_energy.pipeline import SolveOptions, solve
    from drake_energy.problems import FixedTime, Problem
    from drake_energy.problems.battery import BatteryPlan
    from drake_energy.vehicles.files import get_vehicle
    v = get_vehicle("crazyflie21")
    assert v.battery.R_internal > 0 and v.battery.cells == 1
    p = Problem(vehicle=v, goal=(1.0, 0.5, 1.0), time=FixedTime(6.0),
                battery=BatteryPlan(reserve=0.2, min_voltage_V=3.0, soc0=0.3))
    r = solve(p, SolveOptions(knots=41))
    assert r.success, r.verification.get("checks")
    assert r.verification["checks"]["reserve_replay"]
    assert r.verification["checks"]["min_voltage_replay"]
    assert 20.0 <= r.battery["final_soc_pct"] < 30.0
    assert 3.0 <= r.battery["min_voltage_V"] < 3.8
    # six times longer from 25 %: refused, naming both numbers
    far = Problem(vehicle=v, goal=(1.0, 0.5, 1.0), time=FixedTime(60.0),
                  battery=BatteryPlan(reserve=0.2, soc0=0.25))
    with pytest.raises(InputError, match=r"needs at least [0-9.]+ % .*--reserve is 20 %"):
        solve(far, SolveOptions(knots=41))


@fast
def test_the_battery_study_fails_a_flight_whose_motors_need_more_than_its_pack(
        tmp_path, capsys):
    """``solve --battery`` runs the pack beside the flight, so it holds the pack's rule all
    along, not only in hover (issue 40): the docs' 4S Phantom 2 from half charge (15.3 V
    at the lowest) hovers, but the 2.5 s climb's motors need 16.5 V at full speed: the
    check motor_voltage fails, the result is no success (exit 1, said in one line)."""
    import json
    from pathlib import Path

    from drake_energy.cli import main
    four = Path(__file__).resolve().parents[1] / "docs" / "examples" / "phantom2-4s.toml"
    half = tmp_path / "half.toml"
    half.write_text(four.read_text().replace("k_F = 4.5e-5", "soc0 = 0.5\nk_F = 4.5e-5", 1))
    out = tmp_path / "r.json"
    argv = ["solve", "--battery", "--goal", "0", "0", "6", "--tf", "2.5", "--knots", "21"]
    assert main([*argv, "--vehicle", str(half), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "not flyable on its pack: the motors need up to 16.52 V" in captured.err
    assert "verification   FAILED" in captured.out and "motor_voltage" in captured.out
    d = json.loads(out.read_text())
    assert not d["success"] and d["verification"]["checks"]["motor_voltage"] is False
    assert d["battery"]["motor_voltage_over_pack_V"] == pytest.approx(1.18, abs=0.02)
    # the full pack gives the 16.5 V (16.75 V at the lowest): the same flight passes
    assert main([*argv, "--vehicle", str(four), "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["success"] and d["verification"]["checks"]["motor_voltage"] is True


MY_QUAD = "docs/examples/my_quad.toml"


@pytest.mark.parametrize("vehicle, flags", [
    ("crazyflie21", ["--goal", "2", "0", "1", "--tf", "4", "--reserve", "1"]),
    (MY_QUAD, ["--goal", "2", "1", "1.5", "--tf", "8", "--battery-soc", "95",
               "--reserve", "85", "--min-voltage", "14"])])
def test_an_undisturbed_tracked_flight_draws_the_plans_charge(vehicle, flags, tmp_path,
                                                              capsys):
    """``track`` runs the pack of the flight it flew through the computation ``solve``'s
    replay uses (``problems.battery.flown_pack``): undisturbed, the charge, least voltage
    and cells' energy are the plan's, to within what the tracked energy differs from the
    planned (the trial's Crazyflie: 7.9 A s tracked against 7.1 planned, the avionics
    counted twice; a vehicle file's plan from 95 %: no battery line at all)."""
    import json
    from pathlib import Path

    from drake_energy.cli import main
    root = Path(__file__).resolve().parents[1]
    v = str(root / vehicle) if vehicle == MY_QUAD else vehicle
    plan_file, flown_file = tmp_path / "plan.json", tmp_path / "flown.json"
    assert main(["solve", "--vehicle", v, *flags, "--knots", "31",
                 "--out", str(plan_file)]) == 0
    assert main(["track", str(plan_file), "--out", str(flown_file)]) == 0
    out = capsys.readouterr().out
    plan, flown = (json.loads(f.read_text()) for f in (plan_file, flown_file))
    a, b = plan["battery"], flown["battery"]
    assert b is not None, out
    # the tracked flight's energy differs from the plan's by its tracking (0.002..0.02 %);
    # the charge by as much, and the pack's 50 Hz samples (1e-4) on top
    rel = abs(flown["energy_J"] - plan["energy_J"]) / plan["energy_J"] + 1e-4
    assert b["start_soc_pct"] == a["start_soc_pct"]
    for key in ("charge_drawn_As", "battery_energy_J", "motor_energy_J"):
        assert b[key] == pytest.approx(a[key], rel=rel), key
    assert b["final_soc_pct"] == pytest.approx(a["final_soc_pct"], abs=1e-3)
    # the flight's 50 Hz samples miss the sharpest load: 6 mV of the 4S pack's 14.43 V
    assert b["min_voltage_V"] == pytest.approx(a["min_voltage_V"], abs=0.01)
    # the meter counts the avionics once: the motors' and the avionics' energy are its
    tf = plan["t"][-1]
    avionics = (plan["problem"].get("avionics_power_W") or 0.0) * tf
    assert b["avionics_energy_J"] == pytest.approx(avionics, rel=1e-9)
    assert b["motor_energy_J"] + b["avionics_energy_J"] == pytest.approx(flown["energy_J"],
                                                                         rel=1e-4)
    line = next(s for s in out.splitlines()[::-1] if s.startswith("battery"))
    assert f"{a['start_soc_pct']:.1f} -> {a['final_soc_pct']:.2f} %" in line, line
    assert (f"J to the motors + {avionics:.2f} J avionics" in line) == (avionics > 0), line
    # the plan's own floor and reserve ride along, and the summary says when the flown
    # pack went below them (the plan keeps them; a tracked flight need not)
    assert ("plan_min_voltage_V" in b) == ("--min-voltage" in flags)
    assert ("plan_reserve_pct" in b) == ("--reserve" in flags)
    below = b["min_voltage_V"] < (b.get("plan_min_voltage_V", -np.inf)
                                  - b.get("plan_min_voltage_slack_V", 0.0))
    assert ("below the plan's --min-voltage" in out) == below, out


@pytest.mark.fast
def test_a_flown_pack_below_the_plans_floor_or_reserve_is_said():
    """``track``'s battery lines: a note for each of the plan's --min-voltage and
    --reserve that the flown pack went below, with both numbers; none when it kept them
    or the plan asked neither (solve's blocks carry no plan_* fields)."""
    from drake_energy.cli.report import _battery_lines
    base = dict(start_soc_pct=95.0, final_soc_pct=84.5, charge_drawn_As=100.0,
                min_voltage_V=3.4978, battery_energy_J=1000.0, motor_energy_J=990.0,
                avionics_energy_J=10.0, cells=1, R_internal_Ohm=0.05)
    assert not any(s.startswith("note") for s in _battery_lines(base))
    lines = _battery_lines(dict(base, plan_min_voltage_V=3.5, plan_reserve_pct=85.0))
    notes = [s for s in lines if s.startswith("note")]
    assert len(notes) == 2, lines
    assert "3.4978 V is 2.2 mV below the plan's --min-voltage 3.5 V" in notes[0]
    assert "ends at 84.50 % charge, 0.50 points below the plan's --reserve 85 %" in notes[1]
    kept = _battery_lines(dict(base, min_voltage_V=3.51, final_soc_pct=86.0,
                               plan_min_voltage_V=3.5, plan_reserve_pct=85.0))
    assert not any(s.startswith("note") for s in kept)
    # within the check's slack (the energy tolerance's share): kept, as solve's check says
    slack = _battery_lines(dict(base, min_voltage_V=3.4999, plan_min_voltage_V=3.5,
                                plan_min_voltage_slack_V=1.4e-3))
    assert not any(s.startswith("note") for s in slack)
