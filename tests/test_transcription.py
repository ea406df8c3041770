"""Transcription details: the rotor-speed bound between knots."""

import pytest
import numpy as np

from drake_energy.transcription import INNER_CONTROL_POINTS

pytestmark = pytest.mark.fast  # the fast tier: python3 -m pytest -m fast


def test_inner_control_points_bound_the_rotor_speed_inside_an_interval():
    # w(c h) = w0 + h (a0 c + (a1 - a0) c^2 / 2) under a first-order-hold input: its maximum
    # and minimum over the interval lie within the knots and the three control points, and
    # the bound is conservative by at most h |a1 - a0| / 32.
    rng = np.random.default_rng(0)
    c = np.linspace(0.0, 1.0, 2001)
    for _ in range(2000):
        w0, a0, a1 = rng.uniform(0, 1000), rng.uniform(-1000, 1000), rng.uniform(-1000, 1000)
        h = rng.uniform(0.01, 0.5)
        w = w0 + h * (a0 * c + (a1 - a0) * c * c / 2)
        points = [w0 + h * (p0 * a0 + p1 * a1) for p0, p1 in INNER_CONTROL_POINTS] + [w[-1]]
        top, bottom = max(points + [w0]), min(points + [w0])
        assert w.max() <= top + 1e-9 and w.min() >= bottom - 1e-9
        assert top - w.max() <= h * abs(a1 - a0) / 32 + 1e-9
        assert w.min() - bottom <= h * abs(a1 - a0) / 32 + 1e-9
    # Exact where the interval peaks at its middle (a1 = -a0): the middle point is the peak.
    w0, a0, h = 900.0, 800.0, 0.1
    peak = w0 + h * a0 / 4
    assert max(w0 + h * (p0 * a0 - p1 * a0) for p0, p1 in INNER_CONTROL_POINTS) == peak
