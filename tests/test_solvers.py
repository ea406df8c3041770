"""The exact-Hessian backend: every rebuilt binding equals Drake's own, duals follow Drake's
convention, refusals name the binding, and it reaches Drake's IPOPT's optimum."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.planning import DirectCollocation
from pydrake.solvers import IpoptSolver, MathematicalProgram

from drake_energy import FixedEnergy, FreeTime, InputError, solvers
from drake_energy.apps import scenarios
from drake_energy.pipeline import SolveOptions, rotor_speed_overshoot, solve
from drake_energy.transcription import Transcription
from conftest import NO_COMPILER


pytestmark = pytest.mark.fast  # the fast tier: python3 -m pytest -m fast


def _random_point(tr, rng):
    """Decision variables near the flight's scales: states around the boundary values,
    inputs and time steps of the right size (positive steps)."""
    prog, mt = tr.prog, tr.mt
    x = rng.normal(0.0, 0.3, prog.num_vars())
    for k in range(tr.options.knots):
        idx = prog.FindDecisionVariableIndices(mt.state(k))
        x[idx] += np.append(tr.problem.x_start / np.where(
            np.isin(np.arange(tr.model.n_x), range(tr.model.rotors.start,
                                                    tr.model.rotors.stop)), tr.w_ref, 1.0),
            0.0)
    if isinstance(mt, DirectCollocation):
        for k in range(tr.options.knots - 1):
            i = prog.FindDecisionVariableIndex(mt.time_step(k)[0])
            x[i] = rng.uniform(0.05, 0.3)
    return x


CASES = {
    "3d collocation fixed time": (lambda: scenarios.scenario1(), {}),
    "3d collocation free time, bounds between knots": (
        lambda: scenarios.mission("M4", "q1"), dict(between_knots="all")),
    "3d collocation fixed time, bounds between knots": (
        lambda: scenarios.scenario1(), dict(between_knots="all")),
    "3d collocation energy budget with effort": (
        lambda: replace(scenarios.scenario3(), time=FixedEnergy(22e3, effort_weight=1e-6)), {}),
    "3d transcription (Euler)": (lambda: scenarios.scenario1(), dict(method="transcription")),
    "3d collocation fixed time, uneven mesh": (
        lambda: scenarios.scenario1(), dict(mesh=(0.1, 0.3, 0.2, 0.15, 0.15, 0.1))),
    "3d collocation free time, uneven mesh, bounds between knots": (
        lambda: scenarios.mission("M1", "q2"),
        dict(mesh=(0.1, 0.3, 0.2, 0.15, 0.15, 0.1), between_knots="all")),
    "planar collocation fixed time": (lambda: scenarios.planar_case(1, "t_min"), {}),
    "planar collocation free time": (lambda: scenarios.planar_case(2, "free"), {}),
    "planar transcription (Euler)": (lambda: scenarios.planar_case(1, "t_min"),
                                      dict(method="transcription")),
    "planar collocation free time, no regeneration (template rows)": (
        lambda: replace(scenarios.planar_case(1, "free"), regeneration=False), {}),
    "3d collocation fixed time, no regeneration (template rows)": (
        lambda: replace(scenarios.scenario1(), regeneration=False), {}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_rebuilt_binding_equals_drakes_eval(case):
    make, kw = CASES[case]
    options = {k: v for k, v in kw.items() if k != "between_knots"}
    tr = Transcription(make(), SolveOptions(knots=7, **options),
                       between_knots=kw.get("between_knots"))
    dyn = tr.dynamics()  # the solver's rows: collocation defects scaled by the interval
    assert dyn.row_scale is None or set(dyn.row_scale) == {tr.scaling.interval_s}
    rng = np.random.default_rng(1)
    kinds = set()
    for _ in range(3):
        x = _random_point(tr, rng)
        for binding, ours, drakes in solvers.translated_values(tr.prog, x, dynamics=dyn,
                                                               templates=tr.templates):
            kinds.add(type(binding.evaluator()).__name__)
            np.testing.assert_allclose(ours, drakes, rtol=1e-10, atol=1e-10,
                                       err_msg=str(binding))
        ours_cost, drakes_cost = solvers.translated_cost(tr.prog, x, dynamics=dyn,
                                                         templates=tr.templates)
        assert ours_cost == pytest.approx(drakes_cost, rel=1e-10, abs=1e-10)
    # The dynamic constraints were among them (Hermite-Simpson or Euler defects).
    assert kinds & {"DirectCollocationConstraint", "Constraint"}
    if not tr.problem.regeneration:
        assert "ExpressionConstraint" in kinds


def _qp():
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(2, "x")
    prog.AddQuadraticCost(np.eye(2), np.zeros(2), x)  # x'x / 2
    lin = prog.AddLinearConstraint(np.array([[1.0, 1.0]]), [1.0], [np.inf], x)
    box = prog.AddBoundingBoxConstraint(-np.inf, 0.2, x[0])
    return prog, x, lin, box


def test_duals_follow_drakes_convention():
    # d(optimal cost)/d(bound), as Drake's own IpoptSolver reports them.
    prog, x, lin, box = _qp()
    ours = solvers.solve_program(prog, SolveOptions())
    drakes = IpoptSolver().Solve(prog)
    assert ours.is_success() and ours.solver == "ipopt"
    np.testing.assert_allclose(ours.GetSolution(x), [0.2, 0.8], atol=1e-7)
    assert ours.get_optimal_cost() == pytest.approx(0.34, abs=1e-7)
    for binding in (lin, box):
        np.testing.assert_allclose(ours.GetDualSolution(binding),
                                   drakes.GetDualSolution(binding), atol=1e-6)
    assert ours.GetDualSolution(lin)[0] == pytest.approx(0.8, abs=1e-6)  # lower bound active


def test_a_binding_without_symbolic_form_is_refused_by_name():
    prog, x, _, _ = _qp()

    def opaque(v):
        return np.array([float(v[0]) ** 3])  # float() refuses a symbolic variable

    prog.AddConstraint(opaque, [0.0], [1.0], x[:1], description="my opaque constraint")
    with pytest.raises(solvers.UnsupportedBinding, match="Constraint constraint "
                                                         r"\(my opaque constraint\)"):
        solvers.solve_program(prog, SolveOptions())
    assert issubclass(solvers.UnsupportedBinding, InputError)  # the CLI exits 2 on it


def test_collocation_needs_the_plant():
    tr = Transcription(scenarios.scenario1(), SolveOptions(knots=5))
    with pytest.raises(solvers.UnsupportedBinding, match="DirectCollocationConstraint"):
        solvers.solve_program(tr.prog, SolveOptions())


def test_exact_hessian_reaches_drakes_ipopt_optimum_on_scenario1():
    p = scenarios.scenario1()
    exact = solve(p, SolveOptions(knots=31), verify=False)
    drake = solve(p, SolveOptions(knots=31, solver="drake-ipopt"), verify=False)
    assert exact.solver_converged and drake.solver_converged
    assert exact.energy_J == pytest.approx(drake.energy_J, rel=1e-6)
    assert exact.iterations < drake.iterations
    assert exact.solver_name.startswith("IPOPT (CasADi")


def test_programs_of_one_structure_share_one_built_solver():
    # Mass, goal and bounds are parameters of the built solver: a 1.2 kg flight reuses the
    # 1.3 kg one's and gives exactly what a freshly built solver gives.  (At exactly 1 kg
    # Drake's expressions simplify 1/m away: another structure, built anew.)
    solvers.clear_cache()
    a = solve(scenarios.scenario1(), SolveOptions(knots=21), verify=False)
    lighter = scenarios.scenario1(mass=1.2)
    b = solve(lighter, SolveOptions(knots=21), verify=False)
    assert not a.extra["solver_cached"] and b.extra["solver_cached"]
    solvers.clear_cache()
    fresh = solve(lighter, SolveOptions(knots=21), verify=False)
    assert not fresh.extra["solver_cached"]
    assert b.energy_J == pytest.approx(fresh.energy_J, rel=1e-12)
    assert b.energy_J < a.energy_J - 1000  # the lighter vehicle: a different optimum


def test_free_time_program_with_quadratic_rows_converges():
    # The between-knot rotor bounds of a free-time flight are QuadraticConstraints.
    p = replace(scenarios.mission("M1", "q2"), time=FreeTime(1.0, 20.0))
    tr = Transcription(p, SolveOptions(knots=31), between_knots="all")
    tr.set_initial_guess(*p.model.flat_guess(p, p.tf_guess()))
    r = tr.extract(tr.solve())
    assert r.solver_converged, r.solver_status
    assert rotor_speed_overshoot(r, p) < 1e-3


def test_walked_functions_are_shared_only_by_equal_expressions():
    """A re-plan walks the same templates again in new Variables: the walk is kept by the
    printed expressions (17 significant digits, exact), so a constant that differs in its
    last digit is its own; equal expressions share one function and their constants."""
    from pydrake.symbolic import Variable, sqrt
    from drake_energy.solvers.expressions import Template, template_function

    def template(c):
        p = [Variable(f"t_p{i}") for i in range(2)]
        return Template(tuple(p), (), (sqrt((p[0] - c) ** 2 + p[1] ** 2) - 0.5,))

    key_a, F_a, values_a = template_function(template(0.3))
    key_b, F_b, values_b = template_function(template(0.3))
    key_c, _, values_c = template_function(template(0.30000000000000004))
    assert F_a is F_b and values_a == values_b  # walked once
    assert key_c == key_a  # the same structure (one built solver) ...
    assert values_c != values_a  # ... its own numbers
    assert -0.30000000000000004 in values_c and -0.3 in values_a


def test_a_warm_start_needs_the_same_structure():
    """The multipliers of a solve start IPOPT on a program of the same structure (and the
    same optimum is found); on another structure the solve is cold."""
    p = scenarios.scenario1()

    def run(knots, warm=None):
        tr = Transcription(p, SolveOptions(knots=knots))
        tr.set_initial_guess(*p.model.flat_guess(p, p.tf_guess()))
        out = tr.solve(warm=warm)
        return out, tr.extract(out)

    cold, a = run(21)
    assert not cold.warm and cold.multipliers is not None
    warm, b = run(21, cold.multipliers)
    assert warm.warm and b.solver_converged
    assert b.energy_J == pytest.approx(a.energy_J, rel=1e-6)
    other, c = run(25, cold.multipliers)
    assert not other.warm and c.solver_converged


def test_a_warm_solve_reuses_the_nlp_its_cold_solve_assembled():
    """A warm start's IPOPT options build another solver, on the NLP (and its derivative
    functions) the cold solve of the same structure assembled: the same numbers as a warm
    solve on a freshly assembled NLP, to the last bit."""
    from drake_energy.solvers import ipopt
    p = scenarios.scenario1()

    def run(warm=None):
        tr = Transcription(p, SolveOptions(knots=21))
        tr.set_initial_guess(*p.model.flat_guess(p, p.tf_guess()))
        return tr.solve(warm=warm)

    solvers.clear_cache()
    cold = run()
    warm = run(cold.multipliers)
    assert warm.warm and not warm.cached  # another solver (its options) ...
    assert len(ipopt._BUILT) == 2 and len(ipopt._NLPS) == 1  # ... on the one NLP
    solvers.clear_cache()
    fresh = run(cold.multipliers)
    assert len(ipopt._NLPS) == 1 and fresh.iterations == warm.iterations
    assert fresh.get_optimal_cost() == warm.get_optimal_cost()
    assert np.array_equal(fresh.multipliers[1], warm.multipliers[1])


def test_the_progress_stats_compute_the_constraint_violation_when_read():
    """A progress hook gets every iteration's stats; the constraint violation (a pass over
    every row) is computed when the hook reads it, by key or by get, and is IPOPT's: large
    at the start of a cold solve, within the tolerance at its end."""
    p = scenarios.scenario1()
    seen = []

    def hook(stats):
        unread = "constraint_violation" not in stats
        seen.append((stats["iteration"], unread, stats.get("constraint_violation"),
                     stats["constraint_violation"]))
        return False

    tr = Transcription(p, SolveOptions(knots=21))
    tr.set_initial_guess(*p.model.flat_guess(p, p.tf_guess()))
    out = tr.solve(progress=hook)
    assert out.is_success() and len(seen) == out.iterations + 1
    assert all(unread and by_get == by_key >= 0 for _, unread, by_get, by_key in seen)
    assert [i for i, *_ in seen] == list(range(1, len(seen) + 1))
    assert seen[0][3] > 1e-3 and seen[-1][3] <= 1e-8


@NO_COMPILER
def test_compiled_blocks_give_the_same_solve_of_a_package_flight(tmp_path, monkeypatch):
    """SolveOptions(compiled=True) (solve --compile): every group's blocks compiled into a
    fresh cache, scenario 1's free-time flight takes the same iterations to the same
    energy and states as in CasADi's virtual machine (a structure of its own: not the
    uncompiled solver reused)."""
    monkeypatch.setenv("DRAKE_ENERGY_CACHE", str(tmp_path))
    solvers.clear_cache()
    problem = replace(scenarios.scenario1(), time=FreeTime(5.0, 40.0))
    a = solve(problem, SolveOptions(knots=21), verify=False)
    b = solve(problem, SolveOptions(knots=21, compiled=True), verify=False)
    assert not b.extra["solver_cached"]
    assert list((tmp_path / "compiled").glob("blocks_*.so"))
    assert b.iterations == a.iterations
    assert b.energy_J == pytest.approx(a.energy_J, rel=1e-10)
    assert np.abs(np.asarray(b.x) - np.asarray(a.x)).max() < 1e-6
