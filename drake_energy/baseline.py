"""Moved to :mod:`drake_energy.flight.baseline`; this name stays only until
``reports.py`` imports it from there (remove this file and its entry in
``tests/test_layers.py`` then)."""

from .flight.baseline import (BaselineGains, SlidingModeController, attitude_targets,  # noqa: F401
                              simulate_baseline)
