"""The transcribed plant: the vehicle model with scaled coordinates and the energy state.

* rotor speeds relative to the reference speed ``w_ref`` (hover), inputs ``a / w_ref`` [1/s];
* the motors' electrical energy as an extra last state (x17 of morbidi2016) in units of
  ``Scaling.energy_J`` (from the vehicle's hover and the mesh, :mod:`.scaling`), so the
  collocation constraints integrate it (a knot-summed running cost lets rotor-speed spikes
  hide between knots).

:class:`ScaledFlight` is the TemplateSystem LeafSystem; :func:`symbolic_plant` traces the same
:func:`scaled_rhs` into a C++ ``SymbolicVectorSystem`` (what the transcription uses).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.symbolic import Expression, MakeVectorContinuousVariable
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.systems.scalar_conversion import TemplateSystem

from ..models import aero
from ..models import Model, model_of
from ..vehicles.params import Vehicle
from ..models.systems import instantiate
from .scaling import Scaling

# The templates' scope, given: pydrake otherwise finds it with inspect.stack(), which
# read every frame's source and cost 0.75 s at import.
_SCOPE = sys.modules[__name__]

__all__ = ["RhsSystem", "RhsSystem_", "ScaledFlight", "ScaledFlight_", "scale_state", "scaled_rhs",
           "symbolic_plant"]


@TemplateSystem.define("ScaledFlight_", scope=_SCOPE)
def ScaledFlight_(T):
    class Impl(LeafSystem_[T]):
        """Quadrotor (3D or planar) + motor energy in scaled units, for transcription.

        State z = [rigid body (SI), w / w_ref, E / energy unit]; input v = a / w_ref [1/s]
        (the units: :class:`~.scaling.Scaling`).
        """

        def _construct(self, vehicle: Vehicle, scaling: Scaling, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.vehicle = vehicle
            self.scaling = scaling
            model = model_of(vehicle)
            self.DeclareVectorInputPort("scaled_rotor_accel", model.n_u)
            self.DeclareContinuousState(model.n_x + 1)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.vehicle, other.scaling, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            z = context.get_continuous_state_vector().CopyToVector()
            v = self.get_input_port(0).Eval(context)
            derivatives.get_mutable_vector().SetFromVector(
                scaled_rhs(z, v, self.vehicle, self.scaling))

    return Impl


ScaledFlight = instantiate(ScaledFlight_)[None]


@TemplateSystem.define("RhsSystem_", scope=_SCOPE)
def RhsSystem_(T):
    class Impl(LeafSystem_[T]):
        """xdot = rhs(x, u) of any scalar-generic ``rhs`` (n_x states, n_u inputs) as a
        LeafSystem: the plant of a formulation whose equations Drake's Expressions cannot
        differentiate (a forward-flight vehicle's inflow, ``aero.inflow_node``)."""

        def _construct(self, rhs, n_x: int, n_u: int, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.rhs, self.n_x, self.n_u = rhs, n_x, n_u
            self.DeclareVectorInputPort("u", n_u)
            self.DeclareContinuousState(n_x)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.rhs, other.n_x, other.n_u, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            z = context.get_continuous_state_vector().CopyToVector()
            v = self.get_input_port(0).Eval(context)
            derivatives.get_mutable_vector().SetFromVector(np.array(list(self.rhs(z, v))))

    return Impl


RhsSystem = instantiate(RhsSystem_)[None]


def scaled_rhs(z, v, vehicle: Vehicle, scaling: Scaling):
    """d/dt of the scaled state (n_x + 1) for scaled input (n_u); see :class:`ScaledFlight`."""
    model = model_of(vehicle)
    r0, nb = model.rotors.start, model.n_x - model.n_u
    w_ref = scaling.rotor_speed_rad_s  # the inputs' unit is w_ref per second
    # Element-wise products: numpy's ufuncs warn on object arrays of Expressions.
    w = [z[r0 + j] * w_ref for j in range(model.n_u)]
    a = [v[j] * w_ref for j in range(model.n_u)]
    f = model.rhs(list(z[:nb]) + w, a, vehicle)
    p = aero.vehicle_power(list(z[:nb]) + w, a, vehicle, model)
    return np.array(list(f[:nb]) + list(v) + [p / scaling.energy_J])


def symbolic_plant(vehicle: Vehicle, scaling: Scaling):
    """:func:`scaled_rhs` traced once into a C++ ``SymbolicVectorSystem`` (same equations,
    evaluated in C++ by the transcription)."""
    model = model_of(vehicle)
    z = MakeVectorContinuousVariable(model.n_x + 1, "z")
    v = MakeVectorContinuousVariable(model.n_u, "v")
    f = scaled_rhs(np.array([Expression(s) for s in z]), np.array([Expression(s) for s in v]),
                   vehicle, scaling)
    return SymbolicVectorSystem(state=z, input=v, dynamics=f)


def scale_state(x, w_ref, model: Model):
    """SI state (..., n_x) -> scaled rigid-body + rotor part (..., n_x)."""
    z = np.array(x, dtype=float, copy=True)
    z[..., model.rotors] /= w_ref
    return z


def plant_for(vehicle: Vehicle, scaling: Scaling, symbolic: bool = True):
    """The transcription's scaled plant: the C++ ``symbolic_plant`` (``symbolic``), else
    the ``ScaledFlight`` LeafSystem.  A forward-flight vehicle's is always the LeafSystem:
    its inflow is one opaque node in Drake's Expressions (``aero.inflow_node``), which a
    SymbolicVectorSystem cannot differentiate; the exact-Hessian backend rebuilds the
    dynamics from ``ToSymbolic()`` and walks the node into CasADi (``models.symbolic``)."""
    if symbolic and not aero.flies_forward(vehicle):
        return symbolic_plant(vehicle, scaling)
    return ScaledFlight(vehicle, scaling)
