"""The forward-flight power model (models/aero.py) and the flight logs (performance/
flightlogs.py): one set of equations for numbers, symbols and CasADi; energy conserved on
every 3D preset; the M100 flights predicted from their motion; identify and predict on the
trimmed logs of tests/data (the CMU M100 data set, Rodrigues et al. 2020, doi
10.1184/R1/12683453, CC BY 4.0; pyulog's sample log, BSD-3)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from drake_energy.cli import main
from drake_energy.models import aero
from drake_energy.performance import flightlogs as fl
from drake_energy.vehicles.files import PRESETS, get_vehicle, hover_power, vehicle_from_dict

DATA = Path(__file__).parent / "data"
M100 = DATA / "m100-cmu"
SHARED = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "flight-logs" / \
    "m100-cmu"
PRESETS_3D = [p for p in PRESETS if get_vehicle(p).model_name == "quadrotor3d"]


def _forward(name):
    return get_vehicle(name).with_power_model("forward-flight")


def test_glauert_inflow_solves_its_equation_over_the_domain():
    Z, X = np.meshgrid(np.linspace(-1.5, 4.0, 56), np.linspace(0.0, 12.0, 49))
    w = aero.glauert_inflow(Z, X * X)
    assert np.abs(aero.glauert_residual(w, Z, X * X)).max() < 1e-8
    assert (w > 0).all()
    # hover: v_i = v_h; axial climb: the closed form -Z/2 + sqrt(Z^2/4 + 1)
    assert aero.glauert_inflow(0.0, 0.0) == pytest.approx(1.0, abs=1e-12)
    assert aero.glauert_inflow(2.0, 0.0) == pytest.approx(-1.0 + math.sqrt(2.0), abs=1e-12)


def test_the_power_is_the_same_for_floats_symbols_and_casadi():
    import casadi
    from pydrake.symbolic import Variable
    v = get_vehicle("m100")
    ff = v.forward_flight
    args = ((7.0, -1.5, 0.8), (0.3, -0.2, 0.4), (1.0, 0.5, 0.0), 3.25)
    ref = aero.motion_power(*args, ff, 4, v.g, 47.0)
    xs = [Variable(f"x{i}") for i in range(3)]
    sym = aero.motion_power(tuple(xs), *args[1:], ff, 4, v.g, 47.0)
    # Drake's Expression holds the inflow as one opaque node (aero.inflow_node), which only
    # the CasADi walk evaluates (the plan's path); Drake's own Evaluate refuses it
    assert aero.has_inflow_node([sym])
    with pytest.raises(RuntimeError, match="cannot be evaluated"):
        sym.Evaluate(dict(zip(xs, args[0])))
    from drake_energy.models.symbolic import Walker
    sv = casadi.SX.sym("s", 3)
    walker = Walker({x.get_id(): sv[i] for i, x in enumerate(xs)})
    out = walker(sym)
    walked = casadi.Function("w", [sv, walker.constants], [out])
    assert float(walked(args[0], walker.values)) == pytest.approx(ref, rel=1e-12)
    sx = casadi.SX.sym("v", 3)
    f = casadi.Function("p", [sx], [aero.motion_power((sx[0], sx[1], sx[2]), *args[1:], ff,
                                                      4, v.g, 47.0)])
    assert float(f(args[0])) == pytest.approx(ref, rel=1e-12)
    hess = casadi.Function("h", [sx], [casadi.hessian(f(sx), sx)[0]])
    assert np.isfinite(np.array(hess(args[0]))).all()


@pytest.mark.parametrize("name", PRESETS_3D)
def test_the_rotor_state_model_is_the_motion_model_in_steady_flight(name):
    """The 3D model's power (thrust kappa_b w^2 per rotor, the body's tilt and airspeed) is
    the flight-log model's (thrust from the motion) in steady level flight at 6 m/s."""
    v = _forward(name)
    V = 6.0
    D = float(aero.drag_force((V, 0.0, 0.0), v.forward_flight)[0])
    T = math.hypot(D, v.m * v.g)
    th = math.atan2(D, v.m * v.g)
    w = math.sqrt(T / (4 * v.kappa_b))
    x = [0, V, 0, 0, 0, 0, 0, 0, th, 0, 0, 0, w, w, w, w]
    assert float(aero.rotor_state_power(x, [0.0] * 4, v)) == pytest.approx(
        float(aero.level_power(v, V)), rel=1e-9)


@pytest.mark.parametrize("name", PRESETS_3D)
def test_energy_is_conserved_in_climb_and_descent(name):
    """A climb at V_c costs the potential energy through the drive and more than hovering:
    P_climb >= P_avionics + m g V_c / eta (the shaft pays m g V_c and the induced losses),
    and P_climb - P_hover >= (1 - kappa / 2) m g V_c / eta (momentum theory: the induced
    power falls as the rotor climbs, by up to kappa / 2 of the climb power at slow rates;
    Leishman 2006, eq. 2.101); a descent costs less than hovering."""
    v = _forward(name)
    ff, m, g = v.forward_flight, v.m, v.g
    zero = (0.0, 0.0, 0.0)

    def power(vz, vx=0.0):
        return float(aero.motion_power((vx, 0.0, vz), zero, zero, m, ff, 4, g,
                                       v.energy.avionics_power))
    for vx in (0.0, 5.0):
        level = power(0.0, vx)
        for climb in (0.5, 1.0, 3.0):
            p = power(climb, vx)
            assert p >= v.energy.avionics_power + m * g * climb / ff.eta
            assert p - level >= (1.0 - ff.kappa / 2.0) * m * g * climb / ff.eta - 1e-9
        for descent in (0.5, 1.0, 2.0):
            assert power(-descent, vx) < level
    # hover is the static model's (the derivation of the presets' tables)
    assert power(0.0) == pytest.approx(hover_power(get_vehicle(name)), rel=0.01)


@pytest.mark.parametrize("name", PRESETS_3D)
def test_every_preset_has_believable_best_speeds(name):
    b = fl.best_speeds(_forward(name))
    assert 2.0 < b["endurance_speed"] < b["range_speed"] < 20.0
    assert b["endurance_W"] < b["hover_W"]


def test_the_papers_vehicles_keep_the_static_model():
    for name in ("phantom2", "q1", "q2", "crazyflie21"):
        v = get_vehicle(name)
        assert v.power_model == "static" and v.forward_flight is not None
    assert get_vehicle("m100").power_model == "forward-flight"


def test_the_plan_and_the_replay_price_the_same_power():
    """The transcription's energy state, the replay's flight_power and the flight Diagram's
    ForwardFlightPower give one number at one state."""
    from drake_energy.models import model_of
    from drake_energy.models.systems import build_flight_diagram, flight_power
    from drake_energy.transcription.plant import scaled_rhs
    from drake_energy.transcription.scaling import Scaling
    v = get_vehicle("m100")
    m = model_of(v)
    x = np.array([0, 4.0, 0, 1.0, 0, 0.5, 0.05, 0, 0.2, 0, 0.3, 0, 510, 500, 505, 495.0])
    a = np.array([20.0, -10.0, 5.0, 0.0])
    p = float(flight_power(x, a, v))
    w_ref = v.hover_speed
    z = x.copy()
    z[m.rotors] /= w_ref
    scaling = Scaling(rotor_speed_rad_s=w_ref, energy_J=1000.0, hover_power_W=1.0, time_s=1.0,
                      interval_s=1.0, length_m=1.0)
    assert float(scaled_rhs(z, a / w_ref, v, scaling)[-1]) * 1000.0 == pytest.approx(p,
                                                                              rel=1e-12)
    diagram, parts = build_flight_diagram(v)
    ctx = diagram.CreateDefaultContext()
    diagram.GetSubsystemContext(parts["quad"], ctx).SetContinuousState(x)
    diagram.get_input_port(0).FixValue(ctx, a)
    motors = parts["motors"]
    out = motors.GetOutputPort("power").Eval(diagram.GetSubsystemContext(motors, ctx))
    assert float(out[0]) == pytest.approx(p, rel=1e-12)
    # the body feels the drag the power prices: the forward-flight rhs decelerates
    still = dataclasses.replace(v, power_model="static")
    assert m.rhs(x, a, v)[1] < m.rhs(x, a, still)[1]


def test_the_forward_flight_table_round_trips():
    import tomllib
    from drake_energy.vehicles.files import forward_flight_toml, preset_path
    v = get_vehicle("m100")
    text = preset_path("m100").read_text()
    text = text[:text.index("[forward_flight]")] + "\n".join(forward_flight_toml(
        v.forward_flight))
    again = vehicle_from_dict(tomllib.loads(text))
    for f in dataclasses.fields(v.forward_flight):
        if f.name != "source":
            assert getattr(again.forward_flight, f.name) == pytest.approx(
                getattr(v.forward_flight, f.name), rel=1e-5)


@pytest.mark.parametrize("flight", ["114", "126", "222"])
def test_predict_gets_the_flights_energy_from_the_motion(flight, capsys):
    """The trimmed M100 flights (two R1 deliveries, a hover), the m100 preset, from the
    motion alone: within 5 % of the battery's energy (its leave-one-out median is 1.9 %)."""
    assert main(["predict", str(M100 / f"{flight}.csv"), "--vehicle", "m100", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert abs(d["error_pct"]) < 5.0
    assert d["duration_s"] > 90
    assert d["measured_energy_J"] == pytest.approx(d["energy_J"], rel=0.05)
    assert sum(p["energy_J"] for p in d["phases"].values()) == pytest.approx(d["energy_J"],
                                                                             rel=1e-9)


@pytest.mark.fast
@pytest.mark.parametrize("vehicle, mismatched", [("crazyflie21", True), ("phantom2", True),
                                                 ("m100", False)])
def test_predict_warns_when_the_log_cannot_be_of_the_vehicle(vehicle, mismatched, capsys):
    # an M100 flight predicted as another vehicle: +173 % (phantom2) or -98.5 % (crazyflie21)
    # was printed without a word; the right vehicle's model is within tens of % of the log
    assert main(["predict", str(M100 / "114.csv"), "--vehicle", vehicle]) == 0
    out = capsys.readouterr().out
    warned = [line for line in out.splitlines() if line.startswith("warning")]
    assert main(["predict", str(M100 / "114.csv"), "--vehicle", vehicle, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    model, measured = d["energy_J"] / d["duration_s"], d["measured_energy_J"] / d["duration_s"]
    if not mismatched:
        assert warned == [] and d["warnings"] == []
        assert 0.8 < model / measured < 1.25
        return
    assert len(warned) == 1 and warned[0][len("warning   "):] == d["warnings"][0]
    ratio = max(model, measured) / min(model, measured)
    assert ratio > fl.MISMATCH_FACTOR
    assert (f"measured mean power {measured:.4g} W and the model of vehicle '{vehicle}' on "
            f"the same motion, {model:.4g} W, differ by a factor of {ratio:.3g}") in warned[0]
    assert f"this log is not of '{vehicle}'; check --vehicle" in warned[0]


def test_predict_never_reads_the_battery(tmp_path):
    log = fl.read_log(M100 / "126.csv")
    frame = fl.Airframe.of(get_vehicle("m100"))
    quiet = dataclasses.replace(log, power=np.zeros_like(log.power))
    assert fl.predict(quiet, frame).energy_J == fl.predict(log, frame).energy_J
    assert fl.predict(log, frame).payload_kg == 0.5  # from parameters.csv beside it


def _bad(tmp_path, edit):
    rows = (M100 / "114.csv").read_text().splitlines()
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(edit(rows)) + "\n")
    return path


@pytest.mark.parametrize("edit, words", [
    (lambda r: [",".join(r[0].split(",")[1:])] + [",".join(x.split(",")[1:]) for x in r[1:]],
     "missing column(s) time"),
    (lambda r: r[:50] + [r[40]] + r[50:], "time goes backwards"),
    (lambda r: r[:20] + [r[20].replace(r[20].split(",")[3], "nan")] + r[21:], "NaN"),
    (lambda r: r[:2], "a flight of 1 row"),
])
def test_bad_logs_get_one_line(tmp_path, capsys, edit, words):
    assert main(["predict", str(_bad(tmp_path, edit)), "--vehicle", "m100"]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and "\n" not in err and "Traceback" not in err


def test_identify_fits_the_trimmed_flights(tmp_path, capsys):
    out = tmp_path / "fit.toml"
    assert main(["identify", *map(str, sorted(M100.glob("*.csv"))), "--format", "m100",
                 "--base", "m100", "--out", str(out), "--folds", "3"]) == 0
    text = capsys.readouterr().out
    assert "3-fold" in text and "by day" in text and "parameters.csv" in text
    v = get_vehicle(str(out))
    ff = v.forward_flight
    assert v.power_model == "forward-flight"
    assert 1.0 <= ff.kappa <= 3.0 and 0.3 <= ff.eta <= 1.0 and ff.P0 >= 0 and ff.k >= 0
    # three flights fit their own energy to a few percent
    frame = fl.Airframe(ff, v.m, 4, float(text.split("avionics_power ")[1].split()[0]))
    for f in ("114", "126", "222"):
        assert abs(fl.predict(fl.read_log(M100 / f"{f}.csv"), frame).error_pct) < 5.0


@pytest.mark.fast
def test_identify_says_what_cross_validation_it_could_do(tmp_path, capsys):
    # one flight with --folds 5 printed no cross-validation line at all; two flights of
    # different payloads (0 and 0.5 kg) ended in a KeyError traceback: no training flight
    # held the other's payload, so the naive model had nothing to say
    out = str(tmp_path / "fit.toml")
    base = ["--format", "m100", "--base", "m100", "--out", out, "--folds", "5"]
    assert main(["identify", str(M100 / "114.csv"), *base]) == 0
    cv = [line for line in capsys.readouterr().out.splitlines() if line.startswith("cv")]
    assert cv == ["cv       none: cross-validation holds out whole flights and needs at least "
                  "2 (1 fitted; --folds 5 asked, 0 folds used)"]
    assert main(["identify", str(M100 / "114.csv"), str(M100 / "126.csv"), *base]) == 0
    cv = [line for line in capsys.readouterr().out.splitlines() if line.startswith("cv")]
    assert cv[0].startswith("cv       2-fold (--folds 5 asked: one fold per flight) (2 flights "
                            "held out): flight energy median ")
    assert cv[0].endswith("naive: none (no training flight carries a held-out flight's "
                          "payload)")
    median = float(cv[0].split("median ")[1].split(" %")[0])
    assert 0.0 < median < 10.0  # each flight predicted from the other's fit



@pytest.mark.fast
def test_identify_warns_of_what_the_logs_do_not_determine(tmp_path, capsys):
    # one flight with --folds 5 wrote eta 0.98 +- 0.48 and avionics 9e-12 +- 96 W (on its
    # bound) without a word: the parameters the data leaves loose are named in one line, on
    # the screen and in the file's comment
    out = tmp_path / "one.toml"
    assert main(["identify", str(M100 / "114.csv"), "--format", "m100", "--base", "m100",
                 "--out", str(out), "--folds", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("data     1 flight, ")
    warned = [x for x in lines if x.startswith("warning")]
    assert len(warned) == 1 and warned[0].startswith("warning  not determined by these logs: ")
    ident = fl.identify_flights([M100 / "114.csv"], fl.Airframe.of(get_vehicle("m100")))
    loose = fl.undetermined(ident.fit)
    assert loose  # one flight cannot fix five parameters
    for name, why in loose:
        x, s = fl.fitted_value(ident.fit, name), ident.fit.std[name]
        assert not s <= abs(x) or name in ident.fit.at_bound
        assert f"{name} {why}" in warned[0]
    for name in ident.fit.names:  # the determined ones are not named
        if name not in dict(loose):
            assert f" {name} " not in warned[0]
    text = out.read_text()
    assert text.startswith("# identified by drake-energy identify --format m100 from 1 flight "
                           "log\n")
    assert f"# {warned[0]}\n" in text


@pytest.mark.fast
@pytest.mark.parametrize("base, mismatched", [("crazyflie21", True), ("m100", False)])
def test_identify_warns_when_the_logs_cannot_be_of_the_base(base, mismatched, tmp_path,
                                                              capsys):
    # M100 logs on --base crazyflie21 wrote a file keeping the 27 g airframe and the 1S pack
    # without a word (endurance then refused it: "cannot deliver 487.3 W"); predict's rule
    # (a factor of 2 between the model's power and the measured) now judges the base
    out = tmp_path / "fit.toml"
    logs = [M100 / f"{f}.csv" for f in ("114", "126", "222")]
    assert main(["identify", *map(str, logs), "--format", "m100", "--base", base, "--out",
                 str(out), "--folds", "3"]) == 0
    warned = [x for x in capsys.readouterr().out.splitlines()
              if x.startswith("warning") and "cannot be of" in x]
    v = get_vehicle(base)
    frame = fl.Airframe.of(v)
    far = fl.base_mismatch([fl.read_log(p) for p in logs], frame,
                           [fl._payload(fl.read_log(p), None) for p in logs])
    if not mismatched:
        assert warned == [] and far == []
        return
    assert len(warned) == 1 and far
    for _, what, model, measured in far:
        assert what in ("mean", "hover")
        assert max(model, measured) / min(model, measured) > fl.MISMATCH_FACTOR
    n = len({f[0] for f in far})
    assert warned[0].startswith(f"warning  {n} of 3 logs cannot be of --base '{base}' (beyond "
                                "a factor of 2): ")
    worst = max(far, key=lambda f: max(f[2] / f[3], f[3] / f[2]))
    assert f"{worst[2]:.4g} W" in warned[0] and f"{worst[3]:.4g} W" in warned[0]
    # the model on a 27 g quadrotor is a few W where the M100 drew hundreds
    assert worst[2] < 20.0 < 300.0 < worst[3]
    assert (f"the file keeps the base's mass {v.m:g} kg, battery (1 cell, "
            f"{v.battery.voltage:g} V, {v.battery.C / 3.6:.4g} mAh)") in warned[0]
    assert f"# {warned[0]}\n" in out.read_text()


def test_a_ulog_is_read_and_a_sitl_log_refused(tmp_path):
    pytest.importorskip("pyulog")
    log = fl.read_log(DATA / "pyulog-sample_log_small.ulg")
    assert log.fmt == "ulog" and log.power is not None and log.attitude is not None
    assert 60.0 < float(np.mean(log.power)) < 100.0  # two packs, 23 V and 49 V
    s = log.airborne
    assert s.stop - s.start > 500
    with pytest.raises(Exception, match="not a readable ULog"):
        bad = tmp_path / "x.ulg"
        bad.write_bytes(b"not a ulog")
        fl.read_log(bad)


@pytest.mark.slow
@pytest.mark.skipif(not SHARED.is_dir(), reason="the shared M100 flights are not beside the "
                    "repository")
def test_the_shared_flights_cross_validate_within_the_issues_bounds():
    """The 28 flying flights: whole flights held out by day (the preset's own fit), flight
    energy within 5 % median and 12 % at the 90th percentile, as the issue asks."""
    frame = fl.Airframe.of(get_vehicle("m100"))
    ident = fl.identify_flights(sorted(SHARED.glob("*.csv")), frame, fmt="m100", folds=0)
    (day,) = ident.validations
    s = day.summary()
    assert s["n"] == 28 and s["median_pct"] < 5.0 and s["p90_pct"] < 12.0
    assert abs(s["bias_pct"]) < 2.0
