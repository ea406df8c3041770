"""A free end time on a fine mesh starts from its coarse optimum (issue 38).

`drake-energy solve --goal 2 1 1 --free-time` (101 knots, the Phantom 2) ran to IPOPT's
3000-iteration limit from the flatness guess: IPOPT's first steps (1e3-1e4 hover speeds per
second in the rotor accelerations) left the guess for rotor accelerations whose collocated
power ran the energy to -17 kJ.  Up the mesh ladder from its 31-knot optimum, each solve
started at IPOPT's interior start (``FreeTime.coarse_start``), it takes 15 + 14 + 15 + 13
iterations and verifies (DESIGN.md, "Measurements behind the design").
"""

import pytest

from drake_energy import SolveOptions, solve
from drake_energy.problems import FreeTime, Problem
from drake_energy.vehicles.files import get_vehicle


def _hop():
    """The CLI's `solve --goal 2 1 1 --free-time` (the floor at z = 0, tf in [0.5, 60] s)."""
    return Problem(get_vehicle("phantom2"), (2.0, 1.0, 1.0), FreeTime(0.5, 60.0))


def test_a_free_time_flight_on_101_knots_starts_from_its_31_knot_optimum():
    coarse = solve(_hop(), SolveOptions(knots=31))
    assert coarse.success, coarse.verification.get("checks")
    # a budget that the runaway spends (it took 3000) and the coarse start does not
    fine = solve(_hop(), SolveOptions(knots=101, iteration_budget=300))
    assert fine.success, (fine.solver_status, fine.verification.get("checks"))
    assert fine.extra["coarse"]["knots"] == 31
    # all its solves within 3x the coarse flight's (measured 57 against 32)
    assert fine.extra["iterations_total"] <= 3 * coarse.extra["iterations_total"]
    # the same flight, the finer mesh's energy a little lower (2794.83 against 2807.24 J)
    assert fine.energy_J == pytest.approx(coarse.energy_J, rel=0.01)
    assert fine.energy_J < coarse.energy_J
    assert fine.tf_s == pytest.approx(coarse.tf_s, abs=0.05)
