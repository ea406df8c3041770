"""Identification from thrust-stand data: the Bitcraze 2021 Crazyflie 2.1 measurement and an
RCbenchmark export (tests/data, with their sources in tests/data/README.md), the
``crazyflie21`` preset identified from the first, the bad data refused with one line."""

from pathlib import Path

import numpy as np

import pytest

from drake_energy.performance.identify import RPM, identify
from drake_energy.vehicles.files import get_vehicle, hover_power

DATA = Path(__file__).parent / "data"
CF = DATA / "bitcraze2021-cf2.1-stock-prop-trimmed.csv"
RCB = DATA / "rcbenchmark-StepsTest_2020-05-22_102946.csv"


@pytest.fixture(scope="module")
def cf():
    return identify([CF])


@pytest.mark.fast
def test_the_crazyflie21_preset_is_what_the_fixture_identifies(cf):
    # The preset comes from the full published file; the fixture is half its pwm steps.
    v = get_vehicle("crazyflie21")
    assert cf.kappa_b == pytest.approx(v.kappa_b, rel=0.01)
    assert cf.avionics_power == pytest.approx(v.avionics_power, abs=0.01)
    hover = v.hover_speed_exact
    assert float(cf.power_model(hover)) == pytest.approx(hover_power(v), rel=0.01)
    assert v.w_max == pytest.approx(cf.w_max_measured, rel=0.01)
    # the airframe of the literature and the stock pack
    assert (v.m, v.airframe.ell) == (0.027, 0.046)
    assert (v.airframe.I_x, v.airframe.I_y, v.airframe.I_z) == (1.395e-5, 1.436e-5, 2.173e-5)
    assert (v.battery.C, v.battery.voltage) == (900.0, 3.7)
    assert v.reference.flight_time_min == 7.0 and "Bitcraze" in v.reference.source
    # hover on the published data: 27 g needs ~17000 rpm and ~7 W (thrust/weight 1.9)
    assert 16000 < hover / RPM < 18000 and 6.0 < hover_power(v) < 8.0


@pytest.mark.fast
@pytest.mark.parametrize("name", ["q1", "phantom2"])  # the c1..c9 polynomial; the motors' e*i
def test_the_avionics_draw_is_spent_on_the_flight_everywhere(name):
    # The same fixed-time flight with a constant draw P: the plan is the same (a constant
    # in the integrand), and the transcription's energy, the replay's e*i meter and the
    # summary all count P tf more.
    import dataclasses

    from drake_energy import FixedTime, Problem, SolveOptions, solve
    from drake_energy.cli.report import summary
    v = get_vehicle(name)
    P = 40.0
    heavy = dataclasses.replace(v, energy=dataclasses.replace(v.energy, avionics_power=P))
    assert hover_power(heavy) == pytest.approx(hover_power(v) + P)
    tf, opts = 3.0, SolveOptions(knots=21)
    a = solve(Problem(v, (1.0, 0.0, 1.0), time=FixedTime(tf)), opts)
    b = solve(Problem(heavy, (1.0, 0.0, 1.0), time=FixedTime(tf)), opts)
    assert a.success and b.success
    assert b.energy_J - a.energy_J == pytest.approx(P * tf, rel=1e-3)
    ra, rb = a.verification, b.verification
    assert rb["energy_resimulated_J"] - ra["energy_resimulated_J"] == pytest.approx(
        P * tf, rel=2e-3)
    assert f"of it {P * tf:.2f} J avionics ({P:g} W)" in summary(b)
    assert "avionics" not in summary(a)


def _steps_split(src, dst_even, dst_odd):
    """The rows at rest (pwm 0) in both, then alternate pwm steps to either file."""
    lines = Path(src).read_text().splitlines()
    head, even, odd, step, prev = lines[0], [], [], -1, None
    for line in lines[1:]:
        pwm = line.split(",")[1]
        if pwm != prev:
            step, prev = step + 1, pwm
        if pwm == "0":
            even.append(line)
            odd.append(line)
        else:
            (even if step % 2 == 0 else odd).append(line)
    for path, rows in ((dst_even, even), (dst_odd, odd)):
        path.write_text("\n".join([head] + rows) + "\n")


def _bands(w, e, width_rpm=2000.0):
    """(mean, standard deviation, rows) of the relative errors ``e`` in speed bands."""
    band = np.floor(w / RPM / width_rpm)
    return [(e[band == b].mean(), e[band == b].std(), int((band == b).sum()))
            for b in np.unique(band)]


@pytest.mark.fast
def test_the_crazyflie_fit_predicts_held_out_steps(tmp_path, cf):
    # Fit on half the pwm steps, predict the other half's supply (battery) power and thrust.
    fit_file, held_file = tmp_path / "fit.csv", tmp_path / "held.csv"
    _steps_split(CF, fit_file, held_file)
    fit, held = identify([fit_file]), identify([held_file])  # held: its cleaned rows
    eP = (fit.power_model(held.speed) - held.supply_power) / held.supply_power
    big = held.thrust >= 0.1 * held.thrust.max()
    w, T = held.speed[big], held.thrust[big]
    eT = (fit.thrust_model(w) - T) / T
    rms = lambda e: float(np.sqrt(np.mean(np.square(e))))  # noqa: E731
    bands = [b for b in _bands(w, eT) if b[2] >= 10]
    print(f"held-out steps ({len(held.speed)} rows): power RMS {100 * rms(eP):.2f} %, bias "
          f"{100 * eP.mean():+.2f} %; thrust RMS {100 * rms(eT):.2f} %, per 2000 rpm band "
          "bias/scatter " + ", ".join(f"{100 * m:+.1f}/{100 * sd:.1f} %" for m, sd, _ in bands)
          + f"; 5-fold CV of the whole fixture: power {100 * cf.cross_validated.power_rms:.2f}"
          f" %, thrust {100 * cf.cross_validated.thrust_rms:.2f} %")
    # measured: power RMS 4.6 %, bias -0.3 %; thrust RMS 6.9 %; in each speed band the
    # model's bias is below the data's own scatter there (the stand reads 2-3 gf more on
    # the way down than up), e.g. +1.2 % against 4.8 % at 16000-18000 rpm (hover)
    assert rms(eP) < 0.06 and abs(eP.mean()) < 0.01
    assert rms(eT) < 0.09 and len(bands) >= 6
    assert all(abs(m) < sd for m, sd, _ in bands)
    # hover: the held-out rows within 2 % of the hover speed, against the model
    hover = get_vehicle("crazyflie21").hover_speed_exact
    near = np.abs(held.speed - hover) < 0.02 * hover
    assert near.sum() > 10
    assert abs(fit.power_model(hover) / held.supply_power[near].mean() - 1) < 0.04
    cv = cf.cross_validated
    assert cv.power_rms < 0.06 and cv.thrust_rms < 0.09
    assert cv.power_rms >= cf.fit.power_rms - 1e-3  # held out is never better than fitted
    assert cf.folds == 5 and cf.rows_used > 900


@pytest.mark.fast
def test_the_crazyflie_data_hygiene_is_done_and_said(cf):
    steps = "\n".join(cf.steps)
    assert "tare: -1.187 gf" in steps and "115 rows at rest" in steps
    assert "avionics: 0.687 W" in steps
    assert "commanded but not turning" in steps
    assert "steady rows:" in steps and cf.rows_used < cf.rows_total
    assert cf.outliers and all("line" in o for o in cf.outliers)
    assert cf.tare_N == pytest.approx(-1.187 * 9.80665e-3 / 4, rel=1e-3)  # per rotor
    assert cf.kappa_tau is None and cf.J is None and cf.accel is None
    assert any("no time stamps" in n for n in cf.notes)
    assert all(c >= 0 for c in cf.power)  # the bound: c1..c5 >= 0


@pytest.mark.fast
def test_an_rcbenchmark_export_is_identified_with_its_torque():
    r = identify([RCB])
    assert r.fmt == "rcbenchmark" and r.rotors == 1 and r.rows_used == 21
    steps = "\n".join(r.steps)
    assert "already mechanical" in steps  # its Mechanical Power = torque x that speed
    assert "no rows at rest" in steps and r.avionics_power == 0.0
    # measured: thrust RMS 3.9 %, power RMS 0.5 % (CV 0.5 %), torque RMS 5.9 %
    assert r.fit.power_rms < 0.01 and r.cross_validated.power_rms < 0.015
    assert r.fit.thrust_rms < 0.05 and r.fit.torque_rms < 0.08
    # the export's own numbers at its top step: 48.5 gf, 3.93e-3 N m at 25594 rpm
    w = 25594 * RPM
    assert r.kappa_b * w**2 / 9.80665e-3 == pytest.approx(48.54, rel=0.05)
    assert r.kappa_tau * w**2 == pytest.approx(3.926e-3, rel=0.08)
    assert float(r.power_model(w)) == pytest.approx(20.20, rel=0.02)
    # the same file through the generic column map gives the same fit
    g = identify([RCB], columns="thrust=Thrust (gf):gf,speed=Motor Electrical Speed (RPM):rpm,"
                                "power=Electrical Power (W):W,torque=Torque (N·m):Nm")
    assert g.fmt == "generic" and g.kappa_b == pytest.approx(r.kappa_b, rel=1e-9)
    assert g.power == pytest.approx(r.power, rel=1e-6, abs=1e-12)


def _edit_rcb(tmp_path, drop=(), zero=(), scale=None, rows=None, name="bad.csv"):
    """A copy of the RCbenchmark fixture with columns dropped, zeroed or scaled."""
    import csv
    with open(RCB, encoding="utf-8-sig", newline="") as f:
        table = list(csv.reader(f))
    head = table[0]
    keep = [j for j, h in enumerate(head) if h not in drop]
    body = table[1:rows + 1] if rows else table[1:]
    for r in body:
        for j, h in enumerate(head):
            if h in zero:
                r[j] = "0"
            if scale and h == scale[0]:
                r[j] = str(float(r[j]) * scale[1])
    path = tmp_path / name
    with open(path, "w", encoding="utf-8-sig", newline="") as f:
        csv.writer(f).writerows([[r[j] for j in keep] for r in [head] + body])
    return path


@pytest.mark.fast
@pytest.mark.parametrize("edit, message", [
    (dict(drop=("Motor Electrical Speed (RPM)", "Motor Optical Speed (RPM)")),
     "no measured speed"),
    (dict(zero=("Motor Electrical Speed (RPM)",)), "no measured speed"),
    (dict(rows=5), "too few steady rows: 5"),
    (dict(zero=("Thrust (gf)",)), "never above the tare"),
    (dict(drop=("Electrical Power (W)", "Voltage (V)", "Current (A)")), "no power"),
    (dict(scale=("Electrical Power (W)", 1000.0)), "units contradict each other"),
])
def test_bad_thrust_stand_data_gets_one_line(tmp_path, capsys, edit, message):
    from drake_energy.cli import main
    path = _edit_rcb(tmp_path, **edit)
    code = main(["identify", str(path), "--base", "crazyflie21",
                 "--out", str(tmp_path / "v.toml")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "v.toml").exists()


@pytest.mark.fast
def test_files_from_different_set_ups_are_refused(tmp_path, capsys):
    from drake_energy.cli import main
    code = main(["identify", str(CF), str(RCB), "--base", "crazyflie21",
                 "--out", str(tmp_path / "v.toml")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "different set-ups" in err, err
    # two logs of one format whose thrust factors disagree (a 30 % stronger propeller)
    other = _edit_rcb(tmp_path, scale=("Thrust (gf)", 1.3), name="other_prop.csv")
    code = main(["identify", str(RCB), str(other), "--base", "crazyflie21",
                 "--out", str(tmp_path / "v.toml")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "different set-ups" in err and "30 % apart" in err, err
    # two halves of one measurement are one set-up: the fit of both is the fit of the whole
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    _steps_split(CF, a, b)
    both = identify([a, b])
    assert both.kappa_b == pytest.approx(identify([CF]).kappa_b, rel=2e-3)
    # the electrical speed read as a commutation rate contradicts the export's mechanical power
    code = main(["identify", str(RCB), "--poles", "14", "--base", "crazyflie21",
                 "--out", str(tmp_path / "v.toml")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "--poles 14 contradicts" in err, err


@pytest.mark.fast
def test_time_stamped_speed_steps_determine_the_rotor_inertia_and_c7(tmp_path):
    # A synthetic stand log (generic CSV, 5 ms samples): first-order speed steps, the
    # thrust, torque and power of known coefficients; identify must find them again.
    kb, kt, J, tau = 2.0e-8, 6.0e-10, 4.0e-8, 0.04
    c = (0.05, 2e-4, 4e-7, 3e-11, 3e-15)
    c6, c7, c8, c9 = 1e-5, 2e-9, 2e-8, 1e-11
    dt, targets = 0.005, [0, 800, 1400, 1000, 2000, 1600, 2400, 1200, 2200, 600, 1800, 0]
    t, w, a, cmd = [], [], [], []
    speed = 0.0
    for k, target in enumerate(targets):
        for _ in range(int(0.6 / dt)):
            acc = (target - speed) / tau
            t.append(len(t) * dt), w.append(speed), a.append(acc), cmd.append(k * (target > 0))
            speed += acc * dt
    t, w, a = np.array(t), np.array(w), np.array(a)
    # the exact derivative of the sampled speed (what the log's time stamps resolve)
    a = np.gradient(w, t)
    P = np.polyval(c[::-1], w) * (w > 0) + c6 * a + c7 * a**2 + c8 * w * a + c9 * w**2 * a
    P = P + 0.3  # avionics
    rows = ["time,cmd,thrust_N,rpm,torque_Nm,power_W"] + [
        f"{ti:.4f},{ci},{kb * wi**2:.6g},{wi / RPM:.3f},{kt * wi**2 + J * ai:.6g},{pi:.6g}"
        for ti, ci, wi, ai, pi in zip(t, cmd, w, a, P)]
    path = tmp_path / "steps.csv"
    path.write_text("\n".join(rows) + "\n")
    r = identify([path], columns="time=time:s,command=cmd,thrust=thrust_N:N,speed=rpm:rpm,"
                                 "torque=torque_Nm:Nm,power=power_W:W")
    assert r.kappa_b == pytest.approx(kb, rel=1e-3)
    assert r.kappa_tau == pytest.approx(kt, rel=0.02)
    assert r.avionics_power == pytest.approx(0.3, rel=1e-3)
    print(f"J {r.J:.4g} (true {J:g}), c6..c9 {r.accel} (true {(c6, c7, c8, c9)})")
    # measured: J exact (its a is the log's own derivative), c7 to 0.02 %, c6 and c8 to 4 %
    assert r.J == pytest.approx(J, rel=1e-3)
    assert r.accel[1] == pytest.approx(c7, rel=0.01)
    assert r.accel[0] == pytest.approx(c6, rel=0.1) and r.accel[2] == pytest.approx(c8, rel=0.1)
    hover = 1800.0
    assert float(r.power_model(hover)) == pytest.approx(np.polyval(c[::-1], hover) + 0.3,
                                                        rel=0.01)
    assert not any("J: not determined" in n for n in r.notes)


def test_an_identified_vehicle_file_flies_and_verifies(tmp_path, capsys):
    from drake_energy.cli import main
    out, fig = tmp_path / "my_cf.toml", tmp_path / "fit.png"
    assert main(["identify", str(CF), "--base", "crazyflie21", "--out", str(out),
                 "--figure", str(fig)]) == 0
    text = capsys.readouterr().out
    for said in ("tare:", "avionics:", "steady rows:", "outliers:", "5-fold cross-validated",
                 "not determined (no time stamps)", f"wrote    {out}"):
        assert said in text, said
    assert fig.stat().st_size > 10_000
    doc = out.read_text()
    assert "bitcraze2021-cf2.1-stock-prop-trimmed.csv" in doc and "rows used" in doc
    v = get_vehicle(str(out))
    assert v.name == "my_cf" and v.avionics_power == pytest.approx(0.687)
    assert v.kappa_tau == get_vehicle("crazyflie21").kappa_tau  # from --base, said so
    assert "not measured, from --base crazyflie21" in doc
    assert main(["solve", "--vehicle", str(out), "--goal", "1", "0", "1", "--tf", "3",
                 "--knots", "21"]) == 0
    text = capsys.readouterr().out
    assert "verification   PASSED" in text and "J avionics (0.687 W)" in text
    # without --base, the airframe must come from the flags: one line naming the first
    assert main(["identify", str(CF), "--out", str(tmp_path / "x.toml")]) == 2
    assert "needs --mass" in capsys.readouterr().err


@pytest.mark.fast
def test_vehicles_give_every_presets_hover_time_and_flag_the_phantom2(capsys):
    from drake_energy.cli import main
    from drake_energy.vehicles.files import PRESETS
    assert main(["vehicles"]) == 0
    out = capsys.readouterr().out
    blocks = dict(zip(PRESETS, out.split("\n\n")))
    for name, block in blocks.items():
        assert block.startswith(name) and "hover power [W]" in block and "source" in block
        assert "hover time [min]" in block
    # phantom2: the paper's coefficients, 1312 W and 2.6 min, against DJI's ~25 min
    p2 = blocks["phantom2"]
    assert "hover time [min]            2.6 (pack 207792 J / hover power 1311.8 W" in p2
    assert "maker's figure [min]        25 (DJI" in p2
    assert "flag" in p2 and "1312 W in hover" in p2 and "9.5x" in p2
    # and its motors need 14.11 V in hover, above its 3S pack: the pack rule's row
    assert ("flag                        its pack cannot hover it (its motors need 14.11 V in "
            "hover (e = R i + K_E w), 1.53 V more than the pack's 12.59 V") in p2
    four = Path(__file__).parents[1] / "docs" / "examples" / "phantom2-4s.toml"
    assert main(["vehicles", "show", str(four)]) == 0
    assert "cannot hover" not in capsys.readouterr().out  # on 4 cells it does
    # crazyflie21: 8.0 min on the nominal pack energy against Bitcraze's 7 min, no flag
    cf = blocks["crazyflie21"]
    assert "hover time [min]            8.0" in cf and "maker's figure [min]        7 " in cf
    assert "flag" not in cf
    assert "- (no battery given)" in blocks["q1"]


@pytest.mark.fast
def test_the_identification_figure_draws_on_given_axes(cf):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_energy.outputs.plots import identification_figure
    fig, axes = plt.subplots(3, 1)
    assert identification_figure(cf, axes) is fig
    thrust, power, residuals = axes
    assert len(thrust.lines[0].get_xdata()) == cf.rows_used  # every row used, measured
    assert thrust.get_xlabel() == "rotor speed [rpm]" and power.get_ylabel() == "supply power [W]"
    assert "5-fold CV" in residuals.get_title()
    plt.close(fig)


@pytest.mark.fast
@pytest.mark.parametrize("seed", [4, 19, 20])
def test_the_fitted_power_is_in_the_bounds_domain_exactly(seed):
    # Draws whose bounded least squares ends on the bound to rounding (before: c4 =
    # -3.6e-27, -5.8e-27, -7.1e-27 on these seeds; on an EMAX RS1108 export c1 = -2.8e-17,
    # which the vehicle files' "[energy] needs c1 >= 0" refused): every c is >= 0 exactly.
    from drake_energy.performance.identify import _fit_power
    rng = np.random.default_rng(seed)
    w = np.linspace(300.0, 2500.0, 20)
    P = (0.004 * w + 6e-7 * w**2) * (1 + 0.02 * rng.standard_normal(20))
    c = _fit_power(w, P, 0.0, 1)
    assert min(c) >= 0.0 and 0 in c, c  # a bound is active, held exactly
    fitted = np.polyval(np.array(c)[::-1], w)
    assert np.sqrt(np.mean(((fitted - P) / P) ** 2)) < 0.03  # the fit itself still fits


@pytest.mark.fast
@pytest.mark.parametrize("path", [CF, RCB])
def test_every_fixture_is_fitted_written_and_read_back(tmp_path, path):
    # Identify, write the vehicle file, read it with the package's own reader: what the fit
    # gives is inside the domain the writer and the reader accept.
    from drake_energy.performance.identify import vehicle_toml
    from drake_energy.vehicles.files import load_vehicle
    r = identify([path])
    out = tmp_path / "v.toml"
    out.write_text(vehicle_toml(r, get_vehicle("crazyflie21"), name="v"))
    v = load_vehicle(out)
    assert v.kappa_b == pytest.approx(r.kappa_b, rel=1e-5)
    assert [getattr(v.energy, f"c{k}") for k in range(1, 6)] == pytest.approx(
        list(r.power), rel=1e-5, abs=0.0)
    assert min(r.power) >= 0.0 and r.avionics_power >= 0.0


@pytest.mark.fast
def test_base_keeps_what_the_data_does_not_replace_and_says_so(tmp_path, capsys):
    # --base crazyflie21 dropped its battery circuit (1 cell, R_internal 0.16 Ohm) silently
    from drake_energy.cli import main
    from drake_energy.vehicles.files import load_vehicle
    base = get_vehicle("crazyflie21")
    out = tmp_path / "v.toml"
    assert main(["identify", str(CF), "--base", "crazyflie21", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    v = load_vehicle(out)
    assert (v.battery.cells, v.battery.R_internal) == (1, 0.16) == (
        base.battery.cells, base.battery.R_internal)
    assert (v.battery.C, v.battery.voltage, v.battery.gamma) == (
        base.battery.C, base.battery.voltage, base.battery.gamma)
    assert v.drag == base.drag and v.reference_drag == base.reference_drag
    assert v.radius == base.radius and v.max_rotor_accel == base.max_rotor_accel
    assert v.kappa_b != base.kappa_b and v.w_max != base.w_max  # the data's
    said = [line for line in text.splitlines() if line.startswith("base")]
    assert "kept from crazyflie21" in said[0] and "R_internal 0.16 Ohm" in said[0], said
    assert "replaced by the data: kappa_b, c1..c5, avionics_power, w_max" in said[1], said
    assert "[reference]" in said[2], said
    # another pack by the flags: its capacity and voltage, not the base's circuit, and said
    assert main(["identify", str(CF), "--base", "crazyflie21", "--battery-voltage", "7.4",
                 "--capacity-mAh", "500", "--mass", "0.03", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    v = load_vehicle(out)
    assert (v.battery.voltage, v.battery.cells, v.battery.R_internal) == (7.4, 2, 0.0)
    assert v.m == 0.03 and "its circuit not carried over" in text
    assert "by the flags: m" in text


def _cf_rows(tmp_path, edit) -> Path:
    lines = CF.read_text().splitlines()
    line, column, value = edit
    cells = lines[line - 1].split(",")
    cells[lines[0].split(",").index(column)] = value
    lines[line - 1] = ",".join(cells)
    path = tmp_path / "edited.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.fast
@pytest.mark.parametrize("edit, message", [
    ((40, "weight[g]", "1e300"), "edited.csv: line 40, column 'weight[g]': '1e300' is no "
                                 "measurement"),
    ((41, "p[W]", "inf"), "edited.csv: line 41, column 'p[W]': 'inf' is no measurement"),
    ((42, "weight[g]", "2e10"), "edited.csv: line 42: thrust 4.90332e+07 N is no measurement "
                                "(beyond +-100000 N)"),
    ((300, "rpm3", "-15000"), "edited.csv: line 300: 'rpm3' is -15000, a negative speed"),
])
def test_a_corrupt_cell_is_named_by_file_and_line_before_the_fit(tmp_path, capsys, edit,
                                                                  message):
    # a 1e300 cell moved the fit without a word; a negative rpm was said "all zero"
    from drake_energy.cli import main
    code = main(["identify", str(_cf_rows(tmp_path, edit)), "--base", "crazyflie21", "--out",
                 str(tmp_path / "v.toml")])
    captured = capsys.readouterr()
    assert code == 2 and message in captured.err, captured.err
    assert len(captured.err.strip().splitlines()) == 1 and captured.out == ""


@pytest.mark.fast
def test_identify_asks_for_every_missing_flag_at_once_before_fitting(tmp_path, capsys,
                                                                     monkeypatch):
    import drake_energy.performance.identify as ident
    from drake_energy.cli import main

    def no_fit(*args, **kwargs):
        raise AssertionError("fitted before asking for the flags")

    monkeypatch.setattr(ident, "identify", no_fit)
    assert main(["identify", str(CF), "--mass", "0.03", "--out", str(tmp_path / "v.toml")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and ("the vehicle needs --arm, --inertia, --kappa-tau (no torque "
                                   "measured), --rotor-inertia and --c7") in captured.err
    # the RCbenchmark export measures torque: kappa_tau is not asked
    assert main(["identify", str(RCB), "--out", str(tmp_path / "v.toml")]) == 2
    err = capsys.readouterr().err
    assert "--mass, --arm, --inertia, --rotor-inertia and --c7" in err, err
