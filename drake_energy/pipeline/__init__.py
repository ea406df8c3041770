"""Solve orchestration: ``solve()`` (:mod:`.solve`), its steps (:mod:`.steps`), the rotor
bounds between knots (:mod:`.rotor_bounds`), mesh refinement and studies (:mod:`.refine`),
feasibility checks (:mod:`.feasibility`) and the methods by name (:mod:`.methods`).

The layers below (models and parameters, problems, transcription and solvers, verification)
know nothing of this folder; it is what ``drake_energy.solve`` is.
"""

from ..problems.terms import rotor_speed_overshoot
from ..transcription import SolveOptions
from .feasibility import minimum_energy, minimum_time
from .methods import METHODS, Method, method
from .refine import mesh_study, refined_mesh
from .rotor_bounds import BETWEEN_KNOTS_MARGIN, intervals_near_rotor_bounds
from .solve import solve
from .steps import verify_with_certificate

__all__ = ["BETWEEN_KNOTS_MARGIN", "METHODS", "Method", "SolveOptions",
           "intervals_near_rotor_bounds", "mesh_study", "method", "minimum_energy",
           "minimum_time", "refined_mesh", "rotor_speed_overshoot", "solve",
           "verify_with_certificate"]
