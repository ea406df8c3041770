"""Real missions (issue 13): drag and wind in the 3D model."""

import numpy as np
import pytest

from drake_energy import FreeTime, Problem, SolveOptions, phantom2, scenarios, solve
from drake_energy.models import get_model


def test_zero_drag_and_still_air_reproduce_the_model_exactly():
    x = np.random.default_rng(0).normal(size=16)
    x[12:16] += 900.0
    a = np.ones(4)
    model = get_model("quadrotor3d")
    plain = model.rhs(x, a, phantom2())
    assert np.array_equal(plain, model.rhs(x, a, phantom2().in_air(drag=(0, 0, 0),
                                                                      wind=(3, 0, 0))))
    dragged = model.rhs(x, a, phantom2().in_air(drag=(0.3, 0.3, 0.3)))
    assert not np.allclose(plain[[1, 3, 5]], dragged[[1, 3, 5]])
    # Isotropic drag is -d (v - wind) whatever the attitude.
    iso = model.rhs(x, a, phantom2().in_air(drag=(0.3, 0.3, 0.3), wind=(1.0, -2.0, 0.5)))
    np.testing.assert_allclose(iso[[1, 3, 5]] - plain[[1, 3, 5]],
                               -0.3 * (x[[1, 3, 5]] - [1.0, -2.0, 0.5]), atol=1e-12)
    # The paper's scenario 1 with explicit zero drag: the same optimum to the last digit.
    p = scenarios.scenario1()
    still = solve(p, SolveOptions(knots=21), verify=False)
    zero = solve(Problem(p.vehicle.in_air(drag=(0, 0, 0), wind=(0, 0, 0)), p.goal, p.time,
                         goal_yaw=p.goal_yaw), SolveOptions(knots=21), verify=False)
    assert zero.energy_J == still.energy_J


def test_a_headwind_costs_more_and_a_tailwind_less_on_a_long_flight():
    def fly(wind):
        v = phantom2().in_air(drag=(0.3, 0.3, 0.3), wind=wind)
        return solve(Problem(v, (40.0, 0.0, 0.0), FreeTime(1.0, 60.0), max_rotor_accel=1000.0),
                     SolveOptions(knots=61))
    still, head, tail = fly((0, 0, 0)), fly((-5, 0, 0)), fly((5, 0, 0))
    for r in (still, head, tail):
        assert r.success, r.verification.get("checks")
    assert head.energy_J > still.energy_J * 1.03 > still.energy_J > tail.energy_J
    assert head.tf_s > still.tf_s > tail.tf_s


@pytest.mark.fast
def test_drag_and_wind_input_is_checked():
    from drake_energy import InputError
    with pytest.raises(InputError, match="--drag coefficients must be >= 0"):
        phantom2().in_air(drag=(-0.1, 0, 0))
    with pytest.raises(InputError, match="--wind needs three finite numbers"):
        phantom2().in_air(wind=(1.0, 2.0))


def test_no_regeneration_costs_what_the_drive_draws():
    """morbidi2021 Case 1, free T: the regenerating optimum spins the rotors down and banks
    their energy; a drive that cannot regenerate pays each motor's e*i where positive.  The
    no-regeneration optimum draws more than the regenerating one nets, less than the
    regenerating trajectory would draw, and the replay's exact integral of max(0, e*i)
    agrees with it."""
    from dataclasses import replace
    p = scenarios.planar_case(1, "free")
    regen = solve(p, SolveOptions(knots=101))
    plain = solve(replace(p, regeneration=False), SolveOptions(knots=101))
    assert regen.success and plain.success, plain.verification.get("checks")
    v = plain.verification
    assert v["energy_accounting"].startswith("e*i > 0 per motor")
    assert plain.energy_J == pytest.approx(v["energy_drawn_resimulated_J"], rel=2e-3)
    from drake_energy.verify import simulate
    regen_drawn = simulate(regen, p.vehicle, drawn=True)["drawn_energy_J"][-1]
    assert regen.energy_J < plain.energy_J < regen_drawn
    assert plain.extra["energy_net_J"] <= plain.energy_J + 1e-6  # regeneration would return
