"""The program's units come from the vehicle and the mission (issue 38, item 1)."""

import math

import pytest

from drake_energy.apps import scenarios
from drake_energy.models.dynamics import hover_power
from drake_energy.pipeline import SolveOptions, solve
from drake_energy.problems import FixedTime, Problem
from drake_energy.transcription import Transcription, scaling_for
from drake_energy.vehicles.files import get_vehicle


def _hop():
    """The Crazyflie hop of the issue: solve --vehicle crazyflie21 --goal 2 0 1 --tf 4."""
    return Problem(vehicle=get_vehicle("crazyflie21"), goal=(2.0, 0.0, 1.0),
                   time=FixedTime(4.0), world=scenarios.PAPERS_WORLD)


@pytest.mark.fast
def test_the_units_are_the_vehicles_and_the_missions():
    for problem in (scenarios.scenario1(), _hop()):
        s = scaling_for(problem, 31)
        v = problem.vehicle
        assert s.rotor_speed_rad_s == v.hover_speed
        assert s.hover_power_W == pytest.approx(hover_power(v), rel=1e-12)
        assert s.interval_s == pytest.approx(problem.time.tf / 30, rel=1e-12)
        assert s.energy_J == pytest.approx(hover_power(v) * problem.time.tf / 30, rel=1e-12)
        assert s.length_m == pytest.approx(math.dist(problem.start, problem.goal))
    # the Crazyflie's unit is its own, not the Phantom 2's (~1000x less power)
    ratio = scaling_for(scenarios.scenario1(), 31).energy_J / scaling_for(_hop(), 31).energy_J
    assert 500 < ratio < 2000
    rows = dict(scaling_for(_hop(), 101).describe())
    assert "J" in rows["energy (state, objective)"] and "rad/s" in rows["rotor speed"]


@pytest.mark.fast
def test_without_regeneration_and_free_time_steps_the_energy_state_rides_at_its_size():
    """The objective (the drawn energies) keeps the interval's hover energy; the net energy
    state, carried along, takes the whole flight's P_h T where the steps are variables."""
    from dataclasses import replace
    free = replace(scenarios.planar_case(1, "free"), regeneration=False)
    s = scaling_for(free, 101)
    p_h, tf = hover_power(free.vehicle), free.tf_guess()
    assert s.objective_unit_J == pytest.approx(p_h * tf / 100, rel=1e-12)
    assert s.energy_J == pytest.approx(p_h * tf, rel=1e-12)
    rows = dict(s.describe())
    assert "rides along" in rows["energy state"] and "J" in rows["energy (objective, drawn)"]
    for same in (scenarios.planar_case(1, "free"),  # regenerating: the state is the objective
                 replace(scenarios.planar_case(3, "compare"), regeneration=False)):  # fixed T
        u = scaling_for(same, 101)
        assert u.objective_J is None and u.objective_unit_J == u.energy_J
        assert u.energy_J == pytest.approx(hover_power(same.vehicle) * same.tf_guess() / 100,
                                           rel=1e-12)
    tr = Transcription(free, SolveOptions(knots=21))
    assert tr.objective_unit == tr.scaling.objective_unit_J < tr.energy_unit


def test_the_transcription_holds_its_scaling_and_the_energy_comes_back_in_joules():
    p = scenarios.scenario1()
    tr = Transcription(p, SolveOptions(knots=21))
    assert tr.scaling == scaling_for(p, 21)
    assert tr.energy_unit == tr.scaling.energy_J
    r = solve(p, SolveOptions(knots=31), verify=False)
    assert r.energy_J == pytest.approx(26237.27, abs=0.05)  # the unit is undone exactly


def test_the_crazyflie_hop_takes_at_most_1_5x_the_iterations_of_scenario_1():
    # IPOPT's iterations are deterministic (not wall time).  31 knots: 5 against 4 (8
    # against 5 from IPOPT's own start, every bound multiplier 1: the 1.5x of issue 38
    # missed); with the Phantom 2's fixed 1 kJ unit it took 44 (and 507 at 101 knots).
    reference = solve(scenarios.scenario1(), SolveOptions(knots=31), verify=False)
    hop = solve(_hop(), SolveOptions(knots=31), verify=False)
    assert reference.solver_converged and hop.solver_converged
    assert hop.iterations <= 1.5 * reference.iterations, (hop.iterations,
                                                          reference.iterations)
    assert hop.energy_J == pytest.approx(27.926, abs=0.01)
    assert reference.energy_J == pytest.approx(26237.27, abs=0.05)


@pytest.mark.fast
def test_a_hard_ended_fixed_time_flight_starts_ipopt_from_small_bound_multipliers():
    from dataclasses import replace

    from drake_energy.pipeline.steps import interior_start
    from drake_energy.problems import FreeTime
    from drake_energy.problems.modes import START_MULTIPLIERS_MU
    hop, options = _hop(), SolveOptions(knots=31)
    mu = hop.time.start_multipliers
    assert mu == START_MULTIPLIERS_MU
    started = interior_start(options, mu)
    assert started.mu_init == mu and started.mu_strategy == "adaptive"
    assert ("bound_mult_init_method", "mu-based") in started.solver_options
    # free time keeps IPOPT's own start (and the planner a soft end's: Planner._solve)
    assert FreeTime(2.0, 8.0).start_multipliers is None
    assert scenarios.planar_case(3, "compare").terminal_weight
    # as does a caller's barrier or start, and another solver
    for own in (replace(options, mu_init=1e-2), replace(options, solver="drake-ipopt"),
                replace(options, solver_options=(("bound_mult_init_method", "constant"),))):
        assert interior_start(own, mu) == own
