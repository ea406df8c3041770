"""Vehicle models and their physics (layer 2: imports ``core`` and ``vehicles`` only).

One module per model (``quadrotor3d``, ``planar``): state layout, dynamics, boundary states,
flatness guess, replay pose and figure layout (:class:`~drake_energy.models.base.Model`).
Beside them the physics every model shares: ``dynamics`` (the papers' equations,
scalar-generic), ``aero`` (the forward-flight rotor power; ``inflow``, its Glauert inflow),
``symbolic`` (Drake ``Expression`` -> CasADi, the walker) and ``systems`` (the LeafSystems
of ``leaf_systems`` and the flight Diagrams of ``diagrams``, built from a model).

A vehicle names its model (``vehicle.model_name``); :func:`model_of` finds it, and
:func:`require` refuses a formulation its model does not declare in ``supports``.  Every module
of this package that defines a ``MODEL`` registers it, so a new model is one module here
plus its vehicle preset (see DESIGN.md, "A new model").
"""

from __future__ import annotations

import importlib
import pkgutil

from .base import (FORMULATIONS, Model, find_model, get_model, linearisation, linearise,
                   model_of, register, registered, require)

# the shared machinery, not models
_PHYSICS = {"aero", "base", "diagrams", "dynamics", "inflow", "leaf_systems", "symbolic",
            "systems"}

for _info in pkgutil.iter_modules(__path__):
    if _info.name not in _PHYSICS:
        register(importlib.import_module(f"{__name__}.{_info.name}").MODEL)

__all__ = ["FORMULATIONS", "Model", "find_model", "get_model", "linearisation", "linearise",
           "model_of", "register", "registered", "require"]
