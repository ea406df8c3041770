"""Impossible or absurd inputs are refused at once, in one line, with the number the user
needs (issue 19): exit 2, no traceback, no solver run to its limit."""

import pytest

from drake_energy.cli import main

pytestmark = pytest.mark.fast


@pytest.mark.parametrize("args, message", [
    (["--free-time", "--tf-max", "1"], "needs more than 1.24 s: 8.77 m from rest to rest"),
    (["--goal", "1e6", "0", "0", "--free-time"], "needs more than 419.48 s"),
    (["--energy-budget", "1e9", "--max-rotor-accel", "1000"],
     "cannot be spent within --tf-max 60 s: at most"),
    (["--tf", "1e9"], "longer than an hour"),
    (["--free-time", "--tf-max", "1e5"], "--tf-max 100000 s is longer than an hour"),
    (["--knots", "100000"], "--knots must be an integer from 2 to 2001"),
    (["--mass", "100"], "cannot hover: thrust/weight 0.02"),
    (["--mass", "1e308"], "cannot hover: thrust/weight 0.00"),
    (["--goal", "4", "5", "6", "--goal-yaw", "0.7853981634", "--energy-budget", "22000",
      "--eta", "1", "--knots", "61"], "needs --max-rotor-accel"),
])
def test_absurd_solves_are_refused_in_one_line(args, message, capsys):
    assert main(["solve", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1
