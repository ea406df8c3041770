"""The world the drone flies in (issue 20): floor, geofence, obstacles as problem terms whose
clearance the verification measures on the dense interpolant and the replay."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from drake_energy.apps import scenarios
from drake_energy.core.errors import InputError
from drake_energy.pipeline import SolveOptions, solve
from drake_energy.problems import FixedTime, FreeTime, PlanarProblem, Problem
from drake_energy.problems.scene_files import load_scene
from drake_energy.problems.world import (Box, Cylinder, Sphere, World, clearance_of,
                                         obstacle_from_dict)
from drake_energy.verification.verify import Tolerances, dense_times, verify_result
from drake_energy.vehicles.files import get_vehicle
from conftest import message_lines

SPHERE = Sphere((2.0, 2.5, 3.0), 1.5)  # on scenario 1's straight line, at its middle


def _path(r):
    t = dense_times(r.t)
    x, _ = r.sample(t)
    return x[:, [r.state_names.index(n) for n in ("x", "y", "z")]]


@pytest.mark.fast
def test_smoothed_constraints_never_promise_more_than_the_true_clearance():
    # Boxes and cylinders are constrained by a smoothed face distance; wherever it says
    # "clear", the exact distance keeps the clearance.
    from pydrake.symbolic import Expression, Variable
    rng = np.random.default_rng(0)
    c = 0.4
    shapes = [Box((1.0, -2.0, 3.0), (2.0, 0.5, 4.0), 0.7), Cylinder(0.5, 0.5, 0.3, 0.0, 6.0),
              Sphere((0.0, 0.0, 2.0), 1.0)]
    p = [Variable(f"p{i}") for i in range(3)]
    for shape in shapes:
        g = shape.constraint([Expression(v) for v in p], c)
        P = rng.uniform(-4, 6, (4000, 3))
        kept = np.array([g.Evaluate({p[0]: a, p[1]: b, p[2]: z}) for a, b, z in P]) >= 0
        assert kept.sum() > 1000  # most points are clear
        assert np.all(shape.distance(P[kept]) >= c - 1e-12), shape


@pytest.mark.fast
def test_bad_worlds_and_points_are_refused_in_one_line():
    v = get_vehicle("phantom2")
    with pytest.raises(InputError, match="goal .* below the floor"):
        Problem(v, (4.0, 5.0, -1.0), FreeTime(1, 20))
    with pytest.raises(InputError, match="inside the clearance of the sphere"):
        Problem(v, (2.0, 2.5, 3.0), FreeTime(1, 20), world=World(obstacles=(SPHERE,)))
    with pytest.raises(InputError, match="outside the geofence"):
        Problem(v, (4.0, 5.0, 6.0), FreeTime(1, 20), world=World(geofence=(-1, 3, -1, 6, -1, 7)))
    with pytest.raises(InputError, match="cylinder is for 3D"):
        PlanarProblem(get_vehicle("planar-morbidi2021"), (2.0, 1.0), FreeTime(1, 5),
                      world=World(obstacles=(Cylinder(1, 1, 0.2, 0, 3),)))
    with pytest.raises(InputError, match="radius must be > 0"):
        Sphere((0, 0, 0), -1)
    with pytest.raises(InputError, match="the geofence needs"):
        World(geofence=(1, 0, 0, 1, 0, 1))


@pytest.mark.fast
def test_the_world_is_saved_with_the_result_and_read_back():
    w = World(floor=0.5, geofence=(-5, 5, -5, 5, 0, 9),
              obstacles=(SPHERE, Box((1, 1, 1), (1, 2, 3), 0.2), Cylinder(3, 3, 0.2, 0, 5)))
    d = json.loads(json.dumps(w.describe()))
    assert World.from_dict(d) == w
    with pytest.raises(InputError, match="unknown obstacle kind"):
        obstacle_from_dict({"kind": "cone"})


@pytest.mark.fast
def test_scene_files(tmp_path):
    poles = load_scene("poles")
    assert len(poles.obstacles) == 7 and poles.floor == 0.0
    assert load_scene(str(poles_sdf())).obstacles == poles.obstacles  # SDFormat = TOML
    bad = tmp_path / "bad.toml"
    bad.write_text("[[sphere]]\ncentre = [1, 2, 3]\nradius = -1\n")
    with pytest.raises(InputError, match=r"bad.toml: \[\[sphere\]\] 1: radius must be"):
        load_scene(str(bad))
    bad.write_text("[[box]]\ncentre = [1, 2, 3]\nsize = [1, 1, 1]\ncolour = 'red'\n")
    with pytest.raises(InputError, match="unknown key 'colour'"):
        load_scene(str(bad))
    sdf = tmp_path / "mesh.sdf"
    sdf.write_text(poles_sdf().read_text().replace(
        "<cylinder><radius>0.15</radius><length>6</length></cylinder>",
        "<capsule><radius>0.15</radius><length>6</length></capsule>", 1))
    with pytest.raises(InputError, match="collision geometry 'poles::pole1' is a Capsule"):
        load_scene(str(sdf))
    with pytest.raises(InputError, match="shipped scenes: courtyard, poles"):
        load_scene("nosuch")


def poles_sdf():
    from drake_energy.problems.scene_files import SCENES
    return SCENES / "poles.sdf"


def test_a_sphere_on_the_straight_line_costs_more_and_keeps_its_clearance():
    empty = scenarios.scenario1()
    p = replace(empty, world=World(obstacles=(SPHERE,)))
    r = solve(p, SolveOptions(knots=101))
    v = r.verification
    assert r.success, v["checks"]
    c = clearance_of(p)
    assert c == pytest.approx(0.295 + 0.1)  # the Phantom 2's radius + 0.1 m
    assert v["required_clearance_m"] == c
    assert v["min_clearance_m"] >= c - Tolerances().clearance_m
    dist = SPHERE.distance(_path(r))  # measured here again, on the interpolant
    assert dist.min() >= c - 1e-3
    # the straight line went through the sphere's middle; the optimum goes round it, and
    # that costs energy (a little: a 20 s flight is mostly hover)
    assert r.energy_J > 26237.247 + 1e-3
    assert v["obstacle_sides"][0] in ("left", "right", "over", "under")


def test_the_verification_fails_a_flight_through_an_obstacle_or_the_ground(scenario1_result):
    # The empty-space optimum checked against a world it ignored: the check bites.
    p = replace(scenarios.scenario1(), world=World(obstacles=(SPHERE,)))
    r = replace(scenario1_result, verification={}, extra=dict(scenario1_result.extra))
    report = verify_result(r, p)
    assert not report["checks"]["obstacles"] and not r.success
    assert report["min_clearance_m"] < 0  # straight through it
    assert report["obstacles_closest"] == SPHERE.label()


def test_the_readme_drag_wind_example_stays_above_the_floor():
    # Through the ground (no floor) this flight dove to z = -1.25 m for 9169 J.
    v = get_vehicle("phantom2").in_air(drag=(0.3, 0.3, 0.3), wind=(-5.0, 0.0, 0.0))
    p = Problem(v, (40.0, 0.0, 0.0), FreeTime(0.5, 60.0), max_rotor_accel=1000.0)
    r = solve(p, SolveOptions(knots=61))
    assert r.success, r.verification["checks"]
    assert r.verification["checks"]["floor"]
    assert _path(r)[:, 2].min() >= -1e-3
    assert 9169.0 < r.energy_J < 9300.0
    below = verify_result(replace(r, verification={}),
                          replace(p, world=World(floor=0.5), goal=(40.0, 0.0, 0.5),
                                  start=(0.0, 0.0, 0.5)))
    assert not below["checks"]["floor"]  # the same flight under a floor at 0.5 m


def test_a_wall_with_a_window_is_flown_through():
    # A wall across x = 5 with a 1.6 m x 1.6 m window centred at (5, 0, 3).
    wall = (Box((5.0, -3.4, 3.0), (0.3, 5.2, 6.0)), Box((5.0, 3.4, 3.0), (0.3, 5.2, 6.0)),
            Box((5.0, 0.0, 1.1), (0.3, 1.6, 2.2)), Box((5.0, 0.0, 4.9), (0.3, 1.6, 2.2)))
    p = Problem(get_vehicle("phantom2"), (10.0, 0.0, 3.0), FreeTime(1.0, 30.0),
                start=(0.0, 0.0, 3.0), max_rotor_accel=1000.0, world=World(obstacles=wall))
    r = solve(p, SolveOptions(knots=61))
    assert r.success, r.verification["checks"]
    P = _path(r)
    at = P[np.argmin(np.abs(P[:, 0] - 5.0))]
    assert abs(at[1]) < 0.8 - 0.395 + 1e-3 and abs(at[2] - 3.0) < 0.8 - 0.395 + 1e-3
    assert r.verification["min_clearance_m"] >= 0.395 - 1e-3


def test_a_forest_of_poles_and_an_sdformat_scene():
    p = Problem(get_vehicle("phantom2"), (10.0, 0.0, 2.0), FreeTime(1.0, 30.0),
                max_rotor_accel=1000.0, world=load_scene(str(poles_sdf())))
    r = solve(p, SolveOptions(knots=61))
    assert r.success, r.verification["checks"]
    poles = load_scene("poles").obstacles
    assert min(o.distance(_path(r)).min() for o in poles) >= clearance_of(p) - 1e-3
    assert r.verification["obstacle_sides"].count("over") == 0  # between the poles, not over


def test_a_planar_disc_is_flown_round():
    disc = Sphere((0.0, 5.0), 1.0)
    p = PlanarProblem(get_vehicle("planar-morbidi2021"), (0.0, 10.0), FixedTime(2.6),
                      world=World(obstacles=(disc,)), terminal_weight=None)
    r = solve(p, SolveOptions(knots=61))
    assert r.success, r.verification["checks"]
    x = r.sample(dense_times(r.t))[0]
    P = x[:, [r.state_names.index("x"), r.state_names.index("z")]]
    assert disc.distance(P).min() >= clearance_of(p) - 1e-3


@pytest.mark.fast
def test_a_walled_off_goal_is_refused():
    # The goal inside a closed box of walls: no route keeps the clearance.
    shell = tuple(Box(c, s) for c, s in (
        ((10, 0, 0.2), (4, 4, 0.4)), ((10, 0, 3.8), (4, 4, 0.4)), ((8.2, 0, 2), (0.4, 4, 4)),
        ((11.8, 0, 2), (0.4, 4, 4)), ((10, -1.8, 2), (4, 0.4, 4)), ((10, 1.8, 2), (4, 0.4, 4))))
    p = Problem(get_vehicle("phantom2"), (10.0, 0.0, 2.0), FreeTime(1.0, 30.0),
                world=World(obstacles=shell))
    with pytest.raises(InputError, match="walled off"):
        solve(p, SolveOptions(knots=31))


def test_cli_flies_round_the_sphere_and_the_replay_shows_it(tmp_path):
    out = tmp_path / "s.json"
    run = subprocess.run([sys.executable, "-m", "drake_energy.cli", "solve", "--goal", "4", "5",
                          "6", "--tf", "20", "--obstacle", "sphere", "2", "2.5", "3", "1.5",
                          "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "clearance      1 obstacle: least 0.39" in run.stdout
    d = json.loads(out.read_text())
    assert d["verification"]["min_clearance_m"] >= 0.395 - 1e-3
    assert d["problem"]["world"]["obstacles"][0]["radius"] == 1.5
    from pydrake.geometry import Meshcat

    from drake_energy import Result
    from drake_energy.outputs.replay import replay
    meshcat = Meshcat()
    replay(Result.load(out), meshcat=meshcat, realtime=False, record=False)
    for path in ("obstacle0", "floor", "grid"):
        assert meshcat.HasPath(f"/drake_energy/world/{path}"), path


@pytest.mark.fast
def test_cli_world_flags_refuse_bad_input_in_one_line():
    for args, message in ((["--obstacle", "cone", "1"], "the kinds are sphere, box, cylinder"),
                          (["--obstacle", "box", "1", "2", "3"], "box takes CX CY CZ SX SY SZ"),
                          (["--floor", "low"], "--floor must be a height"),
                          (["--goal", "4", "5", "-6"], "below the floor"),
                          (["--scene", "nosuch"], "no such file")):
        run = subprocess.run([sys.executable, "-m", "drake_energy.cli", "solve", *args],
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 2 and message in run.stderr, (args, run.stderr)
        assert len(message_lines(run.stderr)) == 1


def test_a_pole_rooted_in_the_floor_is_passed_beside_it_not_under_it(tmp_path):
    pole = Cylinder(2.0, 0.0, 0.15, 0.0, 6.0)
    p = Problem(get_vehicle("phantom2"), (4.0, 0.5, 1.0), FixedTime(6.0),
                world=World(obstacles=(pole,)))
    r = solve(p, SolveOptions(knots=41))
    assert r.success, r.verification["checks"]
    assert r.verification["obstacle_sides"] == ["left"]  # y > 0 of the pole, seen to the goal
    # a plot of a 3D flight among obstacles includes the view from above
    from drake_energy.cli import main
    out = tmp_path / "pole.json"
    r.save(out)
    assert main(["plot", str(out), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "pole_top.png").stat().st_size > 10_000


@pytest.mark.fast
def test_a_result_with_a_broken_world_is_refused_on_load(tmp_path):
    from drake_energy import Result
    t = np.linspace(0, 1, 3)
    good = Result.of_trajectory(t=t, state_names=["x"], x=np.zeros((3, 1)), energy=t,
                                input_names=["a"], u=np.zeros((3, 1)),
                                interpolation="first_order_hold", success=True, solver="",
                                solver_status="", iterations=0, solve_time_s=0.0,
                                problem=dict(world=World(obstacles=(SPHERE,)).describe()))
    base = good.to_dict()
    for world, message in (
            (dict(base["problem"]["world"], obstacles=[dict(kind="cone")]),
             "unknown obstacle kind 'cone'"),
            (dict(base["problem"]["world"], obstacles=[dict(kind="sphere", centre=[0, 0, 0],
                                                            radius=-1)]),
             "a sphere's radius must be > 0"),
            (dict(base["problem"]["world"], floor="abc"), "floor must be a height"),
            (dict(base["problem"]["world"], geofence=[1, 2]), "the geofence needs")):
        path = tmp_path / "r.json"
        path.write_text(json.dumps(dict(base, problem=dict(world=world))))
        with pytest.raises(InputError, match=r"field 'problem.world' is not a valid world: "
                                             + message):
            Result.load(path)


@pytest.mark.fast
def test_a_scene_file_error_about_a_shape_names_the_file(tmp_path):
    bad = tmp_path / "poles.toml"
    bad.write_text("[[cylinder]]\nx = 1.0\ny = 0.0\nradius = 0.15\nzmin = 0.0\nzmax = -6.0\n")
    with pytest.raises(InputError, match=r"poles.toml: \[\[cylinder\]\] 1: .*zmax > zmin"):
        load_scene(str(bad))
    with pytest.raises(InputError, match="yaw must be a finite angle"):
        Box((0, 0, 0), (1, 1, 1), float("nan"))


def test_a_thinned_mission_never_cuts_through_a_wall(tmp_path):
    """The courtyard flight, exported with waypoints far apart: every straight leg still
    keeps the clearance (waypoints are kept at the corners the legs would cut)."""
    from drake_energy.outputs.exports import _world_clear, keep_waypoints, setpoints
    p = Problem(get_vehicle("phantom2"), (14.0, 0.0, 1.0), FreeTime(0.5, 60.0),
                max_rotor_accel=1000.0, world=load_scene("courtyard"))
    r = solve(p, SolveOptions(knots=41))
    assert r.success, r.verification["checks"]
    clear = _world_clear(r)
    sp = setpoints(r, 50.0)
    P = np.column_stack([sp["x"], sp["y"], sp["z"]])
    assert not clear(P[0], P[-1])  # the straight line goes through the west wall
    for radius in (0.5, 6.0, 100.0):
        kept = keep_waypoints(P, radius, clear)
        legs = zip([0] + kept[:-1], kept)
        assert all(clear(P[a], P[b]) for a, b in legs), radius
