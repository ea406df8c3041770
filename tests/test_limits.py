"""Flights that ride the rotor-speed limit converge (issue 19, item 7).

The fixed-time Phantom 2 flight below spun rotor 4 at w_max for a while; IPOPT corrected the
inertia of the Lagrangian every iteration (delta_w 1e-2..1e2, while the objective's curvature
in kJ is 1e-5..3e-3) and crawled: at 101 knots 3000 iterations (228 s) without converging,
600 within the limit below (measured before the fix; 81 knots took 78 + 148 iterations, 51
and 61 knots converged).  Solved with the objective scaled (pipeline.rotor_bounds, N - 1
times its unit), it takes 12 + 13 iterations at 101 knots (0.7 s in IPOPT).
"""

from dataclasses import replace

import numpy as np
import pytest

from drake_energy import SolveOptions, solve
from drake_energy.apps import scenarios
from drake_energy.pipeline.rotor_bounds import limit_objective_scale, rides_rotor_limit
from drake_energy.problems import FixedTime, FreeTime, Problem
from drake_energy.vehicles.files import get_vehicle


def _riding():
    return Problem(get_vehicle("phantom2"), (-3.786, -9.498, 9.206), FixedTime(6.573),
                   goal_yaw=-0.36)


def test_only_fixed_time_3d_flights_at_the_limit_are_solved_scaled():
    assert rides_rotor_limit(_riding(), None)
    assert rides_rotor_limit(Problem(get_vehicle("phantom2", mass=1.458),
                                     (-3.942, -1.457, 13.993), FixedTime(7.369)), None)
    # the published flights keep IPOPT's unscaled objective (and their numbers)
    assert not rides_rotor_limit(scenarios.scenario1(), None)
    assert not rides_rotor_limit(scenarios.scenario2(), None)
    assert not rides_rotor_limit(scenarios.planar_case(2, "t_min"), None)  # planar
    assert not rides_rotor_limit(scenarios.mission("M1", "q1"), None)  # free time
    assert not rides_rotor_limit(replace(_riding(), time=FreeTime(2.0, 20.0)), None)


@pytest.mark.parametrize("p, energy", [
    (_riding(), 8660.73),  # rotor 4 at w_max
    # the 1.458 kg climb: thrust/weight 1.17, the flatness guess clipped at w_max
    (Problem(get_vehicle("phantom2", mass=1.458), (-3.942, -1.457, 13.993), FixedTime(7.369)),
     10781.60)], ids=["yawing flight", "heavy climb"])
def test_a_fixed_time_flight_riding_the_rotor_limit_converges_in_few_iterations(p, energy):
    r = solve(p, SolveOptions(knots=101, max_iterations=300))
    assert r.success, r.solver_status  # before: 600 iterations here, not converged
    assert r.extra["objective_scale"] == limit_objective_scale(r.knots)
    assert "unscaled" not in r.extra  # scaled from the start, not after a failure
    total = r.iterations + sum(s["iterations"] for s in r.extra.get("passes", []))
    assert total <= 60, total  # 12 + 13 each
    assert r.energy_J == pytest.approx(energy, abs=0.01)
    # it does ride the limit, and keeps it between the knots too
    w_max = p.vehicle.w_max
    assert np.max(r.x[:, p.model.rotors]) > w_max - 0.5
    assert r.verification["max_rotor_speed_rad_s"] <= w_max + 1.0
    assert r.extra["rotor_speed_overshoot_between_knots_rad_s"] <= 0.1


def test_a_fixed_time_flight_the_guess_misses_is_solved_scaled_after_a_failure(monkeypatch):
    # the safety net: the unscaled solve fails (here: cut at 15 iterations; 26 from the
    # flatness guess with the bound multipliers' mu-based start, 34 before it), the scaled
    # one converges (12).  The guess "misses" the limit for the planner too, so no 31-knot
    # start (from it the flight converges unscaled, in 12).
    import drake_energy.pipeline.planner as planner
    import drake_energy.pipeline.rotor_bounds as rb
    for module in (rb, planner):
        monkeypatch.setattr(module, "rides_rotor_limit",
                            lambda problem, guess, route=None: False)
    r = solve(_riding(), SolveOptions(knots=101, max_iterations=15))
    assert r.success, r.solver_status
    assert r.extra["unscaled"]["iterations"] == 15
    assert r.extra["objective_scale"] == limit_objective_scale(r.knots)


def test_a_flight_near_its_minimum_time_starts_from_31_knots():
    """Reliability limits seed 1011 (1.11 x its minimum time): from the flatness guess at 101
    knots 426 + 16 iterations with mu at its floor; from its 31-knot optimum 16 + 13."""
    p = Problem(get_vehicle("phantom2"), (8.232, -7.692, 5.901), FixedTime(5.387),
                goal_yaw=1.0794)
    r = solve(p, SolveOptions(knots=101))
    assert r.success, r.solver_status
    assert r.extra["coarse"]["knots"] == 31
    total = r.iterations + sum(s["iterations"] for s in r.extra.get("passes", []))
    assert total <= 60, total
    assert np.max(r.x[:, p.model.rotors]) > p.vehicle.w_max - 0.5  # it rides the limit
    assert r.verification["max_rotor_speed_rad_s"] <= p.vehicle.w_max + 1.0


def test_a_fastest_flight_that_crawls_is_solved_again_scaled(monkeypatch):
    """Reliability limits seed 1003's fastest flight (1.49 kg climbing 11 m): 1317 iterations
    unscaled (49.6 s), 201 scaled.  After MIN_TIME_FIRST unscaled iterations (here 30, to keep
    the test short) it is solved again with the objective scaled."""
    import drake_energy.pipeline.rotor_bounds as rb
    from drake_energy.pipeline import minimum_time
    monkeypatch.setattr(rb, "MIN_TIME_FIRST", 30)
    p = Problem(get_vehicle("phantom2", mass=1.4871), (0.3339, 0.0888, 10.9828),
                FixedTime(10.0), goal_yaw=0.294)
    r = minimum_time(p)
    assert r.solver_converged, r.solver_status
    assert r.extra["unscaled"]["iterations"] == 30
    assert r.extra["objective_scale"] == limit_objective_scale(r.knots)
    assert r.tf_s == pytest.approx(4.9602, abs=1e-3)
