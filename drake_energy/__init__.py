"""drake_energy: energy-optimal quadrotor trajectories on Drake, verified and replayable."""

from .errors import InputError
from .params import Battery, PlanarVehicle, Vehicle
from .vehicle_files import get_vehicle, load_vehicle, phantom2, planar_morbidi2021
from .problems import FixedEnergy, FixedTime, FreeTime, PlanarProblem, Problem
from .results import Result
from .pipeline import solve
from .transcription import SolveOptions

__all__ = ["Battery", "FixedEnergy", "FixedTime", "FreeTime", "InputError", "PlanarProblem",
           "PlanarVehicle", "Problem", "Result", "SolveOptions", "Vehicle", "get_vehicle",
           "load_vehicle", "phantom2", "planar_morbidi2021", "solve"]
