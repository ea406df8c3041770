"""Route choice (issue 28, item 1): candidate routes on different sides of the obstacles,
solved in parallel, the lowest verified energy kept -- the cheapest way round, not the
nearest."""

import json
import subprocess
import sys

import pytest

from drake_energy.pipeline import SolveOptions, solve
from drake_energy.problems import FreeTime, Problem
from drake_energy.problems.routing import candidate_routes, route, route_sides
from drake_energy.problems.scene_files import load_scene
from drake_energy.problems.world import Box, World
from drake_energy.outputs.results import Result
from drake_energy.apps.routes import DEFAULT_ROUTES, solve_routes
from drake_energy.vehicles.files import get_vehicle
from conftest import message_lines

WITHIN = 0.005  # the issue's: the chosen route's energy within 0.5 % of the best found


def _low_wall():
    """A wall 1 m wide and 1.6 m high across a level 10 m flight at 1 m: round its side
    is the shortest route (0.9 m aside against 1.0 m up), over it the cheapest (measured
    1.4 % less: the climb is cheap, its descent partly regenerated)."""
    wall = Box((5.0, 0.0, 0.8), (0.4, 1.0, 1.6))
    return Problem(get_vehicle("phantom2"), (10.0, 0.0, 1.0), FreeTime(1.0, 30.0),
                   start=(0.0, 0.0, 1.0), max_rotor_accel=1000.0, world=World(obstacles=(wall,)))


def _poles():
    return Problem(get_vehicle("phantom2"), (10.0, 0.0, 2.0), FreeTime(1.0, 30.0),
                   max_rotor_accel=1000.0, world=load_scene("poles"))


@pytest.mark.fast
def test_candidates_pass_on_different_sides_and_the_first_is_the_shortest_route():
    p = _poles()
    cands = candidate_routes(p, 5)
    assert len(cands) >= 3
    assert [list(map(float, c)) for c in route(p)] == cands[0]["corners"]
    assert cands[0]["forced"] is None
    sides = [tuple(c["sides"]) for c in cands]
    assert len(set(sides)) == len(sides)  # distinct homotopy classes
    for c in cands[1:]:
        side, j = c["forced"].split(" of obstacle ")
        assert c["sides"][int(j) - 1] == side  # the forced side is the route's
        assert route_sides(p, c["corners"]) == c["sides"]
    plain = [c["length_m"] for c in cands[1:] if c["mirror_of"] is None]
    assert plain == sorted(plain)  # by length, mirror images of earlier routes last
    assert candidate_routes(p, 5) == cands  # the same world, the same list
    assert candidate_routes(p, 1) == cands[:1]
    # every candidate is collision-free
    from drake_energy.problems.routing import ROUTE_MARGIN, segment_clear, world_terms
    terms = world_terms(p)
    for c in cands:
        pts = [p.start, *c["corners"], p.goal]
        assert all(segment_clear(terms, a, b, 0.0) for a, b in zip(pts[:-1], pts[1:]))
    assert ROUTE_MARGIN > 0


def test_the_shortest_route_is_not_the_cheapest_and_the_cheaper_is_chosen():
    p = _low_wall()
    options = SolveOptions(knots=61)
    r = solve_routes(p, options, routes=3)
    cands = r.extra["route_candidates"]
    assert len(cands) == 3 and all(c["success"] for c in cands)
    first, chosen = cands[0], next(c for c in cands if c["chosen"])
    # round the other side is the shortest route's mirror image: solved last
    assert cands[2]["mirror_of"] == 1 and cands[2]["route_sides"] != first["route_sides"]
    assert first["route_sides"] != ["over"]  # the shortest goes round the side ...
    assert chosen["flight_sides"] == ["over"]  # ... the cheapest over the top
    assert r.verification["obstacle_sides"] == ["over"] and r.success
    assert chosen["energy_J"] == min(c["energy_J"] for c in cands if c["success"])
    assert r.energy_J == chosen["energy_J"]
    assert first["energy_J"] > chosen["energy_J"] * (1 + WITHIN)  # not a tie: > 0.5 %
    assert "costs" in first["dropped"] and chosen["dropped"] is None
    assert r.extra["route_choice"]["chosen"] == chosen["index"] != 1
    # the default number of routes finds it too
    assert DEFAULT_ROUTES >= chosen["index"]
    # the listing survives the result file, with each flight's path for the figures
    back = Result.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.extra["route_candidates"][0]["path_m"][0] == pytest.approx([0.0, 0.0, 1.0])
    # the figures and the replay draw the two routes not chosen, faintly
    import matplotlib
    matplotlib.use("Agg")
    from drake_energy.outputs.plots import ALTERNATIVE, plot_path, plot_top_view
    from drake_energy.outputs.replay import alternative_paths, hud_html
    for fig in (plot_top_view([back]), plot_path([back])):
        faint = [ln for ln in fig.axes[0].get_lines() if ln.get_alpha() == ALTERNATIVE["alpha"]]
        assert len(faint) == 2
    assert [label.split(" (")[0] for label, _ in alternative_paths([back])] == [
        f"route {c['index']}" for c in cands if not c["chosen"]]
    assert "other candidate routes (2, not chosen)" in hud_html([back], 1.0)
    # --routes 1 is the shortest route's solve, as before route choice
    one = solve_routes(p, options, routes=1)
    assert "route_candidates" not in one.extra
    assert one.energy_J == pytest.approx(first["energy_J"], rel=1e-9)
    assert one.energy_J == pytest.approx(solve(p, options).energy_J, rel=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("name, goal", [("poles", (10.0, 0.0, 2.0)),
                                        ("courtyard", (14.0, 0.0, 1.0))])
def test_on_the_shipped_scenes_the_default_choice_is_within_half_a_percent_of_the_best(
        name, goal):
    p = Problem(get_vehicle("phantom2"), goal, FreeTime(1.0, 30.0), max_rotor_accel=1000.0,
                world=load_scene(name))
    r = solve_routes(p, SolveOptions(knots=61), routes=DEFAULT_ROUTES + 2)
    cands = r.extra["route_candidates"]
    verified = [c["energy_J"] for c in cands if c["success"]]
    best = min(verified)
    assert r.success and r.energy_J == best
    # candidates come in a fixed order, so --routes N is the first N of this list
    default = min(c["energy_J"] for c in cands[:DEFAULT_ROUTES] if c["success"])
    assert default <= best * (1 + WITHIN), [(c["route"], c["energy_J"]) for c in cands]


def test_cli_lists_the_candidates_and_refuses_bad_input(tmp_path):
    out = tmp_path / "w.json"
    cmd = [sys.executable, "-m", "drake_energy.cli", "solve", "--start", "0", "0", "1",
           "--goal", "10", "0", "1", "--free-time", "--max-rotor-accel", "1000", "--knots",
           "41", "--obstacle", "box", "5", "0", "0.8", "0.4", "1.0", "1.6"]
    run = subprocess.run(cmd + ["--routes", "2", "--out", str(out)], capture_output=True,
                         text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    assert "routes         2 candidates (asked 2;" in run.stdout and "chosen" in run.stdout
    saved = json.loads(out.read_text())
    assert len(saved["route_candidates"]) == 2 and saved["route_choice"]["candidates"] == 2
    assert saved["route_choice"]["default"] is False
    # without --routes the line says the default, not "asked" (the trial's user asked none)
    quiet = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert quiet.returncode == 0, quiet.stderr
    assert f"routes         2 candidates (default {DEFAULT_ROUTES};" in quiet.stdout
    bad = subprocess.run(cmd + ["--routes", "0"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2
    assert message_lines(bad.stderr) == [
        "drake-energy: error: --routes must be an integer >= 1, got 0"]


def test_a_candidate_whose_screen_costs_more_than_the_margin_is_not_solved_fine():
    """The screen (SCREEN_KNOTS knots, unverified) keeps the candidates within SCREEN_MARGIN
    of the cheapest converged screen; the others are listed, with their screen's energy and
    why, and never solved on the asked mesh."""
    from types import SimpleNamespace as NS

    from drake_energy.apps.routes import SCREEN_MARGIN, _explain, _screened

    def screen(e, ok=True):
        return NS(energy_J=e, solver_converged=ok, knots=31, solver_status="kSolutionFound")

    screens = [screen(100.0), screen(100.0 * (1 + SCREEN_MARGIN) - 1e-9), screen(110.0),
               screen(90.0, ok=False)]
    assert _screened(screens) == {0, 1}  # a screen that did not converge is no yardstick
    assert _screened([screen(1.0, ok=False), None]) == {0, 1}  # nothing to compare: all
    entries = [dict(status="screened out" if i in (2, 3) else "kSolutionFound")
               for i in range(4)]
    full = NS(energy_J=99.0, success=True, solver_converged=True)
    _explain(entries, [full, full, None, None], 0, screens)
    assert entries[2]["dropped"].startswith("screened out: costs +10.00 % at 31 knots")
    assert entries[3]["dropped"] == "its 31-knot screen did not converge (kSolutionFound)"


def test_every_candidate_lists_its_screen():
    p = _low_wall()
    r = solve_routes(p, SolveOptions(knots=61), routes=2)
    choice = r.extra["route_choice"]
    assert choice["screen_knots"] == 31 and choice["solved"] >= 1
    for c in r.extra["route_candidates"]:
        assert c["screen_converged"] and c["screen_energy_J"] > 0
        if c["success"]:  # the fine mesh's energy is near its screen's (the margin's premise)
            assert c["energy_J"] == pytest.approx(c["screen_energy_J"], rel=0.03)
