"""Drake LeafSystems wrapping :mod:`drake_energy.models.dynamics` (the Diagrams built from them:
:mod:`~drake_energy.models.diagrams`).


Every system is a ``TemplateSystem`` (float, AutoDiffXd, Expression), and its vehicle /
battery parameters travel through ``_construct_copy`` so scalar-converted copies never fall
back to defaults.
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import re
import sys

import numpy as np
from pydrake.common import cpp_template
from pydrake.common.containers import namedview
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from . import aero
from . import dynamics as dyn
from . import Model, get_model, model_of
from ..vehicles.params import Battery, Vehicle

# The templates' scope, given: pydrake otherwise finds it with inspect.stack(), which
# read every frame's source and cost 0.75 s at import.
_SCOPE = sys.modules[__name__]


def _caller_module(frame: int = 2):
    """The module of the frame ``frame`` levels up, as pydrake's
    ``cpp_template._get_module_from_stack`` finds it with ``inspect.stack()``, without
    reading the source of every frame on the stack: each instantiation of a TemplateSystem
    (float, AutoDiffXd, Expression) makes two TemplateMethods that ask it, and reading every
    frame's source makes each ask slow (DESIGN.md, "Measurements behind the design")."""
    f = sys._getframe(frame)
    return sys.modules.get(f.f_globals.get("__name__")) or inspect.getmodule(f)


@contextlib.contextmanager
def fast_frame_walk():
    """Within it, pydrake's ``cpp_template`` finds a caller's module with
    :func:`_caller_module` instead of ``inspect.stack()``; pydrake's own function is back
    after it (the package patches nothing for good)."""
    original = getattr(cpp_template, "_get_module_from_stack", None)
    if original is None or original is _caller_module:  # absent, or already within
        yield
        return
    cpp_template._get_module_from_stack = _caller_module
    try:
        yield
    finally:
        cpp_template._get_module_from_stack = original


def instantiate(template):
    """``template`` instantiated for every scalar type (float, AutoDiffXd, Expression) at
    once, with the fast frame walk, so a later scalar conversion finds each instantiation
    made; returns the template."""
    with fast_frame_walk():
        for param in template.param_list:
            template[param]
    return template

QuadState = namedview("QuadState", get_model("quadrotor3d").state_names)
RotorAccel = namedview("RotorAccel", get_model("quadrotor3d").input_names)
PlanarState = namedview("PlanarState", get_model("planar").state_names)
PlanarRotorAccel = namedview("PlanarRotorAccel", get_model("planar").input_names)

_TEMPLATES: dict = {}


def rigid_body_system(model: Model):
    """The TemplateSystem of a vehicle model: rotor speeds are states, accelerations inputs.

    Ports: input ``rotor_accel`` (n_u); outputs ``state`` (n_x, the model's names) and
    ``rotor_speed`` (n_rotors) [rad/s].  The vehicle travels through ``_construct_copy``.  One
    template per model, made on first use.
    """
    if model.name in _TEMPLATES:
        return _TEMPLATES[model.name]

    @TemplateSystem.define("RigidBody_" + re.sub(r"\W", "_", model.name) + "_",
                           scope=_SCOPE)
    def template(T):
        class Impl(LeafSystem_[T]):
            __doc__ = (f"{model.doc}; input rotor accelerations [rad/s^2] ({model.n_u}); "
                       f"outputs state ({model.n_x}: {' '.join(model.state_names)}) and "
                       f"rotor_speed ({model.n_rotors}) [rad/s].")

            def _construct(self, vehicle, converter=None):
                LeafSystem_[T].__init__(self, converter)
                self.vehicle = vehicle
                self.DeclareVectorInputPort("rotor_accel", model.n_u)
                state_index = self.DeclareContinuousState(model.n_x)
                self.DeclareStateOutputPort("state", state_index)
                self.DeclareVectorOutputPort("rotor_speed", model.n_rotors,
                                             self._calc_rotor_speed,
                                             prerequisites_of_calc={self.xc_ticket()})

            def _construct_copy(self, other, converter=None):
                Impl._construct(self, other.vehicle, converter=converter)

            def DoCalcTimeDerivatives(self, context, derivatives):
                x = context.get_continuous_state_vector().CopyToVector()
                a = self.get_input_port(0).Eval(context)
                derivatives.get_mutable_vector().SetFromVector(model.rhs(x, a, self.vehicle))

            def _calc_rotor_speed(self, context, output):
                x = context.get_continuous_state_vector().CopyToVector()
                output.SetFromVector(x[model.rotors])

        return Impl

    _TEMPLATES[model.name] = instantiate(template)
    return template


Quadrotor3D_ = rigid_body_system(get_model("quadrotor3d"))  # morbidi2016 eq. (9)
PlanarQuadrotor_ = rigid_body_system(get_model("planar"))  # morbidi2021 eq. (22)


def positive(p):
    """max(0, p) for float, AutoDiffXd and Expression."""
    from pydrake import math as drake_math
    return drake_math.max(p, 0.0 * p)


@TemplateSystem.define("BldcMotors_", scope=_SCOPE)
def BldcMotors_(T):
    class Impl(LeafSystem_[T]):
        """The vehicle's n = n_rotors identical BLDC motors, eqs. (1)-(3) of
        morbidi2016, (23)-(25) of morbidi2021 (direct feedthrough).

        Inputs ``rotor_speed`` [rad/s] and ``rotor_accel`` [rad/s^2] (n each); outputs
        ``current`` [A] and ``voltage`` [V] (n each), ``power`` = sum e_j i_j [W] (1) and
        ``drawn_power`` = sum max(0, e_j i_j) [W] (1, what a drive that cannot regenerate
        takes from the battery), each with the avionics' constant draw added.
        """

        def _construct(self, vehicle: Vehicle, converter=None):
            LeafSystem_[T].__init__(self, converter)
            dyn._require_motor(vehicle)
            self.vehicle = vehicle
            self.n = n = vehicle.n_rotors
            self.DeclareVectorInputPort("rotor_speed", n)
            self.DeclareVectorInputPort("rotor_accel", n)
            self.DeclareVectorOutputPort("current", n, self._calc_current)
            self.DeclareVectorOutputPort("voltage", n, self._calc_voltage)
            self.DeclareVectorOutputPort("power", 1, self._calc_power)
            self.DeclareVectorOutputPort("drawn_power", 1, self._calc_drawn_power)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.vehicle, converter=converter)

        def _calc_drawn_power(self, context, output):
            w, i = self._current(context)
            e = self._voltage(w, i)
            output.SetFromVector([sum((positive(e[j] * i[j]) for j in range(self.n)),
                                      self.vehicle.energy.avionics_power)])

        def _current(self, context):
            w = self.get_input_port(0).Eval(context)
            a = self.get_input_port(1).Eval(context)
            return w, np.array([dyn.motor_current(w[j], a[j], self.vehicle)
                                for j in range(self.n)])

        def _calc_current(self, context, output):
            output.SetFromVector(self._current(context)[1])

        def _voltage(self, w, i):
            return np.array([dyn.motor_voltage(w[j], i[j], self.vehicle.motor)
                             for j in range(self.n)])

        def _calc_voltage(self, context, output):
            w, i = self._current(context)
            output.SetFromVector(self._voltage(w, i))

        def _calc_power(self, context, output):
            w, i = self._current(context)
            e = self._voltage(w, i)
            output.SetFromVector([sum((e[j] * i[j] for j in range(self.n)),
                                      self.vehicle.energy.avionics_power)])

    return Impl


@TemplateSystem.define("RotorPower_", scope=_SCOPE)
def RotorPower_(T):
    class Impl(LeafSystem_[T]):
        """Electrical power of the motors from the c1..c9 polynomial, eq. (7) (direct
        feedthrough), for vehicles given by energy coefficients only (no motor constants).

        Inputs ``rotor_speed`` [rad/s], ``rotor_accel`` [rad/s^2]; output ``power`` [W]
        (and ``drawn_power``), the avionics' constant draw included.
        """

        def _construct(self, vehicle: Vehicle, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.vehicle = vehicle
            self.DeclareVectorInputPort("rotor_speed", vehicle.n_rotors)
            self.DeclareVectorInputPort("rotor_accel", vehicle.n_rotors)
            self.DeclareVectorOutputPort("power", 1, self._calc_power)
            self.DeclareVectorOutputPort("drawn_power", 1, self._calc_drawn_power)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.vehicle, converter=converter)

        def _calc_power(self, context, output):
            w = self.get_input_port(0).Eval(context)
            a = self.get_input_port(1).Eval(context)
            output.SetFromVector([dyn.total_power(w, a, self.vehicle.energy)])

        def _calc_drawn_power(self, context, output):
            w = self.get_input_port(0).Eval(context)
            a = self.get_input_port(1).Eval(context)
            c = self.vehicle.energy
            output.SetFromVector([sum((positive(dyn.rotor_power(w[j], a[j], c))
                                       for j in range(len(w))), c.avionics_power)])

    return Impl


@TemplateSystem.define("ForwardFlightPower_", scope=_SCOPE)
def ForwardFlightPower_(T):
    class Impl(LeafSystem_[T]):
        """Battery power of a forward-flight vehicle (``models.aero.rotor_state_power``:
        momentum theory at each rotor's thrust and the body's airspeed, through the drive,
        with the avionics), direct feedthrough.

        Inputs ``state`` (the model's n_x) and ``rotor_accel`` [rad/s^2] and, with
        ``wind``, the air's velocity ``wind`` [m/s, world] (else the vehicle's constant
        wind); outputs ``power`` and ``drawn_power`` [W], the same (the model's drive does
        not regenerate).
        """

        def _construct(self, vehicle: Vehicle, wind: bool = False, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.vehicle = vehicle
            self.model = model_of(vehicle)
            self.wind = bool(wind)
            state = self.DeclareVectorInputPort("state", self.model.n_x)
            accel = self.DeclareVectorInputPort("rotor_accel", vehicle.n_rotors)
            # the feedthrough declared: Drake would otherwise find it by tracing the output
            # symbolically (and the inflow's node, aero.inflow_node, is opaque to it)
            inputs = {self.input_port_ticket(state.get_index()),
                      self.input_port_ticket(accel.get_index())}
            if self.wind:
                air = self.DeclareVectorInputPort("wind", 3)
                inputs.add(self.input_port_ticket(air.get_index()))
            self.DeclareVectorOutputPort("power", 1, self._calc_power,
                                         prerequisites_of_calc=inputs)
            self.DeclareVectorOutputPort("drawn_power", 1, self._calc_power,
                                         prerequisites_of_calc=inputs)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.vehicle, other.wind, converter=converter)

        def _calc_power(self, context, output):
            x = self.get_input_port(0).Eval(context)
            a = self.get_input_port(1).Eval(context)
            vehicle = self.vehicle
            if self.wind:
                vehicle = dataclasses.replace(vehicle, wind=tuple(
                    self.get_input_port(2).Eval(context)))
            output.SetFromVector([aero.vehicle_power(x, a, vehicle, self.model)])

    return Impl


@TemplateSystem.define("EnergyMeter_", scope=_SCOPE)
def EnergyMeter_(T):
    class Impl(LeafSystem_[T]):
        """Integrates input ``power`` [W] into state and output ``energy`` [J]."""

        def _construct(self, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.DeclareVectorInputPort("power", 1)
            index = self.DeclareContinuousState(1)
            self.DeclareStateOutputPort("energy", index)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            derivatives.get_mutable_vector().SetFromVector(self.get_input_port(0).Eval(context))

    return Impl


@TemplateSystem.define("KiBaMBattery_", scope=_SCOPE)
def KiBaMBattery_(T):
    class Impl(LeafSystem_[T]):
        """Two-well kinetic battery, morbidi2016 eq. (11).

        Input ``current`` = discharge current [A]; state and output ``charge`` = (y1, y2)
        [A s], starting at (gamma C, (1 - gamma) C).
        """

        def _construct(self, battery: Battery = Battery(), converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.battery = battery
            self.DeclareVectorInputPort("current", 1)
            index = self.DeclareContinuousState(BasicVector_[T](self.initial_charge()))
            self.DeclareStateOutputPort("charge", index)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.battery, converter=converter)

        def initial_charge(self):
            b = self.battery
            return np.array([b.gamma * b.C, (1.0 - b.gamma) * b.C])

        def DoCalcTimeDerivatives(self, context, derivatives):
            y1, y2 = context.get_continuous_state_vector().CopyToVector()
            i_dis = self.get_input_port(0).Eval(context)[0]
            derivatives.get_mutable_vector().SetFromVector(
                dyn.kibam_rhs(y1, y2, i_dis, self.battery))

    return Impl


PackState = namedview("PackState", ("soc", "v_rc"))


@TemplateSystem.define("EquivalentCircuit_", scope=_SCOPE)
def EquivalentCircuit_(T):
    class Impl(LeafSystem_[T]):
        """The pack as an equivalent circuit (:mod:`~drake_energy.models.dynamics`:
        ``battery_ocv``, ``pack_current``, ``terminal_voltage``, ``battery_rates``): an
        open-circuit voltage falling with the state of charge, a series resistance and
        optionally one RC pair.

        Input ``power`` = the electrical load at the terminals [W] (the motors' power + the
        avionics); state ``PackState`` (soc [-], v_rc [V]) from (soc0, 0); outputs
        ``state``, ``terminal_voltage`` [V] and ``current`` [A] (direct feedthrough of the
        load).  Beyond the pack's most power the current is NaN (see ``pack_current``).
        """

        def _construct(self, battery: Battery = Battery(), converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.battery = battery
            self.DeclareVectorInputPort("power", 1)
            start = PackState(np.zeros(2))
            start.soc, start.v_rc = battery.soc0, 0.0  # a rested pack
            index = self.DeclareContinuousState(BasicVector_[T](start[:]))
            self.DeclareStateOutputPort("state", index)
            self.DeclareVectorOutputPort("terminal_voltage", 1, self._calc_voltage)
            self.DeclareVectorOutputPort("current", 1, self._calc_current)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.battery, converter=converter)

        def _state(self, context):
            return PackState(context.get_continuous_state_vector().CopyToVector())

        def _current(self, context):
            x = self._state(context)
            p = self.get_input_port(0).Eval(context)[0]
            return x, dyn.pack_current(self.battery, x.soc, p, x.v_rc)

        def DoCalcTimeDerivatives(self, context, derivatives):
            x, i = self._current(context)
            derivatives.get_mutable_vector().SetFromVector(
                dyn.battery_rates(self.battery, x.soc, x.v_rc, i))

        def _calc_voltage(self, context, output):
            x, i = self._current(context)
            output.SetFromVector([dyn.terminal_voltage(self.battery, x.soc, i, x.v_rc)])

        def _calc_current(self, context, output):
            output.SetFromVector([self._current(context)[1]])

    return Impl


Quadrotor3D = Quadrotor3D_[None]
PlanarQuadrotor = PlanarQuadrotor_[None]
BldcMotors = instantiate(BldcMotors_)[None]
RotorPower = instantiate(RotorPower_)[None]
ForwardFlightPower = instantiate(ForwardFlightPower_)[None]
EnergyMeter = instantiate(EnergyMeter_)[None]
KiBaMBattery = instantiate(KiBaMBattery_)[None]
EquivalentCircuit = instantiate(EquivalentCircuit_)[None]
