"""The closed-loop simulation harness that the tracking and the baseline share.

:func:`fly` composes a controller (a LeafSystem with input ``state`` and a rotor-acceleration
output, sampled every ``controller.period`` s) with the flown vehicle in a Drake Diagram:

* with a :class:`~drake_energy.vehicles.params.Disturbance`: the flown vehicle with its wind and
  gusts, the rotor limits, the motors and the energy meter, the start shifted by the
  disturbance's initial offset: ``systems.symbolic_disturbed_flight`` (one C++
  SymbolicVectorSystem; ``plant="leaf"``: the LeafSystems of
  ``systems.build_disturbed_flight_diagram``, tested equal);
* without one: ``systems.build_flight_diagram`` (the nominal vehicle, motors and meter; the
  command is applied as it is).

The state, the energy, the applied and the commanded rotor accelerations are logged by
Drake's ``LogVectorOutput`` at ``samples`` equally spaced times on [0, tf] (periodic publish
events, which also end the integrator's steps there) and returned as a :class:`FlightLog`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from ..models import aero, model_of
from ..vehicles.params import Disturbance
from ..verification.verify import integrator_gave_up
from ..models.systems import (build_disturbed_flight_diagram, build_flight_diagram,
                              disturbance_wind,
                       limit_rotor_accel, symbolic_disturbed_flight)


@dataclass(frozen=True)
class FlightLog:
    """The logged time series of a closed-loop flight: times ``t`` (N,) [s], states ``x``
    (N, n_x), the meter's ``energy`` (N,) [J], the ``applied`` rotor accelerations (after
    the rotor limits) and the controller's ``command`` (N, n_u) [rad/s^2], and the wall
    time of the simulation ``seconds``; ``stopped``: why the integration ended before the
    flight's end (its error control failed: a flight thrown out of any flyable state), or
    None."""

    t: np.ndarray
    x: np.ndarray
    energy: np.ndarray
    applied: np.ndarray
    command: np.ndarray
    seconds: float
    stopped: str | None = None


def fly(controller: LeafSystem, vehicle, x0, tf: float, samples: int, *,
        disturbance: Disturbance | None = None, accel: float | None = None,
        accuracy: float = 1e-6, command: str = "rotor_accel_command",
        until=None, plant: str = "symbolic") -> FlightLog:
    """Fly ``vehicle`` (the flown one: a disturbance's errors already applied) from the
    state ``x0`` for ``tf`` s under ``controller`` (its output port ``command``) and log
    ``samples`` times on [0, tf].  ``disturbance``: its wind and gusts, its initial offset
    and the rotor limits (``accel``: the acceleration bound [rad/s^2]); None: the nominal
    Diagram, no limits.  Runge-Kutta 3, error-controlled (``accuracy``), its largest step
    the controller's period.  ``until``: a function of nothing giving the flight's end
    [s] as it stands (a re-planning controller's moving end time), the flight stopping
    there (``tf`` then the latest it may be).  ``plant``: "symbolic" (C++) or "leaf" (the
    Python LeafSystems) for the disturbed flight."""
    start = time.perf_counter()
    model = model_of(vehicle)
    builder = DiagramBuilder()
    if disturbance is None:
        flight, parts = build_flight_diagram(vehicle)
        accel_input = "rotor_accel"
    elif plant == "symbolic" and not aero.flies_forward(vehicle):
        # (a forward-flight vehicle flies the LeafSystems: its inflow is opaque in Drake's
        # Expressions, aero.inflow_node, which Drake cannot evaluate)
        flight, parts = symbolic_disturbed_flight(
            vehicle, wind=disturbance_wind(disturbance, tf), accel=accel)
        accel_input = "rotor_accel_command"
    else:
        flight, parts = build_disturbed_flight_diagram(
            vehicle, wind=disturbance_wind(disturbance, tf), accel=accel)
        accel_input = "rotor_accel_command"
    builder.AddNamedSystem("flight", flight)
    builder.AddNamedSystem("controller", controller)
    builder.Connect(flight.GetOutputPort("state"), controller.get_input_port(0))
    builder.Connect(controller.GetOutputPort(command), flight.GetInputPort(accel_input))
    period = tf / (samples - 1)
    ports = dict(x=flight.GetOutputPort("state"), energy=flight.GetOutputPort("energy"),
                 command=controller.GetOutputPort(command))
    if flight.HasOutputPort("rotor_accel"):
        ports["applied"] = flight.GetOutputPort("rotor_accel")
    loggers = {k: LogVectorOutput(port, builder, period) for k, port in ports.items()}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ResetIntegratorFromFlags(simulator, "runge_kutta3", controller.period)
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    context = simulator.get_mutable_context()
    x0 = np.array(x0, float)
    if disturbance is not None:
        x0[list(model.position)] += np.asarray(disturbance.initial_offset,
                                               float)[:model.dimension]
    quad = parts["quad"].GetMyMutableContextFromRoot(context)
    quad.SetContinuousState(np.concatenate([x0, np.zeros(
        quad.num_continuous_states() - len(x0))]))  # the symbolic plant: and its energy
    simulator.Initialize()
    # The controllers sample at t = 0 in the first step, after the initial publish: log
    # t = 0 again once that sample is taken (the command flown from t = 0, not the held
    # initial value).
    simulator.AdvanceTo(0.0)
    for logger in loggers.values():
        logger.FindMutableLog(context).Clear()
    diagram.ForcedPublish(context)
    if until is not None:
        from pydrake.systems.framework import EventStatus

        def monitor(ctx):
            if ctx.get_time() >= min(tf, until()) - 1e-9:
                return EventStatus.ReachedTermination(diagram, "the flight's end")
            return EventStatus.Succeeded()
        simulator.set_monitor(monitor)
    stopped = None
    try:
        simulator.AdvanceTo(tf)
    except RuntimeError as e:  # the integrator's error control gave up: the flight so far
        if not integrator_gave_up(e):
            raise
        stopped = (f"the closed-loop flight could not be integrated past t = "
                   f"{context.get_time():.3g} s (the integrator's error control failed: "
                   "the flight left any flyable state)")
    end = context.get_time()
    logs = {k: logger.FindLog(context) for k, logger in loggers.items()}
    if abs(logs["x"].sample_times()[-1] - end) > 1e-9 * max(1.0, end):
        diagram.ForcedPublish(context)  # the last periodic sample fell just past the end
    data = {k: log.data().T.copy() for k, log in logs.items()}
    if "applied" not in data:  # the symbolic plant: the limits' output from the logs
        data["applied"] = (data["command"] if disturbance is None else limit_rotor_accel(
            data["command"], data["x"][:, model.rotors], vehicle.w_max, accel))
    return FlightLog(t=logs["x"].sample_times().copy(), x=data["x"],
                     energy=data["energy"][:, 0], applied=data["applied"],
                     command=data["command"], seconds=time.perf_counter() - start,
                     stopped=stopped)
