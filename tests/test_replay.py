"""The replay page, tested the way a person sees it: headless Chromium screenshots."""

import shutil
import subprocess
import sys

import numpy as np
import pytest

from drake_energy.cli import main
from drake_energy.outputs.results import Result

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    result = d / "r.json"
    assert main(["solve", "--goal", "1", "1", "2", "--tf", "6", "--knots", "21", "--out",
                 str(result)]) == 0
    html = d / "r.html"
    assert main(["replay", str(result), "--html", str(html)]) == 0
    return d, html


def test_page_is_standalone_and_holds_the_animation(page):
    _, html = page
    text = html.read_text()
    # MeshCat's page with the scene and the recorded animation embedded (msgpack, base64):
    # no server, no network.
    assert text.lower().startswith("<!doctype html") and "embedded-json" in text
    assert "http://localhost" not in text  # no link back to the recording server
    assert html.stat().st_size > 1_000_000


@pytest.mark.fast
def test_missing_or_foreign_result_files_are_named(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.json"), "--html", str(tmp_path / "x.html")]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    assert main(["replay", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "none.json does not exist" in err and "bad.json holds a JSON list" in err


def _screenshot(html, out, virtual_ms, fragment=""):
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                    "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={out.parent / ('profile%d' % virtual_ms)}",
                    "--window-size=900,600", f"--virtual-time-budget={virtual_ms}",
                    f"--screenshot={out}", html.as_uri() + fragment],
                   check=True, capture_output=True, timeout=600)
    from PIL import Image
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                    "(apt-get install chromium)")
def test_chromium_draws_the_drone_and_the_animation_advances(page):
    d, html = page
    early = _screenshot(html, d / "early.png", 1500)
    late = _screenshot(html, d / "late.png", 6000)
    # Not a blank page: the grey background has structure, and the dark airframe and the
    # blue motor-1 propeller are drawn.
    assert early.std() > 10
    dark = (early.sum(axis=2) < 200).sum()
    blue = ((early[:, :, 2] > 150) & (early[:, :, 0] < 90) & (early[:, :, 1] < 140)).sum()
    assert dark > 50 and blue > 5, (dark, blue)
    # The drone moved between the two moments.
    assert (np.abs(early - late).sum(axis=2) > 30).sum() > 100


def test_no_free_port_is_a_clear_error(page, monkeypatch, capsys):
    d, _ = page
    import drake_energy.outputs.replay as rp

    def no_port(*args, **kwargs):
        raise RuntimeError("Meshcat failed to open a websocket port")
    monkeypatch.setattr(rp, "Meshcat", no_port)
    assert main(["replay", str(d / "r.json"), "--no-wait"]) == 2
    err = capsys.readouterr().err
    assert "cannot start MeshCat (no free port?)" in err and "Traceback" not in err


def test_side_by_side_and_planar_pages(page, tmp_path):
    """The optimum and the closed-loop baseline in one page; a planar result (two rotors)."""
    d, single = page
    base = tmp_path / "base.json"
    assert main(["baseline", "--goal", "1", "1", "2", "--tf", "6", "--out", str(base)]) == 0
    both = tmp_path / "both.html"
    assert main(["replay", str(d / "r.json"), str(base), "--html", str(both)]) == 0
    assert both.stat().st_size > single.stat().st_size  # two vehicles recorded
    planar = tmp_path / "p.json"
    assert main(["solve", "--vehicle", "planar-morbidi2021", "--knots", "21", "--out",
                 str(planar)]) == 0
    html = tmp_path / "p.html"
    assert main(["replay", str(planar), "--html", str(html)]) == 0
    from pydrake.geometry import SceneGraph

    from drake_energy.models import get_model
    from drake_energy.outputs.replay import QuadrotorGeometry, pose_trajectory
    arms = get_model("planar").rotor_arms  # the planar model draws two rotors
    assert len(QuadrotorGeometry(SceneGraph(), arms).prop_frames) == 2
    r = Result.load(planar)
    poses = pose_trajectory(r).vector_values(r.t)  # (x, y, z, phi, pitch, psi, spins)
    np.testing.assert_allclose(poses[2], r.state("z"), atol=2e-3)  # resampled on 600 points
    np.testing.assert_allclose(poses[4], -r.state("theta"), atol=2e-3)  # pitch = -theta
    assert np.all(poses[1] == 0)


def test_ctrl_c_during_playback_exits_130_without_a_traceback(page):
    import signal
    d, _ = page
    proc = subprocess.Popen([sys.executable, "-m", "drake_energy.cli", "replay",
                             str(d / "r.json")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()  # "MeshCat: http://... (open it; playing ...)"
    assert line.startswith("MeshCat:"), line
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)  # a hang guard (minutes: a loaded machine)
    assert proc.returncode == 130 and "Traceback" not in err, err


def _flight_page(tmp_path, goal, tf):
    from drake_energy import FixedTime, Problem, SolveOptions, phantom2, solve
    from drake_energy.outputs.replay import write_html
    r = solve(Problem(phantom2(), goal, time=FixedTime(tf)), SolveOptions(knots=31))
    html = tmp_path / f"flight{int(goal[0])}.html"
    write_html(r, html)
    return r, html


def _drone_pixels(html, out_dir, tf):
    """Pixels that change while the drone flies (the drone at two moments, opened paused
    there with page.html#t=...), outside the overlay box (bottom left) and MeshCat's
    control bar (top)."""
    a = _screenshot(html, out_dir / "a.png", 3000, f"#t={0.1 * tf:.2f}")
    b = _screenshot(html, out_dir / "b.png", 3000, f"#t={0.5 * tf:.2f}")
    changed = np.abs(a - b).sum(axis=2) > 40
    changed[:30, :] = False  # "Open Controls"
    changed[480:, :400] = False  # the overlay's read-outs change too
    return int(changed.sum())


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                    "(apt-get install chromium)")
@pytest.mark.parametrize("goal, tf", [((10.0, 0.0, 2.0), 8.0), ((60.0, 0.0, 5.0), 30.0)])
def test_the_drone_stays_visible_from_a_10_m_to_a_60_m_flight(tmp_path, goal, tf):
    from drake_energy.outputs.replay import drone_scale, framing
    r, html = _flight_page(tmp_path, goal, tf)
    pixels = _drone_pixels(html, tmp_path, tf)
    # Drawn at true size, a 0.6 m drone on a 60 m flight framed whole covers ~10 pixels.
    assert pixels > 200, pixels
    _, extent, scale = framing([np.vstack([r.state("x"), r.state("y"), r.state("z")])])
    assert scale == pytest.approx(drone_scale(extent)) and (scale > 9 if goal[0] == 60 else
                                                            scale < 2)


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                    "(apt-get install chromium)")
def test_the_page_shows_time_energy_rotor_speeds_and_labels_start_and_goal(page):
    import re
    d, html = page
    dom = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                          "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                          "--no-first-run", f"--user-data-dir={d / 'dom-profile'}",
                          "--window-size=900,600", "--virtual-time-budget=6000", "--dump-dom",
                          html.as_uri() + "#t=3.5"], capture_output=True, text=True,
                         timeout=600).stdout
    readout = re.search(r'id="drake-energy-readout"[^>]*>([^<]*)<', dom).group(1)
    t, e = re.match(r"t (\d+\.\d+) s\s+E (-?\d+) J\s+w( \d+){4} rad/s", readout).groups()[:2]
    r = Result.load(d / "r.json")
    # page.html#t=3.5 opens the flight at 3.5 s: the read-out says the animation's time
    assert float(t) == pytest.approx(3.5, abs=0.01)
    # the energy read-out is the result's energy at that time
    assert float(e) == pytest.approx(np.interp(float(t), r.t, r.state("energy_J")), abs=60)
    for name in ("start", "goal"):
        tag = re.search(rf'<div id="drake-energy-{name}"[^>]*>', dom).group(0)
        assert "display: block" in tag and "left:" in tag, tag
    assert "motor 1" in dom and "collocation" in dom


def test_writing_a_page_announces_no_server(page, tmp_path):
    d, _ = page
    proc = subprocess.run([sys.executable, "-m", "drake_energy.cli", "replay",
                           str(d / "r.json"), "--html", str(tmp_path / "q.html")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0
    assert "listening" not in proc.stdout + proc.stderr and "http" not in proc.stdout


def test_each_flight_of_a_replay_has_its_own_drone(page):
    # Two flights used to register the same frames (quadrotor_body, propeller1..4): the
    # second drone overwrote the first.  Each now has its own frames and body colour.
    from pydrake.geometry import Meshcat

    from drake_energy.outputs.replay import PATH_COLORS, replay
    d, _ = page
    r = Result.load(d / "r.json")
    meshcat = Meshcat()
    replay([r, r], meshcat=meshcat, realtime=False, record=False)
    for i in (0, 1):
        assert meshcat.HasPath(f"/drake/visualizer/quadrotor{i}_body")
        assert meshcat.HasPath(f"/drake/visualizer/quadrotor{i}_propeller4")
    assert PATH_COLORS[0] != PATH_COLORS[1]


@pytest.fixture(scope="module")
def mpc_flight(tmp_path_factory):
    """A re-planned flight (track --controller mpc, 6 re-plans adopted) and its page."""
    d = tmp_path_factory.mktemp("mpc")
    plan, flown, html = d / "s.json", d / "m.json", d / "m.html"
    assert main(["solve", "--goal", "2", "1", "1.5", "--tf", "4", "--knots", "31", "--floor",
                 "none", "--out", str(plan)]) == 0
    assert main(["track", str(plan), "--controller", "mpc", "--wind", "2", "0", "0",
                 "--estimate-wind", "--out", str(flown)]) == 0
    assert main(["replay", str(flown), "--html", str(html)]) == 0
    return Result.load(flown), html


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                    "(apt-get install chromium)")
@pytest.mark.parametrize("moment", [1.2, 3.5])
def test_an_mpc_page_read_out_follows_the_flight_past_the_first_replan(mpc_flight, moment,
                                                                        tmp_path):
    """Each re-planned path's visibility is a clip of its own, ending when the path appears
    (0.5 s for the first): the read-out followed that clip and froze at t 0.50 s."""
    import re
    flown, html = mpc_flight
    assert flown.extra["replanned_paths"][0]["t0"] == pytest.approx(0.5)
    dom = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
                          "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                          "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
                          "--window-size=900,600", "--virtual-time-budget=6000", "--dump-dom",
                          html.as_uri() + f"#t={moment}"], capture_output=True, text=True,
                         timeout=600).stdout
    readout = re.search(r'id="drake-energy-readout"[^>]*>(.*?)</div>', dom).group(1)
    times = [float(t) for t in re.findall(r"t (\d+\.\d+) s", readout)]
    assert len(times) == 2 and times == pytest.approx([moment] * 2, abs=0.01), readout
    flown_e = float(re.findall(r"E (-?\d+) J", readout)[1])  # the flown flight's line
    assert flown_e == pytest.approx(np.interp(moment, flown.t, flown.state("energy_J")), abs=5)


def test_an_mpc_figure_shows_the_error_to_the_plan_in_force(mpc_flight):
    """The tracking panel of a re-planned flight: the distance to the plan in force (what
    the controller tracks) and, dotted, to the original plan; the adoptions marked."""
    import matplotlib
    matplotlib.use("Agg")
    from drake_energy.outputs.plots import plot_tracking
    flown, _ = mpc_flight
    e = flown.extra
    panel = plot_tracking(flown).axes[2]
    lines = {ln.get_label(): ln for ln in panel.get_lines()}
    in_force = lines["to the plan in force"].get_ydata()
    original = lines["to the original plan"].get_ydata()
    assert np.allclose(in_force, 100 * np.asarray(e["tracking_error_m"]))
    assert np.allclose(original, 100 * np.asarray(e["distance_from_original_plan_m"]))
    assert "re-plan adopted" in lines
    # the re-plans move the reference: after the first adoption the two differ
    late = flown.t > e["replan_adopted_at_s"][0] + 0.5
    assert np.max(np.abs(in_force[late] - original[late])) > 1.0  # cm
