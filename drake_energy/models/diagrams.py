"""The flight Diagrams built from the LeafSystems of :mod:`drake_energy.models.leaf_systems`,
and the same flights as C++ ``SymbolicVectorSystem``s (the verification's replay, the closed
loop); the flight's power along a trajectory.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem_
from pydrake.systems.primitives import MatrixGain, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from . import aero
from . import dynamics as dyn
from . import model_of
from ..vehicles.params import Battery, Vehicle
from .leaf_systems import (BldcMotors, EnergyMeter, EquivalentCircuit, ForwardFlightPower,
                           KiBaMBattery, RotorPower, positive, rigid_body_system)


def build_flight_diagram(vehicle: Vehicle, *, input_trajectory=None,
                         battery: Battery | None = None, drawn: bool = False):
    """The vehicle's model (``rigid_body_system``) + motors (or the power polynomial) + energy
    meters (net e*i; with ``drawn``, also e*i > 0 per motor, for drives that cannot
    regenerate: its kinks slow the integrator) (+ battery).

    Returns ``(diagram, parts)`` where ``parts`` maps ``quad``, ``motors``, ``meter`` and
    ``battery`` (or ``None``) to the subsystems, and ``source`` to the trajectory source.
    Without ``input_trajectory`` the diagram exports ``rotor_accel`` as its input port.
    """
    if battery is not None and vehicle.motor is None and not aero.flies_forward(vehicle):
        from ..core.errors import InputError
        raise InputError(f"vehicle '{vehicle.name}' has no motor constants, so its battery "
                         "current (and the KiBaM model) cannot be computed")
    forward = aero.flies_forward(vehicle)
    builder = DiagramBuilder()
    quad = builder.AddNamedSystem("quadrotor", rigid_body_system(model_of(vehicle))[None](vehicle))
    # With motor constants the energy is e*i of eqs. (1)-(3); without, the c1..c9 polynomial;
    # with the forward-flight model, momentum theory at the body's airspeed (models.aero).
    if forward:
        motors = builder.AddNamedSystem("motors", ForwardFlightPower(vehicle))
        builder.Connect(quad.GetOutputPort("state"), motors.GetInputPort("state"))
    else:
        motors = builder.AddNamedSystem(
            "motors", BldcMotors(vehicle) if vehicle.motor is not None else RotorPower(vehicle))
        builder.Connect(quad.GetOutputPort("rotor_speed"), motors.GetInputPort("rotor_speed"))
    meter = builder.AddNamedSystem("energy_meter", EnergyMeter())
    builder.Connect(motors.GetOutputPort("power"), meter.get_input_port(0))
    drawn_meter = None
    if drawn:  # what a drive that cannot regenerate draws: each motor's e*i where positive
        drawn_meter = builder.AddNamedSystem("drawn_energy_meter", EnergyMeter())
        builder.Connect(motors.GetOutputPort("drawn_power"), drawn_meter.get_input_port(0))
        builder.ExportOutput(drawn_meter.get_output_port(0), "drawn_energy")
    source = None
    if input_trajectory is not None:
        source = builder.AddNamedSystem("rotor_accel_source", TrajectorySource(input_trajectory))
        accel_port = source.get_output_port(0)
        builder.Connect(accel_port, quad.get_input_port(0))
        builder.Connect(accel_port, motors.GetInputPort("rotor_accel"))
    else:
        # One exported input feeding both the quadrotor and the motors.
        builder.ExportInput(quad.get_input_port(0), "rotor_accel")
        builder.ConnectToSame(quad.get_input_port(0), motors.GetInputPort("rotor_accel"))
    kibam = circuit = None
    if battery is not None:
        # The equivalent circuit, loaded by the motors' power output (drawn, without
        # regeneration; the avionics' constant draw is in it, aero.vehicle_power).
        circuit = builder.AddNamedSystem("circuit", EquivalentCircuit(battery))
        load = motors.GetOutputPort("drawn_power" if drawn else "power")
        builder.Connect(load, circuit.get_input_port(0))
        # Beside it the KiBaM, discharged by the motors' currents (eqs. 1-3) or, with the
        # forward-flight model (no motor currents), by the circuit's pack current, which
        # delivers that model's power at the terminals.
        kibam = builder.AddNamedSystem("battery", KiBaMBattery(battery))
        if forward:
            builder.Connect(circuit.GetOutputPort("current"), kibam.get_input_port(0))
        else:
            total = builder.AddNamedSystem("discharge_current",
                                           MatrixGain(np.ones((1, vehicle.n_rotors))))
            builder.Connect(motors.GetOutputPort("current"), total.get_input_port(0))
            builder.Connect(total.get_output_port(0), kibam.get_input_port(0))
        builder.ExportOutput(kibam.get_output_port(0), "charge")
        builder.ExportOutput(circuit.GetOutputPort("state"), "pack_state")
        builder.ExportOutput(circuit.GetOutputPort("terminal_voltage"), "terminal_voltage")
        builder.ExportOutput(circuit.GetOutputPort("current"), "pack_current")
    builder.ExportOutput(quad.GetOutputPort("state"), "state")
    builder.ExportOutput(meter.get_output_port(0), "energy")
    builder.ExportOutput(motors.GetOutputPort("power"), "power")
    diagram = builder.Build()
    return diagram, dict(quad=quad, motors=motors, meter=meter, drawn_meter=drawn_meter,
                         battery=kibam, circuit=circuit, source=source)


def gust_trajectory(sigma: float, tf: float, *, seed: int = 0, bandwidth_hz: float = 0.5,
                    rate_hz: float = 10.0, mean=(0.0, 0.0, 0.0)) -> PiecewisePolynomial:
    """Seeded band-limited gusts [m/s, world] on [0, tf] about a ``mean`` wind: white noise
    through a first-order low-pass of corner ``bandwidth_hz`` (a Dryden-like spectrum),
    scaled to a standard deviation ``sigma`` per axis, started from its stationary
    distribution; a C2 cubic spline through samples at ``rate_hz`` (smooth, so the
    integrator takes long steps)."""
    rng = np.random.default_rng(seed)
    n = max(2, int(np.ceil(tf * rate_hz)) + 1)
    t = np.linspace(0.0, tf, n)
    dt = t[1] - t[0]
    a = np.exp(-2 * np.pi * bandwidth_hz * dt)
    g = np.zeros((3, n))
    g[:, 0] = rng.normal(0.0, sigma, 3)
    for k in range(1, n):  # AR(1): stationary standard deviation sigma
        g[:, k] = a * g[:, k - 1] + np.sqrt(1 - a * a) * rng.normal(0.0, sigma, 3)
    g += np.asarray(mean, float)[:, None]
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(t, g, False)


class FlownQuadrotor(LeafSystem_[float]):
    """The 3D quadrotor as flown, with a ``wind`` input [m/s, world] (3) besides
    ``rotor_accel`` (4): the model's equations with the vehicle's drag against the air's
    velocity at each instant.  Outputs ``state`` (16) and ``rotor_speed`` (4) [rad/s].
    Simulation only (float)."""

    def __init__(self, vehicle: Vehicle):
        super().__init__()
        self.vehicle = vehicle
        self.model = model_of(vehicle)
        self.DeclareVectorInputPort("rotor_accel", self.model.n_u)
        self.DeclareVectorInputPort("wind", 3)
        index = self.DeclareContinuousState(self.model.n_x)
        self.DeclareStateOutputPort("state", index)
        self.DeclareVectorOutputPort("rotor_speed", self.model.n_rotors,
                                     self._calc_rotor_speed,
                                     prerequisites_of_calc={self.xc_ticket()})
        self._air = {}

    def _in_air(self, wind) -> Vehicle:
        if not hasattr(self.vehicle, "wind"):  # the planar model: still air
            return self.vehicle
        key = tuple(wind)
        v = self._air.get(key)
        if v is None:
            if len(self._air) > 64:
                self._air.clear()
            v = self._air[key] = dataclasses.replace(self.vehicle, wind=key)
        return v

    def DoCalcTimeDerivatives(self, context, derivatives):
        x = context.get_continuous_state_vector().CopyToVector()
        a = self.get_input_port(0).Eval(context)
        wind = self.get_input_port(1).Eval(context)
        derivatives.get_mutable_vector().SetFromVector(
            np.asarray(self.model.rhs(x, a, self._in_air(wind)), float))

    def _calc_rotor_speed(self, context, output):
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[
            self.model.rotors])


ROTOR_LIMIT_MARGIN = 5.0  # [rad/s] over which a command is faded out before a speed bound


def limit_rotor_accel(a, w, w_max: float, accel: float | None,
                      margin: float = ROTOR_LIMIT_MARGIN):
    """The rotor accelerations [rad/s^2] the limits apply to commands ``a`` at rotor speeds
    ``w`` [rad/s] (arrays of one shape, e.g. a flight log's rows): clipped to +-``accel``
    and faded out over ``margin`` before a speed would leave [0, ``w_max``]."""
    a = np.asarray(a, float)
    if accel is not None:
        a = np.clip(a, -accel, accel)
    up = np.clip((w_max - w) / margin, 0.0, 1.0)
    down = np.clip(w / margin, 0.0, 1.0)
    return np.where(a > 0, a * up, a * down)


class RotorLimits(LeafSystem_[float]):
    """A rotor-acceleration command ``command`` made flyable: clipped to +-``accel`` [rad/s^2]
    and faded out over ``margin`` [rad/s] before it would push a rotor speed ``rotor_speed``
    past [0, w_max]. Output ``rotor_accel``."""

    def __init__(self, n: int, w_max: float, accel: float | None,
                 margin: float = ROTOR_LIMIT_MARGIN):
        super().__init__()
        self.w_max, self.accel, self.margin = float(w_max), accel, float(margin)
        self.DeclareVectorInputPort("command", n)
        self.DeclareVectorInputPort("rotor_speed", n)
        self.DeclareVectorOutputPort("rotor_accel", n, self._calc)

    def limit(self, a, w):
        return limit_rotor_accel(a, w, self.w_max, self.accel, self.margin)

    def _calc(self, context, output):
        output.SetFromVector(self.limit(self.get_input_port(0).Eval(context),
                                        self.get_input_port(1).Eval(context)))


def build_disturbed_flight_diagram(vehicle: Vehicle, *, wind=None, accel: float | None = None):
    """The flown vehicle (:class:`FlownQuadrotor`), its rotor limits (:class:`RotorLimits`),
    motors (e*i of eqs. (1)-(3), or the c1..c9 polynomial) and energy meter; the wind from a
    trajectory [m/s] (None: the vehicle's constant wind).  Input ``rotor_accel_command``
    (4); outputs ``state``, ``energy`` [J], ``power`` [W], ``rotor_accel`` (applied).
    Returns ``(diagram, parts)``."""
    from pydrake.systems.primitives import ConstantVectorSource
    builder = DiagramBuilder()
    quad = builder.AddNamedSystem("flown_quadrotor", FlownQuadrotor(vehicle))
    limits = builder.AddNamedSystem("rotor_limits", RotorLimits(vehicle.n_rotors, vehicle.w_max,
                                                                accel))
    forward = aero.flies_forward(vehicle)
    if forward:  # the forward-flight power at the body's airspeed in the flown wind
        motors = builder.AddNamedSystem("motors", ForwardFlightPower(vehicle, True))
    else:
        motors = builder.AddNamedSystem(
            "motors", BldcMotors(vehicle) if vehicle.motor is not None else RotorPower(vehicle))
    meter = builder.AddNamedSystem("energy_meter", EnergyMeter())
    still = np.asarray(getattr(vehicle, "wind", (0.0, 0.0, 0.0)), float)  # planar: no wind
    air = builder.AddNamedSystem("wind", TrajectorySource(wind) if wind is not None
                                 else ConstantVectorSource(still))
    builder.Connect(air.get_output_port(0), quad.GetInputPort("wind"))
    builder.Connect(quad.GetOutputPort("rotor_speed"), limits.GetInputPort("rotor_speed"))
    builder.Connect(limits.get_output_port(0), quad.GetInputPort("rotor_accel"))
    builder.Connect(limits.get_output_port(0), motors.GetInputPort("rotor_accel"))
    if forward:
        builder.Connect(quad.GetOutputPort("state"), motors.GetInputPort("state"))
        builder.Connect(air.get_output_port(0), motors.GetInputPort("wind"))
    else:
        builder.Connect(quad.GetOutputPort("rotor_speed"), motors.GetInputPort("rotor_speed"))
    builder.Connect(motors.GetOutputPort("power"), meter.get_input_port(0))
    builder.ExportInput(limits.GetInputPort("command"), "rotor_accel_command")
    builder.ExportOutput(quad.GetOutputPort("state"), "state")
    builder.ExportOutput(meter.get_output_port(0), "energy")
    builder.ExportOutput(motors.GetOutputPort("power"), "power")
    builder.ExportOutput(limits.get_output_port(0), "rotor_accel")
    return builder.Build(), dict(quad=quad, limits=limits, motors=motors, meter=meter, air=air)


def symbolic_disturbed_flight(vehicle: Vehicle, *, wind=None, accel: float | None = None,
                              margin: float = ROTOR_LIMIT_MARGIN):
    """``build_disturbed_flight_diagram`` with its flown vehicle, rotor limits, motors and
    meter as one C++ ``SymbolicVectorSystem`` traced from the same equations (the closed
    loop's Simulator then calls no Python per derivative; tests check it against the
    LeafSystems).  Input ``rotor_accel_command`` (n_u); outputs ``state`` (n_x) and
    ``energy`` [J].  The wind [m/s, world] (a trajectory, or None: the vehicle's constant
    wind) enters through the drag, which is linear in it: f(x, a, w) = f(x, a, 0) +
    sum_i w_i (f(x, a, e_i) - f(x, a, 0)); the forward-flight model's drag and power, not
    linear in it, take the wind's symbols in their airspeed (its power holds the inflow's
    opaque node, ``aero.inflow_node``, which Drake cannot evaluate: ``harness.fly`` flies
    the LeafSystems instead).  The applied accelerations are
    not an output (they would feed the command through to the state port):
    :func:`limit_rotor_accel`
    gives them from the command and the rotor speeds.  Returns ``(diagram, parts)``, ``parts``
    with ``quad`` (its state: [x, energy])."""
    from pydrake.symbolic import Expression, MakeVectorContinuousVariable, if_then_else
    from pydrake.symbolic import max as smax, min as smin
    from pydrake.systems.primitives import (ConstantVectorSource, Demultiplexer,
                                            Multiplexer, SymbolicVectorSystem)
    m = model_of(vehicle)
    z = MakeVectorContinuousVariable(m.n_x + 1, "z")
    cv = MakeVectorContinuousVariable(m.n_u, "c")
    wv = MakeVectorContinuousVariable(3, "wind")
    x = [Expression(v) for v in z[:m.n_x]]
    speeds = x[m.rotors]
    a = []
    for j in range(m.n_u):  # limit_rotor_accel, symbolic
        c = Expression(cv[j])
        if accel is not None:
            c = smin(smax(c, -float(accel)), float(accel))
        up = smin(smax((vehicle.w_max - speeds[j]) / margin, 0.0), 1.0)
        down = smin(smax(speeds[j] / margin, 0.0), 1.0)
        a.append(if_then_else(c > 0, c * up, c * down))
    if aero.flies_forward(vehicle):
        # the forward-flight model's drag and power are not linear in the wind: the wind's
        # symbols enter the same equations (the body's airspeed v - wind) exactly
        air_vehicle = dataclasses.replace(vehicle, wind=tuple(Expression(w) for w in wv))
        f = list(m.rhs(x, a, air_vehicle)) + [flight_power(x, a, air_vehicle)]
    else:
        f = list(m.rhs(x, a, dataclasses.replace(vehicle, wind=(0.0, 0.0, 0.0))
                       if hasattr(vehicle, "wind") else vehicle))  # planar: its drag, still air
    if hasattr(vehicle, "wind") and not aero.flies_forward(vehicle):
        # elementwise, not numpy object arrays: numpy reads the FPU's invalid flag after
        # the loop, which Drake's expression simplification may leave set (a spurious
        # RuntimeWarning)
        f0 = list(f)
        for i in range(3):
            unit = dataclasses.replace(vehicle, wind=tuple(float(k == i) for k in range(3)))
            fi = m.rhs(x, a, unit)
            f = [fk + Expression(wv[i]) * (fik - f0k) for fk, fik, f0k in zip(f, fi, f0)]
    dynamics = f if aero.flies_forward(vehicle) else f + [flight_power(x, a, vehicle)]
    builder = DiagramBuilder()
    quad = builder.AddNamedSystem("flown_flight", SymbolicVectorSystem(
        state=z, input=list(cv) + list(wv), dynamics=dynamics, output=z))
    mux = builder.AddNamedSystem("inputs", Multiplexer([m.n_u, 3]))
    still = np.asarray(getattr(vehicle, "wind", (0.0, 0.0, 0.0)), float)
    air = builder.AddNamedSystem("wind", TrajectorySource(wind) if wind is not None
                                 else ConstantVectorSource(still))
    builder.Connect(air.get_output_port(0), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(0), quad.get_input_port(0))
    split = builder.AddNamedSystem("outputs", Demultiplexer([m.n_x, 1]))
    builder.Connect(quad.get_output_port(0), split.get_input_port(0))
    builder.ExportInput(mux.get_input_port(0), "rotor_accel_command")
    builder.ExportOutput(split.get_output_port(0), "state")
    builder.ExportOutput(split.get_output_port(1), "energy")
    return builder.Build(), dict(quad=quad, air=air)


def disturbance_wind(disturbance, tf: float):
    """The wind [m/s, world] of a :class:`~drake_energy.vehicles.params.Disturbance` on [0, tf]: its
    constant wind plus its seeded gusts, or None without gusts (the flown vehicle's
    constant wind then applies)."""
    if disturbance.gust_sigma <= 0:
        return None
    return gust_trajectory(disturbance.gust_sigma, tf, seed=disturbance.seed,
                           bandwidth_hz=disturbance.gust_bandwidth_hz, mean=disturbance.wind)


def flight_power(x, a, vehicle, *, drawn: bool = False):
    """The motors' electrical power [W] at state ``x`` and rotor accelerations ``a``: net
    sum e_j i_j (eqs. 1-3), or with ``drawn`` sum max(0, e_j i_j); the c1..c9 polynomial for
    a vehicle without motor constants; plus the avionics' constant draw.  Scalar-generic
    (float, Expression): the same functions the ``BldcMotors`` / ``RotorPower`` LeafSystems
    call."""
    m = model_of(vehicle)
    if aero.flies_forward(vehicle):  # its drive does not regenerate: net = drawn
        return aero.vehicle_power(x, a, vehicle, m)
    w = [x[m.rotors][j] for j in range(m.n_u)]
    if vehicle.motor is not None:
        i = [dyn.motor_current(w[j], a[j], vehicle) for j in range(m.n_u)]
        p = [dyn.motor_voltage(w[j], i[j], vehicle.motor) * i[j] for j in range(m.n_u)]
    else:
        p = [dyn.rotor_power(w[j], a[j], vehicle.energy) for j in range(m.n_u)]
    out = vehicle.energy.avionics_power  # the avionics' constant draw, as dynamics.total_power
    for pj in p:
        out = out + (positive(pj) if drawn else pj)
    return out


def symbolic_flight(vehicle: Vehicle, *, drawn: bool = False):
    """The flight of ``build_flight_diagram`` (the vehicle's model, its motors, the energy
    meters; no battery) as one C++ ``SymbolicVectorSystem`` traced from the same
    equations: state [x (n_x), net energy [J], (drawn energy [J])], input the rotor
    accelerations [rad/s^2].  The verification replays it: the Python LeafSystems cost a
    callback per derivative (1 s for scenario 1's replay); tests check it against them."""
    from pydrake.symbolic import Expression, MakeVectorContinuousVariable
    from pydrake.systems.primitives import SymbolicVectorSystem
    if aero.flies_forward(vehicle):
        # its power holds Glauert's inflow, which Drake's Expressions keep opaque
        # (aero.inflow_node): the same state, input and output, evaluated with floats
        return FlightRhs(vehicle, drawn=drawn)
    m = model_of(vehicle)
    z = MakeVectorContinuousVariable(m.n_x + 1 + int(drawn), "z")
    a = MakeVectorContinuousVariable(m.n_u, "a")
    x, u = [Expression(v) for v in z[:m.n_x]], [Expression(v) for v in a]
    f = list(m.rhs(x, u, vehicle)) + [flight_power(x, u, vehicle)]
    if drawn:
        f.append(flight_power(x, u, vehicle, drawn=True))
    return SymbolicVectorSystem(state=z, input=a, dynamics=f,
                                output=z)


class FlightRhs(LeafSystem_[float]):
    """:func:`symbolic_flight`'s system evaluated with floats (the same equations, state,
    input and output): for a forward-flight vehicle, whose inflow Drake cannot evaluate
    as an Expression (``aero.inflow_node``)."""

    def __init__(self, vehicle: Vehicle, *, drawn: bool = False):
        LeafSystem_[float].__init__(self)
        self.vehicle, self.drawn, self.model = vehicle, drawn, model_of(vehicle)
        n = self.model.n_x + 1 + int(drawn)
        self.DeclareVectorInputPort("rotor_accel", self.model.n_u)
        state = self.DeclareContinuousState(n)
        self.DeclareStateOutputPort("state", state)

    def DoCalcTimeDerivatives(self, context, derivatives):
        m, v = self.model, self.vehicle
        x = list(context.get_continuous_state_vector().CopyToVector()[:m.n_x])
        a = list(self.get_input_port(0).Eval(context))
        f = [float(fi) for fi in m.rhs(x, a, v)] + [float(flight_power(x, a, v))]
        if self.drawn:
            f.append(float(flight_power(x, a, v, drawn=True)))
        derivatives.get_mutable_vector().SetFromVector(f)
