import pytest

from drake_energy import scenarios
from drake_energy.pipeline import SolveOptions, solve


@pytest.fixture(scope="session")
def scenario1_result():
    """Scenario 1, [4, 5, 6], psi_f = pi/4, 101 knots, IPOPT (shared by several tests)."""
    return solve(scenarios.scenario1(), SolveOptions(knots=101))
