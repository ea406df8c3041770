"""Transcribe a :class:`~drake_energy.problems.Problem` with Drake (layer 6: imports
the layers below, never verification or orchestration): the scaled plant
(:mod:`.plant`), its units (:mod:`.scaling`), the options (:mod:`.options`), the program
(:mod:`.program`), the extraction of its solution (:mod:`.extract`) and starting guesses
(:mod:`.guesses`)."""

from ..problems.terms import INNER_CONTROL_POINTS
from .guesses import (cruise_guess, cruise_mesh, interpolate_result, junction_knots,
                      routed_guess, segment_durations, waypoint_guess, waypoint_mesh)
from .options import SolveOptions
from .plant import RhsSystem, ScaledFlight, ScaledFlight_, scale_state, scaled_rhs, symbolic_plant
from .program import Transcription
from .scaling import Scaling, scaling_for

__all__ = ["INNER_CONTROL_POINTS", "RhsSystem", "ScaledFlight", "ScaledFlight_", "Scaling",
           "SolveOptions",
           "Transcription", "cruise_guess", "cruise_mesh", "interpolate_result",
           "junction_knots", "routed_guess", "scale_state", "scaled_rhs", "scaling_for",
           "segment_durations", "symbolic_plant", "waypoint_guess", "waypoint_mesh"]
