"""drake_energy: energy-optimal quadrotor trajectories on Drake, verified and replayable."""

from .errors import InputError, SolveError
from .params import Battery, Vehicle, get_vehicle, phantom2
from .problems import FixedEnergy, FixedTime, FreeTime, Problem
from .results import Result
from .transcription import SolveOptions, solve

__all__ = ["Battery", "FixedEnergy", "FixedTime", "FreeTime", "InputError", "Problem",
           "Result", "SolveError", "SolveOptions", "Vehicle", "get_vehicle", "phantom2",
           "solve"]
