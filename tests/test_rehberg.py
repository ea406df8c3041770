"""The field's benchmark (Rehberg et al. 2023, arXiv 2304.14062) and the quaternion rigid
body it needs: the model (norm, hover, a flip upside down without a singularity), the
problems' vocabulary (via states round-trip), the RK4 program (Drake's own evaluation of
its steps against the backend's rebuilt ones) and one benchmark problem solved and checked
by the independent re-integration of verification/rehberg.py."""

import json

import numpy as np
import pytest

from drake_energy.cli import main
from drake_energy.models import get_model, quaternion
from drake_energy.problems.benchmark import (PROBLEMS, REFERENCE_COSTS, BenchmarkProblem,
                                             hover_state)
from drake_energy.problems.terms import term_from_dict, term_to_dict
from drake_energy.problems.via import ViaState
from drake_energy.vehicles.files import get_vehicle
from drake_energy.vehicles.rehberg import CRAZYFLIE20_REHBERG as CF
from drake_energy.verification import rehberg as checker
from conftest import NO_COMPILER



def _rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.mark.fast
def test_the_benchmark_vehicle_has_its_published_constants():
    assert CF.f_max == pytest.approx(0.116739, abs=5e-7)
    assert np.allclose(CF.inertia, (1.61874e-5, 1.61874e-5, 3.23748e-5), rtol=1e-5)
    lo, hi = CF.state_box
    assert hi[10] == 24.5 and lo[2] == 0.0 and hi[2] == 3.0 and hi[3] == 3.0


@pytest.mark.fast
def test_hover_is_an_equilibrium_of_both_layers():
    x = np.array(hover_state((0.3, -0.2, 1.0)))
    assert np.abs(quaternion.benchmark_rhs(x, [CF.f_hover] * 4, CF)).max() < 1e-12
    v = quaternion.with_quaternion(get_vehicle("phantom2"))
    model = get_model("quaternion")
    xs = model.boundary_state(v, (1.0, 2.0, 3.0))
    xs[13:] = v.hover_speed_exact  # the preset rounds its hover speed to whole rpm
    assert tuple(xs[6:10]) == (1.0, 0.0, 0.0, 0.0)  # level, heading 0
    assert np.abs(model.rhs(xs, np.zeros(4), v).astype(float)).max() < 1e-9


@pytest.mark.fast
def test_a_flip_passes_upside_down_with_the_norm_kept_and_no_singularity():
    """A full roll at 2 pi rad/s: at 0.5 s the body is upside down (q = (0, 1, 0, 0), thrust
    pointing down); every attitude has finite angles; the package's kinematics keep |q| = 1
    (the benchmark's own ones drift as RK4 lets them)."""
    v = quaternion.with_quaternion(get_vehicle("crazyflie21"))
    model = get_model("quaternion")
    x = model.boundary_state(v, (0.0, 0.0, 1.0))
    x[10] = 2 * np.pi
    xs, dt = [x], 1e-3

    def f(z):  # the rigid body's attitude only: zero torque, rates held
        d = model.rhs(z, np.zeros(4), v).astype(float)
        d[10:] = 0.0
        return d

    for _ in range(1000):
        xs.append(_rk4(f, xs[-1], dt))
    xs = np.array(xs)
    upside = xs[500, 6:10]
    assert quaternion_distance(upside, (0.0, 1.0, 0.0, 0.0)) < 1e-6
    down = quaternion.rotate(upside, (0.0, 0.0, 1.0))
    assert down[2] == pytest.approx(-1.0, abs=1e-9)
    assert np.abs(np.linalg.norm(xs[:, 6:10], axis=1) - 1).max() < 1e-9
    pose = model.world_pose(dict(zip(model.state_names, xs.T)))
    assert all(np.isfinite(pose[k]).all() for k in ("roll", "pitch", "yaw"))
    assert abs(pose["roll"][500]) == pytest.approx(np.pi, abs=1e-3)


def quaternion_distance(p, q):
    return checker.quaternion_distance(p, q)


@pytest.mark.fast
def test_via_states_and_benchmark_problems_round_trip():
    via = ViaState(50, ("qw", "qx", "qy", "qz"), (0.0, 1.0, 0.0, 0.0))
    assert term_from_dict(json.loads(json.dumps(term_to_dict(via)))) == via
    for p in PROBLEMS.values():
        assert BenchmarkProblem.from_dict(json.loads(json.dumps(p.describe()))) == p
    with pytest.raises(Exception, match="no state"):
        ViaState(3, ("roll",), (1.0,)).indices(quaternion.BENCHMARK_STATE_NAMES)


@pytest.mark.fast
def test_the_checker_and_the_program_integrate_alike_and_a_guess_fails():
    from drake_energy.transcription.rk4 import rk4_step
    from drake_energy.transcription.rk4_guess import benchmark_guess, default_guess
    p = PROBLEMS["flip"]
    x, u = benchmark_guess(p, np.random.default_rng(3))
    for k in (0, 40, 97):
        assert np.allclose(rk4_step(x[k], u[k], p.dt, CF), checker.step(x[k], u[k], p.dt, CF),
                           rtol=0, atol=1e-12)
    report = checker.check(p, *default_guess(p))
    assert not report["success"] and any("dynamics" in f for f in report["failed"])


@pytest.mark.fast
def test_the_lifted_rk4_rows_are_the_same_step_and_the_backend_rebuilds_them():
    """The lifted program (the stages as variables, RK4Program(lifted=True)): at a noisy
    guess with its stages, each step's last 13 rows are the composed program's RK4 defect
    and its stage rows vanish; the backend's rebuilt rows equal Drake's evaluation of them,
    also away from the stages (their rows nonzero)."""
    from drake_energy.solvers import translated_values
    from drake_energy.transcription.rk4 import RK4Program
    from drake_energy.transcription.rk4_guess import benchmark_guess
    p = PROBLEMS["recovery_flight"]
    x, u = benchmark_guess(p, np.random.default_rng(5))
    composed, lifted = RK4Program(p, lifted=False), RK4Program(p, lifted=True)
    z = lifted.initial_guess(x, u)

    def rows(program, z):
        return {b.evaluator().get_description(): (ours, drakes) for b, ours, drakes
                in translated_values(program.prog, z, dynamics=program.dynamics)
                if b.evaluator().get_description().startswith("rk4_")}

    ours = rows(lifted, z)
    theirs = rows(composed, composed.initial_guess(x, u))
    assert len(ours) == len(theirs) == 99
    for name, (o, d) in ours.items():
        assert o.shape == (65,) and np.abs(o - d).max() < 1e-12
        assert np.abs(o[:52]).max() < 1e-14
        assert np.allclose(o[52:], theirs[name][0], rtol=0, atol=1e-13)
    assert max(np.abs(d).max() for _, d in theirs.values()) > 1e-3  # the guess is no flight
    z[lifted.prog.FindDecisionVariableIndices(lifted.K.ravel())] += 0.01
    moved = rows(lifted, z)
    assert min(np.abs(o[:52]).max() for o, _ in moved.values()) > 1e-3
    assert max(np.abs(o - d).max() for o, d in moved.values()) < 1e-12


@pytest.mark.fast
def test_the_flip_guesses_carry_the_extra_turn_the_raw_goal_sign_needs():
    """Each structured flip guess passes the via and the goal with their raw signs, stays
    on the unit sphere, moves continuously (no sign jump between steps) and turns by two
    full turns in all (a flip and a yaw: the quaternion path from 1 back to +1 through a
    half turn); the default is one of them; the other problems get the one default guess."""
    from drake_energy.transcription.rk4_guess import default_guesses, flip_guesses
    p = PROBLEMS["flip"]
    guesses = flip_guesses(p, half_steps=(5, 10, 15, 20))
    assert len(guesses) == 4
    assert [n for n, _ in default_guesses(p)] == ["flip over steps 35..65"]
    for name, (x, u) in guesses:
        q = x[:, 6:10]
        assert np.allclose(q[50], [0, 1, 0, 0], atol=1e-12), name
        assert np.allclose(q[[0, -1]], [1, 0, 0, 0], atol=1e-12), name
        assert np.abs(np.linalg.norm(q, axis=1) - 1).max() < 1e-12
        dots = np.sum(q[1:] * q[:-1], axis=1)
        assert dots.min() > 0.5, name  # no sign jump: each step turns by < 120 degrees
        angle = np.sum(2 * np.arccos(np.clip(dots, -1, 1)))
        assert angle >= 4 * np.pi - 1e-6, name  # at least the two full turns
        assert u.shape == (99, 4)
    for name in ("obstacle_flight", "recovery_flight", "loop", "simple_flight"):
        assert flip_guesses(PROBLEMS[name]) == []
        assert [n for n, _ in default_guesses(PROBLEMS[name])] == ["default"]


@pytest.mark.fast
def test_the_guess_body_rates_are_those_of_its_attitude_path():
    """body_rates inverts qdot = q (x) (0, w) / 2: a steady turn about a tilted axis gives
    its rate about that axis at every step (central differences: O(dt^2)); the recovery's
    default guess turns with the rates of its own attitudes, the loop's (no turn) has none."""
    from drake_energy.transcription.rk4_guess import body_rates, default_guess
    axis, rate, dt = np.array([0.6, 0.0, 0.8]), 3.0, 0.01
    t = np.arange(50) * dt
    q = np.column_stack([np.cos(rate * t / 2), np.outer(np.sin(rate * t / 2), axis)])
    assert np.allclose(body_rates(q, dt)[1:-1], rate * axis, rtol=0, atol=1e-3)
    p = PROBLEMS["recovery_flight"]
    x, _ = default_guess(p)
    assert np.allclose(x[1:-1, 10:13], body_rates(x[:, 6:10], p.dt)[1:-1], atol=0)
    assert np.abs(x[1:-1, 10]).max() > 1.0  # it rights itself about x
    assert not default_guess(PROBLEMS["loop"])[0][:, 10:13].any()


@pytest.mark.slow
def test_the_flip_from_the_default_start_is_at_or_below_the_casadi_reference():
    """The flip from the package's one structured start passes the benchmark's test on the
    independent re-integration, at or below the published CasADi cost of the same
    discretisation."""
    from drake_energy.pipeline.benchmark import solve_rk4
    s = solve_rk4(PROBLEMS["flip"])
    report = checker.check(PROBLEMS["flip"], s.x, s.u)
    assert report["success"], report["failed"]
    assert s.cost <= REFERENCE_COSTS["flip"]["CASADI"] + 1e-9


@pytest.mark.fast
def test_reproduce_refuses_an_unknown_benchmark_problem(capsys):
    assert main(["reproduce", "rehberg2023", "--out", "x", "--only", "barrel_roll"]) == 2
    assert "barrel_roll" in capsys.readouterr().err


@pytest.mark.fast
def test_tracking_a_benchmark_result_is_refused_in_one_line(tmp_path, capsys):
    # the benchmark's result (apps.rehberg.as_result) names its own vehicle, a set of rotor
    # forces with no motor model: nothing a user can pass with --vehicle tracks it
    from types import SimpleNamespace

    from drake_energy.apps.rehberg import as_result
    p = PROBLEMS["loop"]
    x = np.tile(np.asarray(p.x0, float), (p.steps, 1))
    u = np.full((p.steps - 1, 4), CF.m * CF.g / 4)
    s = SimpleNamespace(problem=p, t=p.times, x=x, u=u, checks={"success": True},
                        status="Solve_Succeeded", iterations=1, solve_seconds=0.0,
                        converged=True, cost=0.0, guess="hover", starts=1, blocks="compiled")
    path = tmp_path / "loop.result.json"
    as_result(s).save(path)
    assert main(["track", str(path)]) == 2
    err = capsys.readouterr().err
    assert "has no motor model to track" in err and "--vehicle" not in err, err
    assert len([line for line in err.splitlines() if line.strip()]) == 1


def test_the_loop_solves_below_the_casadi_reference_and_passes_the_benchmarks_test(tmp_path):
    """The package's RK4 program from its default guess: the benchmark's success test on
    the independent re-integration, a cost at or below the published CasADi solution's of
    the same discretisation, and the backend's rebuilt RK4 steps equal Drake's own
    evaluation of them at the solution."""
    from drake_energy.solvers import translated_values
    from drake_energy.transcription.rk4 import RK4Program
    assert main(["reproduce", "rehberg2023", "--out", str(tmp_path), "--only", "loop"]) == 0
    d = json.loads((tmp_path / "loop.json").read_text())
    assert d["state_names"][6:10] == ["qw", "qx", "qy", "qz"] and len(d["t"]) == 100
    assert d["t"][-1] == pytest.approx(0.99 * 6.0)
    x, u = np.array(d["x"]), np.array(d["u"])
    report = checker.check(PROBLEMS["loop"], x, u)
    assert report["success"], report["failed"]
    assert report["max_defect"] < 1e-6
    cost = float(np.sum(u**2))
    assert cost == pytest.approx(d["cost"], rel=1e-12)
    assert cost <= REFERENCE_COSTS["loop"]["CASADI"] + 1e-9
    program = RK4Program(PROBLEMS["loop"])
    system = program.dynamics.system
    from drake_energy.solvers import Dynamics
    dyn = Dynamics(False, system, system.CreateDefaultContext(), PROBLEMS["loop"].dt, rk4=True)
    z = program.initial_guess(x, u)
    pairs = [(ours, drakes) for b, ours, drakes in translated_values(program.prog, z,
                                                                     dynamics=dyn)
             if b.evaluator().get_description().startswith("rk4_")]
    assert len(pairs) == 99
    assert max(np.abs(o - dr).max() for o, dr in pairs) < 1e-12
    assert "| loop | yes |" in (tmp_path / "report.md").read_text()
    # The same solution as a package Result: it reads back, names the quaternion model
    # (the replay draws it), holds the forces in N and no energy, and says it passed.
    from drake_energy.models import find_model
    from drake_energy.outputs.exports import units
    from drake_energy.outputs.replay import pose_trajectory
    from drake_energy.outputs.results import Result
    r = Result.load(tmp_path / "loop.result.json")
    assert r.success and r.problem["kind"] == "rehberg2023" and r.method == "rk4"
    assert find_model(r).name == "quaternion"
    assert np.array_equal(r.x[:, :13], x) and np.array_equal(r.u[:-1], u)
    assert r.extra["cost_N2"] == pytest.approx(cost, rel=1e-12) and r.energy_J == 0.0
    assert units(r)["f1"] == "N"
    pose = pose_trajectory(r)
    assert np.allclose(pose.value(r.t[20]).ravel()[:3], [1.0, 1.0, 1.5], atol=1e-3)  # sampled
    # its figures are titled with its cost, not an "energy 0.0 J" it does not have, and
    # draw no power or energy panel (the zero column is not a measured energy)
    import matplotlib
    matplotlib.use("Agg")
    from drake_energy.outputs.plots import plot_histories, plot_path
    states, path = plot_histories(r), plot_path([r])
    for title in (states.get_suptitle(), path.axes[0].get_title()):
        assert f"cost {cost:.6g} N^2 (sum of squared rotor forces" in title, title
        assert "energy 0.0 J" not in title
    labels = [ax.get_ylabel() for ax in states.axes]
    assert "power [W]" not in labels and "energy [kJ]" not in labels
    assert "rotor forces [N]" in labels  # the benchmark's actions, with their unit


@pytest.mark.fast
def test_a_package_problem_carries_via_states_through_its_description():
    """The benchmark's loop posed for the Crazyflie 2.1 on the quaternion body (BLDC
    energy): its via states, the spheres and the quaternion vehicle survive describe() /
    Problem.from_dict, and the via knots fall on the benchmark's steps."""
    from drake_energy.apps.rehberg import bldc_problem
    from drake_energy.problems import Problem
    p = bldc_problem(PROBLEMS["loop"], get_vehicle("crazyflie21"))
    assert [v.knot for v in p.extra_terms] == [20, 40, 60, 80]
    assert p.model.name == "quaternion" and p.time.tf == pytest.approx(0.99 * 6.0)
    back = Problem.from_dict(json.loads(json.dumps(p.describe())))
    assert back.extra_terms == p.extra_terms
    assert back.model.name == "quaternion"
    with pytest.raises(Exception, match="knots do not fall"):
        bldc_problem(PROBLEMS["loop"], get_vehicle("crazyflie21"), knots=30)
    with pytest.raises(Exception, match="via steps"):  # 34 knots: every third step
        bldc_problem(PROBLEMS["loop"], get_vehicle("crazyflie21"), knots=34)


def test_scenario_1_on_the_full_rigid_body_is_within_half_a_percent_of_the_paper():
    """morbidi2016 scenario 1 flown by the quaternion body (body rates, not eq. 4's Euler
    rates): verified, within 0.5 % of the published 26237.25 J, the knots on |q| = 1."""
    import dataclasses

    from drake_energy import SolveOptions, solve
    from drake_energy.apps import scenarios
    p = scenarios.scenario1()
    r = solve(dataclasses.replace(p, vehicle=quaternion.with_quaternion(p.vehicle)),
              SolveOptions(knots=101))
    paper = scenarios.MORBIDI2016["scenario1_energy"].value
    assert r.success, r.verification.get("checks")
    assert abs(r.energy_J - paper) / paper < 0.005
    q = r.x[:, [r.state_names.index(n) for n in ("qw", "qx", "qy", "qz")]]
    assert np.abs(np.linalg.norm(q, axis=1) - 1).max() < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("vehicle, length", [("crazyflie21", 1.0), ("phantom2", 16.0)])
def test_the_crazyflie_and_the_phantom_2_flip_with_the_bldc_motor_verified(vehicle, length):
    """The benchmark's flip (Froude-scaled by 16 for the Phantom 2: 22.4 m in 10.69 s)
    with rotor speeds as states and the BLDC electrical energy as the objective: the
    package's verification (the replay's energy, the defects, the bounds, the via) passes,
    the body is upside down at the via's knot and upright at both ends, and no rotor turns
    backwards.  (``python benchmarks/bench_rehberg.py --bldc VEHICLE [--length 16] --only
    flip`` prints it beside the sum-of-squares optimum.)"""
    from drake_energy.apps.rehberg import bldc_maneuver
    r, s = bldc_maneuver("flip", get_vehicle(vehicle), length=length)
    assert s.checks["success"]
    assert r.success and r.verification["passed"], r.verification.get("warnings")
    assert r.problem["model"] == "quaternion"
    q = r.x[:, [r.state_names.index(n) for n in ("qw", "qx", "qy", "qz")]]
    up = np.array([quaternion.rotate(qk, (0.0, 0.0, 1.0))[2] for qk in q])
    assert up[50] < -0.999 and up[0] > 0.999 and up[-1] > 0.999
    assert r.verification["via_50_error"] < 1e-3
    assert r.verification["min_rotor_speed_rad_s"] > -1e-3
    assert r.tf_s == pytest.approx(0.99 * 2.7 * np.sqrt(length))
    assert r.energy_J > 0 and r.verification["energy_rel_error"] < 0.002


@NO_COMPILER
def test_compiled_blocks_solve_as_the_virtual_machine_does(tmp_path, monkeypatch):
    """The steps' derivative blocks compiled to C (solvers.compiled, into a fresh cache
    directory) give the loop the same IPOPT iterations and the same solution as CasADi's
    virtual machine evaluating them: the same arithmetic."""
    from drake_energy.solvers import clear_cache
    from drake_energy.transcription.rk4 import solve_benchmark
    monkeypatch.setenv("DRAKE_ENERGY_CACHE", str(tmp_path))
    clear_cache()
    fast = solve_benchmark(PROBLEMS["loop"], compiled=True)
    assert fast.blocks == "compiled"
    assert len(list((tmp_path / "compiled").glob("blocks_*.so"))) == 1
    slow = solve_benchmark(PROBLEMS["loop"], compiled=False)
    assert slow.blocks == "virtual machine"
    assert fast.converged and slow.converged
    assert fast.iterations == slow.iterations
    assert np.abs(fast.x - slow.x).max() < 1e-9 and np.abs(fast.u - slow.u).max() < 1e-9


@pytest.mark.fast
def test_without_a_compiler_the_blocks_stay_in_the_virtual_machine_and_say_why(
        tmp_path, monkeypatch):
    """No C compiler (CC names none): load() returns the functions it was given, they
    evaluate as before, and last_fallback() names the missing compiler; nothing is left
    in the cache."""
    import casadi as ca

    from drake_energy.solvers import compiled
    monkeypatch.setenv("DRAKE_ENERGY_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    w = ca.SX.sym("w", 2)
    f = ca.Function("fallback_probe", [w], [ca.sin(w[0]) * w[1]])
    (g,) = compiled.load([f])
    assert g is f and float(g([0.5, 2.0])) == pytest.approx(2 * np.sin(0.5), abs=1e-15)
    assert "no C compiler" in compiled.last_fallback()
    assert not list(tmp_path.rglob("*.so"))


@pytest.mark.fast
@pytest.mark.parametrize("args, message", [
    (["--out", "", "--only", "flip"], "--out is empty: give a folder name"),
    (["--out", "x", "--quick"], "--quick has no effect on rehberg2023"),
    (["--out", "x", "--only", "flip", "lop"], "unknown rehberg2023 problem 'lop'"),
])
def test_reproduce_refuses_an_empty_out_a_quick_and_an_unknown_problem_among_several(
        args, message, capsys):
    """An empty --out (it had written into the working directory), --quick (it did
    nothing for the benchmark) and a typo among several --only problems: one line, 2."""
    assert main(["reproduce", "rehberg2023", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.fast
def test_the_report_notes_blocks_left_in_the_virtual_machine():
    """report.md ends with a note naming why the RK4 blocks were not compiled; none when
    every solution's were."""
    from types import SimpleNamespace

    from drake_energy.apps.rehberg import blocks_notes
    fast = SimpleNamespace(blocks="compiled")
    slow = SimpleNamespace(blocks="virtual machine: not compiled (OSError: no C compiler "
                                  "'/no/cc')")
    assert blocks_notes([fast, fast]) == []
    (note,) = blocks_notes([fast, slow, slow])
    assert "(not compiled (OSError: no C compiler '/no/cc'))" in note
    assert "times as slow as compiled" in note


@pytest.mark.fast
def test_reproduce_solves_a_problem_asked_twice_once():
    """--only flip flip: the problem once (it was solved, listed and drawn twice)."""
    from argparse import Namespace

    from drake_energy.cli.reproduce import check
    args = Namespace(paper="rehberg2023", only=["flip", "loop", "flip"], quick=False)
    check(args)
    assert args.only == ["flip", "loop"]
