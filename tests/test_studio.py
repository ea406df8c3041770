"""The studio: sliders re-solve the flight warm, infeasible requests keep the last good
flight with their reason, the page in a real browser (Playwright on Debian's chromium)."""

import os
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

from drake_energy.cli import main
from drake_energy.outputs.results import Result
from drake_energy.apps.scenarios import scenario1

# Hang guards only (no timing is asserted): a studio's solve and a browser's round trip take
# several times their quiet time with two CPU-bound jobs beside them on two cores (load 12
# measured during issue 40's trial), so the bounds are minutes, not the seconds they need.
HANG_S = 300.0
HANG_MS = int(1000 * HANG_S)
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
try:
    import playwright.sync_api  # noqa: F401
    PLAYWRIGHT = True
except ImportError:
    PLAYWRIGHT = False
BROWSER_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--no-first-run", "--disable-sync",
                "--disable-quic", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"]


@pytest.fixture
def studio(tmp_path):
    from drake_energy.apps.studio import Studio
    s = Studio(scenario1(), save_dir=tmp_path)
    yield s
    s.close()


def test_a_slider_re_solves_warm_and_an_infeasible_request_keeps_the_last_good_flight(studio):
    s = studio
    assert s.wait_idle()
    first = s.result
    assert first.success and first.tf_s == pytest.approx(20.0)
    # Three moves before the studio reads the page: they coalesce into ONE solve, of the last
    s.set(tf=18.0)
    s.set(tf=16.0)
    s.set(tf=15.0, goal_z=7.0)
    solves = len(s.timings)
    assert s.step()  # reads, solves, draws
    assert len(s.timings) == solves + 1
    r = s.result
    assert r is not first and r.tf_s == pytest.approx(15.0) and s.problem.goal[2] == 7.0
    # hover dominates: 15 s of it cost about 3/4 of 20 s
    assert r.energy_J == pytest.approx(0.75 * first.energy_J, rel=0.02)
    assert not r.verification  # drawn first, verified in the next step
    assert s.step() and r.success and r.verification["passed"]
    # The solve was warm: from the last flight, few iterations
    assert r.iterations <= 15
    # An obstacle across the path: the flight goes round it, with its clearance
    s.press("add")
    assert s.wait_idle()
    around = s.result
    assert len(s.problem.world.obstacles) == 1 and around.success
    assert around.verification["min_clearance_m"] >= around.verification[
        "required_clearance_m"] - 1e-3
    # The goal inside that obstacle: refused with its one-line reason, the flight kept
    o = s.problem.world.obstacles[0]
    s.set(goal_x=o.centre[0], goal_y=o.centre[1], goal_z=o.centre[2])
    assert s.wait_idle()
    assert "inside the clearance of the sphere" in s.message
    assert s.result is around and s.problem.goal == (4.0, 5.0, 7.0)
    assert "inside the clearance" in s.readout()["message"]
    # a refused request leaves the sliders on the flight shown (its reason still said)
    assert s.sliders["goal_z"] == 7.0 and s.sliders["goal_x"] == 4.0
    # An end time shorter than the fastest flight: refused with that time, and undone on the
    # sliders, so the next button is not refused for it (it was, with the old reason)
    s.set(tf=0.5)
    assert s.wait_idle()
    assert "this flight needs" in s.message and s.result is around
    assert s.sliders["tf"] == pytest.approx(around.tf_s)
    s.press("vehicle")
    assert s.wait_idle()
    assert s.message == "" and s.result is not around and s.result.success
    assert s.result.vehicle != around.vehicle and s.result.tf_s == pytest.approx(around.tf_s)
    # undo: back to the flight before (the obstacle's), then the one before it
    s.press("undo")
    assert s.wait_idle() and s.result is around
    s.press("undo")
    assert s.wait_idle() and s.result is r and not s.problem.world.obstacles


def test_save_writes_a_result_replay_export_and_track_take(studio, tmp_path):
    s = studio
    s.set(payload_kg=0.2)
    s.press("save")
    assert s.wait_idle()
    (path,) = s.saved
    r = Result.load(path)
    assert r.success and r.problem["mass_kg"] == pytest.approx(1.5)
    assert main(["export", str(path), "--format", "csv", "--out", str(tmp_path / "f.csv")]) == 0
    from drake_energy.apps.studio import problem_of_result
    p = problem_of_result(r)  # its problem back, for track's re-plans and the studio
    assert p.vehicle.m == pytest.approx(1.5) and p.goal == (4.0, 5.0, 6.0)


def test_wind_another_vehicle_free_end_time_and_fly_it(studio):
    s = studio
    assert s.wait_idle()
    still = s.result
    s.set(wind_speed=4.0, wind_dir_deg=180.0)  # blowing towards -x: a headwind
    assert s.wait_idle()
    assert s.problem.vehicle.wind == pytest.approx((-4.0, 0.0, 0.0), abs=1e-9)
    assert s.result.success and s.result.energy_J > still.energy_J  # holding against it
    s.press("vehicle")  # q1: its file has no drag for the wind to act through
    assert s.wait_idle()
    assert "wind acts through drag" in s.message and s.problem.vehicle.name == "phantom2"
    # the refused press is not kept: still air alone is the phantom's flight, then q1's
    s.set(wind_speed=0.0)
    assert s.wait_idle()
    assert s.problem.vehicle.name == "phantom2" and s.message == "" and s.result.success
    s.press("vehicle")
    assert s.wait_idle()
    assert s.problem.vehicle.name == "q1" and s.message == "" and s.result.success
    s.press("free")
    assert s.wait_idle()
    assert s.problem.kind == "free_time" and s.result.success and s.result.tf_s < 15.0
    s.press("fly")
    assert s.wait_idle()
    assert "flown in closed loop" in s.readout()["flown"]
    assert s.meshcat.HasPath("/studio/flown")  # the flown path, and its drone beside the plan's
    assert s.meshcat.HasPath("/drake/visualizer/quadrotor1_body")


def test_a_flight_drawn_before_its_verification_and_one_that_fails_it(tmp_path,
                                                                       monkeypatch):
    from drake_energy.apps.studio import Studio, scene_problem, work
    from drake_energy.apps.studio.view import UNVERIFIED_RGBA, VERIFIED_RGBA
    # The clearance at the knots only (not inside the intervals, no margin): 31 knots are
    # too few for the poles' clearance between knots, so the first flight fails it
    monkeypatch.setattr(work, "INTERIOR_POINTS", ())
    monkeypatch.setattr(work, "WORLD_MARGIN", 0.0)
    s = Studio(scene_problem("poles"), save_dir=tmp_path)
    try:
        assert s.step()  # the first flight, drawn before its verification: purple
        assert s.result.knots == 31 and not s.verified
        assert s._view.path_rgba == UNVERIFIED_RGBA
        out = s.readout()
        assert out["status"] == "verifying" and "verification: verifying ..." in out["lines"]
        assert any(line.endswith("(not verified)") for line in out["lines"])
        # the verification says so, the read-out says what failed, and the path stays
        # purple while the studio refines the mesh on its own
        assert s.step() and not s.result.success
        out = s.readout()
        assert "verification: NOT verified: obstacles (refining the mesh)" in out["lines"]
        assert s._view.path_rgba == UNVERIFIED_RGBA and not out["success"]
        report = s.result.verification  # the read-out's clearance is the verification's
        assert out["clearance_m"] == report["min_clearance_m"]
        assert report["min_clearance_m"] < report["required_clearance_m"] - 1e-3
        assert not any("tolerance" in line for line in out["lines"])
        assert s.wait_idle()
        assert len(s.problem.world.obstacles) == 7 and s.result.solver_converged
        # then replaced by the refined flight, verified: orange
        assert s.result.success and s.result.knots > 31 and s.verified
        assert s._view.path_rgba == VERIFIED_RGBA
        assert "verification: verified" in s.readout()["lines"]
    finally:
        s.close()


def test_a_scene_and_its_obstacle_sliders(tmp_path):
    from drake_energy.apps.studio import Studio, scene_problem
    s = Studio(scene_problem("poles"), save_dir=tmp_path)
    try:
        assert s.step() and s.result.knots == 31  # drawn
        # its clearance kept inside every interval too: verified on its 31 knots
        assert s.step() and s.verified and s.result.knots == 31
        clear = s.result.verification["min_clearance_m"]
        assert clear >= s.result.verification["required_clearance_m"] - 1e-3
        assert s.wait_idle()
        assert len(s.problem.world.obstacles) == 7
        s.set(selected=3)  # the pole on the straight line: its sliders show it
        assert s.wait_idle()
        assert s.sliders["obstacle_y"] == pytest.approx(0.0) and s.requested.selected == 3
        s.set(obstacle_size=0.5)  # a thicker pole: the flight keeps its clearance of it
        assert s.wait_idle()
        pole = s.problem.world.obstacles[3]
        assert pole.radius == pytest.approx(0.5)
        P = np.array([s.result.state(n) for n in "xyz"]).T
        assert pole.distance(P).min() > 0.3  # clear of the surface at the knots
        s.press("remove")  # that pole gone: six left, the next one selected
        assert s.wait_idle()
        assert len(s.problem.world.obstacles) == 6 and pole not in s.problem.world.obstacles
        assert s.requested.selected == 2 and s.result.solver_converged
    finally:
        s.close()


@pytest.mark.fast
def test_the_battery_line_uses_the_results_battery_block_else_the_pack():
    from types import SimpleNamespace

    from drake_energy.apps.studio import battery_text
    p = scenario1()
    r = SimpleNamespace(energy_J=20779.2, battery=None)
    assert battery_text(r, p) == "uses 10.0 % of the pack (208 kJ)"  # 11.1 V x 18720 A s
    r.battery = {"soc_end": 0.873}
    assert battery_text(r, p) == "battery 87.3 % at the end"
    r.battery = {"discharge_percent": 11.67}
    assert "11.7 % of its available charge" in battery_text(r, p)


@pytest.mark.fast
def test_bad_studio_input_is_one_line(tmp_path, capsys):
    assert main(["studio", "--knots", "2"]) == 2
    assert main(["studio", str(tmp_path / "none.json")]) == 2
    assert main(["studio", "--scene", "nowhere"]) == 2
    err = capsys.readouterr().err
    assert "--knots must be" in err and "none.json does not exist" in err
    assert "Traceback" not in err
    from drake_energy.apps.studio import Studio
    with pytest.raises(Exception, match="3D flights"):
        from drake_energy.apps.scenarios import planar_case
        Studio(planar_case(1))


def test_ctrl_c_stops_the_studio_with_130(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "drake_energy.cli", "studio", "--save-dir",
                             str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=os.getcwd())
    line = proc.stdout.readline()
    assert line.startswith("studio: http://localhost:"), line
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=HANG_S)  # a hang guard, not a timing assertion
    assert proc.returncode == 130 and "Traceback" not in err, err


def _path(page):
    """The drawn path's vertices in the page's three.js scene."""
    return page.evaluate("""() => {
        const n = viewer.scene_tree.find(["studio", "path", "<object>"]);
        return n.object && n.object.geometry ?
            Array.from(n.object.geometry.attributes.position.array) : null; }""")


def _readout(page) -> str:
    return page.inner_text("#studio-readout")


@pytest.mark.skipif(CHROMIUM is None or not PLAYWRIGHT,
                    reason="needs Debian's chromium (apt-get install chromium) and the "
                           "playwright Python package (pip install playwright; its browser "
                           "download is not used)")
def test_the_page_in_chromium_moves_a_slider_solves_saves(tmp_path):
    from playwright.sync_api import sync_playwright

    from drake_energy.apps.studio import Studio
    s = Studio(scenario1(), save_dir=tmp_path)
    url = s.show()
    try:
        assert s.wait_idle()
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM,
                                        args=BROWSER_ARGS + ["--window-size=1280,800"])
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(url)
            page.wait_for_function("() => document.body.dataset.energy", timeout=HANG_MS)
            page.wait_for_function("() => viewer.scene_tree.find(['studio', 'path', "
                                   "'<object>']).object.geometry", timeout=HANG_MS)
            before, energy0 = _path(page), s.result.energy_J
            assert f"energy {energy0:.1f} J in 20.00 s" in _readout(page)
            page.click(".dg .close-button")  # Open Controls
            # A second tab on the same studio, closed while the first goes on
            other = browser.new_page()
            other.goto(url)
            other.wait_for_function(f"() => document.body.dataset.energy == '{energy0}'",
                                    timeout=HANG_MS)  # the same studio, the same read-out
            other.close()
            # Move the end-time slider as a person does (its number box), wait for the path
            box = page.locator("li.cr.number", has=page.locator(
                ".property-name", has_text="end time [s]")).locator("input")
            box.fill("14")
            box.press("Enter")
            page.wait_for_function(f"() => document.body.dataset.energy != '{energy0}'",
                                   timeout=HANG_MS)
            page.wait_for_function("""(before) => {
                const a = viewer.scene_tree.find(["studio", "path", "<object>"]).object
                    .geometry.attributes.position.array;
                return a.some((v, i) => Math.abs(v - before[i]) > 1e-3); }""",
                                   arg=before, timeout=HANG_MS)  # the path message arrived
            after = _path(page)
            r = s.result
            assert r.tf_s == pytest.approx(14.0) and r.energy_J < 0.8 * energy0
            # the page's scene holds the new path: other vertices, the same start
            assert after is not None and len(after) == len(before)
            assert np.abs(np.subtract(after, before)).max() > 1e-3
            page.wait_for_function("() => document.getElementById('studio-readout')"
                                   ".innerText.includes('verification: verified')",
                                   timeout=HANG_MS)
            assert f"energy {r.energy_J:.1f} J in 14.00 s" in _readout(page)
            # An obstacle across the path: the read-out gives the least clearance
            page.locator("li.cr.function", has=page.locator(
                ".property-name", has_text="add obstacle")).click()
            page.wait_for_function("() => document.getElementById('studio-readout')"
                                   ".innerText.includes('least clearance')", timeout=HANG_MS)
            # The solve button (verified, mesh refined), then save; first the studio is idle
            page.wait_for_function("() => !document.getElementById('studio-busy').innerText"
                                   " && /verification: (verified|NOT)/.test(document."
                                   "getElementById('studio-readout').innerText)",
                                   timeout=HANG_MS)
            revision = page.evaluate("() => document.body.dataset.revision")
            page.locator("li.cr.function", has=page.locator(
                ".property-name", has_text="solve (verified")).click()
            page.wait_for_function(f"() => document.body.dataset.revision != '{revision}'"
                                   " && !document.getElementById('studio-busy').innerText",
                                   timeout=HANG_MS)
            assert "verification: verified" in _readout(page)
            page.locator("li.cr.function", has=page.locator(
                ".property-name", has_text="save flight")).click()
            page.wait_for_function("() => document.getElementById('studio-saved')"
                                   ".innerText.includes('saved')", timeout=HANG_MS)
            page.evaluate("() => window.scrollTo(0, 0)")  # a click may have scrolled
            page.wait_for_timeout(500)
            shot = tmp_path / "studio.png"
            page.screenshot(path=str(shot))
            if os.environ.get("DRAKE_ENERGY_STUDIO_SCREENSHOT"):  # the README's picture
                page.screenshot(path=os.environ["DRAKE_ENERGY_STUDIO_SCREENSHOT"])
            browser.close()
        (saved,) = s.saved
        flight = Result.load(saved)
        assert flight.success and flight.tf_s == pytest.approx(14.0)
        assert main(["replay", str(saved), "--html", str(tmp_path / "saved.html")]) == 0
        from PIL import Image
        img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        orange = ((img[:, :, 0] > 180) & (img[:, :, 1] > 60) & (img[:, :, 1] < 150)
                  & (img[:, :, 2] < 80)).sum()
        assert img.std() > 10 and orange > 20, orange  # not blank; the orange path drawn
    finally:
        s.close()


def test_close_cancels_only_the_studios_own_solve(tmp_path, monkeypatch):
    """Closing a studio while it solves cancels its planner's token, and no other solve of
    the process: a planner solving in another thread meanwhile ends as it does alone."""
    import threading

    from drake_energy import Planner, SolveOptions, solve
    from drake_energy.apps.studio import Studio, studio as studio_module
    monkeypatch.setattr(studio_module, "CLOSE_WAIT_S", 0.0)  # cancel at once
    options = SolveOptions(knots=31)
    alone = solve(scenario1(), options)
    s = Studio(scenario1(), save_dir=tmp_path)
    token = s._planner.token
    solving, closed, other_started = threading.Event(), threading.Event(), threading.Event()
    run = s._planner.run

    def held_run(tr):  # the studio's first solve waits, in its thread, for the close
        solving.set()
        assert token._cancelled.wait(HANG_S)
        return run(tr)
    s._planner.run = held_run

    def hold(stats):  # the other planner, at its first iteration, waits for the close
        if stats["iteration"] == 1:
            other_started.set()
            assert closed.wait(HANG_S)
        return False
    other = Planner(scenario1(), options, progress=hold)
    out = {}
    thread = threading.Thread(target=lambda: out.update(result=other.solve()))
    try:
        s.show()
        assert solving.wait(HANG_S)
        thread.start()
        assert other_started.wait(HANG_S)
    finally:
        s.close()
        closed.set()
    thread.join(120)
    assert token.cancelled and not other.cancelled
    assert not s._planner.cancelled  # the studio's next session starts uncancelled
    r = out["result"]
    assert r.success and r.iterations == alone.iterations
    assert r.energy_J == pytest.approx(alone.energy_J, rel=1e-9)


def test_a_newer_move_stops_the_running_solve_at_its_iteration(studio):
    """A slider moved while a solve runs stops it at the iteration that sees the move; the
    stopped solve is never shown, the newer request is solved next."""
    s = studio
    planner = s._planner
    hook, calls = planner.progress, []

    def move_at_first_iteration(stats):  # the page's slider moves during the first solve
        calls.append(stats["iteration"])
        if len(calls) == 1:
            s.set(tf=15.0)
        return hook(stats)
    planner.progress = move_at_first_iteration
    assert s.step()  # the first flight: stopped at its first iteration
    assert calls == [1] and s.result is None and s.message == ""
    assert not planner.cancelled  # the session goes on for the newer request
    planner.progress = hook
    assert s.step()  # the newer request, solved
    assert s.result.tf_s == pytest.approx(15.0) and s.result.solver_converged
    assert s.wait_idle() and s.result.success and s.verified
    assert not s._session.flights.history  # the stopped solve was never a flight
    # A button pressed while a solve runs stops it too; the stopped request is solved next
    calls.clear()

    def press_at_first_iteration(stats):
        calls.append(stats["iteration"])
        if len(calls) == 1:
            s.press("save")
        return hook(stats)
    planner.progress = press_at_first_iteration
    s.set(tf=16.0)
    assert s.step() and calls == [1] and s.result.tf_s == pytest.approx(15.0)
    planner.progress = hook
    assert s.step()  # the stopped request solved, then saved
    assert s.result.tf_s == pytest.approx(16.0) and len(s.saved) == 1


def test_numbers_are_rounded_for_people(studio):
    s = studio
    assert s.wait_idle()
    s.set(payload_kg=0.1 + 0.2)  # 0.30000000000000004
    assert s.wait_idle()
    assert s.requested.payload_kg == 0.3 and s.sliders["payload_kg"] == 0.3
    lines = s.readout()["lines"]
    assert "phantom2 (1.60 kg with a payload of 0.3 kg) to (4, 5, 6) m, fixed end time" in lines
    assert not any("0000" in line for line in lines)
    assert s.problem.vehicle.m == pytest.approx(1.6, abs=1e-12)


@pytest.mark.fast
def test_the_readout_says_verified_only_with_every_check():
    from types import SimpleNamespace

    from drake_energy.apps.studio.controls import Controls, Slider
    from drake_energy.apps.studio.flights import Flight
    from drake_energy.apps.studio.readout import clearance_text, number, readout
    assert Slider("p", "p", 0.0, 2.0, 0.05).rounded(0.1 + 0.2) == 0.3
    assert Slider("d", "d", -180.0, 180.0, 5.0).rounded(44.99999999) == 45.0
    assert number(0.30000000000000004) == "0.3" and number(-0.001) == "0" and number(14) == "14"
    # 0.3949 m where 0.40 m is needed does not read as "0.39 (needs 0.40)" nor as kept
    assert clearance_text(0.3949, 0.4, "a wall", False) == (
        "least clearance 0.395 m (needs 0.400 m) to a wall")
    assert clearance_text(1.2, 0.4, "a wall", True) == (
        "least clearance 1.20 m (needs 0.40 m) to a wall")
    p = scenario1()
    report = dict(checks=dict(defects=True, obstacles=False), min_clearance_m=0.3949,
                  required_clearance_m=0.4, min_clearance_obstacle="a wall")
    r = SimpleNamespace(energy_J=10311.93, tf_s=4.85, verification=report, success=False,
                        solver_converged=True, battery=None, solve_time_s=0.5, iterations=9,
                        knots=31)
    flight = Flight(Controls.of(p, "phantom2"), p, r)
    flight.checked()
    state = dict(revision=1, busy="", message="", saved="", flown="")
    out = readout(flight, state)
    assert not out["verified"] and out["status"] == "failed"
    assert "verification: NOT verified: obstacles" in out["lines"]
    assert "energy 10311.9 J in 4.85 s (not verified)" in out["lines"]
    r.success, report["checks"]["obstacles"], report["min_clearance_m"] = True, True, 0.3995
    flight.checked()
    out = readout(flight, state)
    assert out["verified"] and "verification: verified" in out["lines"]
    assert any("within the check's tolerance" in line for line in out["lines"])


def test_a_slider_solve_holds_the_units_of_the_flight_it_starts_from():
    """A free end time's guess follows the goal, and the energy unit (transcription.scaling)
    follows that guess: a slider solve warm from the shown flight holds that flight's units,
    so its plant's numbers are the same and its dynamics are not walked again; the solve
    button's full solve has its problem's own units."""
    import dataclasses
    from drake_energy.apps.studio.work import Work
    from drake_energy.problems.modes import FreeTime
    from drake_energy.solvers import expressions
    from drake_energy.transcription import SolveOptions
    from drake_energy.transcription.scaling import scaling_for
    base = dataclasses.replace(scenario1(), time=FreeTime(5.0, 30.0))
    work = Work(base, SolveOptions(knots=21), news=lambda: False)
    first = work.solve(base, None)
    units = work.planner.solved_scaling
    assert first.solver_converged and units == scaling_for(base, 21)
    moved = dataclasses.replace(base, goal=(4.5, 5.0, 6.0))
    assert scaling_for(moved, 21).energy_J != units.energy_J  # its own would differ
    walked = len(expressions._WALKED)
    second = work.solve(moved, first)
    assert second.solver_converged and work.planner.solved_scaling is units
    assert len(expressions._WALKED) == walked
    assert second.x[-1, [0, 2, 4]] == pytest.approx([4.5, 5.0, 6.0], abs=1e-6)
    full = work.solve(moved, second, full=True)  # (its mesh may be refined)
    assert work.planner.solved_scaling == scaling_for(moved, len(full.t))


def test_a_slider_move_restarts_the_program_it_had():
    """A move of the goal or the end time restarts the shown flight's program (its boxes set
    again, its solver translation kept: no transcription, no translation) and is, within
    IPOPT's tolerance, the solve of that problem's program transcribed afresh from the same
    guess and multipliers; a moved obstacle or a wind transcribes anew."""
    import dataclasses
    from drake_energy.apps.studio.controls import Controls
    from drake_energy.apps.studio.work import Work
    from drake_energy.problems import FixedTime
    from drake_energy.transcription import SolveOptions, Transcription, interpolate_result
    base = scenario1()
    work = Work(base, SolveOptions(knots=21), news=lambda: False)
    shown = work.solve(base, None)
    assert shown.solver_converged
    planner = work.planner
    _, pairs, kept = planner.program
    translation = kept._kept["translation"]
    for change in (dict(goal=(4.5, 5.2, 5.8), goal_yaw=0.5), dict(time=FixedTime(17.0))):
        moved = dataclasses.replace(base, **change)
        multipliers = work._multipliers[1]
        got = work.solve(moved, shown)
        assert got.solver_converged, got.solver_status
        assert planner.program[2] is kept and kept._kept["translation"] is translation
        fresh = Transcription(moved, work.options, between_knots=pairs,
                              interior_points=planner.interior_points,
                              world_margin=planner.world_margin, scaling=kept.scaling,
                              variable_steps=True)
        fresh.set_initial_guess(*interpolate_result(shown))
        planner.multipliers = multipliers
        want = fresh.extract(planner.run(fresh))
        assert want.solver_converged and want.iterations == got.iterations
        # the goal reached, the end time kept: the restart's boxes are the new problem's
        assert got.x[-1, [0, 2, 4]] == pytest.approx(moved.goal, abs=1e-6)
        assert got.t[-1] == pytest.approx(moved.time.tf_bounds[1], rel=1e-12)
        # positions [m], velocities [m/s], angles [rad], rotor speeds [rad/s]: IPOPT's 1e-6
        np.testing.assert_allclose(got.x, want.x, rtol=0, atol=1e-6)
        assert got.energy_J == pytest.approx(want.energy_J, rel=1e-9)
        shown = got
    windy = work.problem(dataclasses.replace(Controls.of(base, base.vehicle.name),
                                             wind_speed=2.0))  # the plant's numbers
    assert work.solve(windy, shown).solver_converged and planner.program[2] is not kept


def test_a_goal_restart_only_where_its_box_is_all_that_reads_the_goal():
    """Transcription.restart moves a hard goal's box; a soft end (morbidi2021's terminal
    penalty, the goal in the objective) is transcribed anew, the program left as it was."""
    import dataclasses
    from drake_energy.apps.scenarios import planar_case
    from drake_energy.transcription import SolveOptions, Transcription
    o = SolveOptions(knots=11)
    for hard in (True, False):
        p = planar_case(1, hard_terminal=hard)
        tr = Transcription(p, o, variable_steps=True)
        moved = dataclasses.replace(p, goal=(p.goal[0] + 0.5, p.goal[1]))
        box = tr._final_boxes[0][0].evaluator() if hard else None
        assert tr.restart(moved) is hard and tr.problem is (moved if hard else p)
        if hard:  # x is the planar state's first: the goal's box holds the new x
            assert box.lower_bound()[0] == box.upper_bound()[0] == pytest.approx(
                p.goal[0] + 0.5)
