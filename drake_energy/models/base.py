"""What every vehicle model supplies, and the registry of models."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Model:
    """A vehicle model: where things are in its state vector and what it knows how to do.

    ``rhs(x, a, vehicle)`` is the time derivative of the state (scalar-generic: float,
    AutoDiffXd, Expression).  ``flat_guess(problem, tf, samples)`` returns a dynamically
    consistent initial guess ``(t, x, u)`` in SI units.  ``world_pose(columns)`` maps dense
    state columns (name -> array) to the world pose x, y, z, roll, pitch, yaw [m, rad] of the
    replayed body.  ``rotor_arms`` are the body-frame angles [rad] of the rotor arms and
    ``rotor_spins`` the propellers' turning directions (+1 counter-clockwise), for the
    replay.  ``histories`` are the panels of its state-history figure (title, state names);
    ``path`` the position names of its path figure.
    """

    name: str
    state_names: tuple
    input_names: tuple
    rotors: slice  # rotor speeds [rad/s]
    position: tuple  # indices of positions [m]
    velocity: tuple  # indices of velocities [m/s]
    attitude: tuple  # indices of angles [rad]
    rates: tuple  # indices of angular rates [rad/s]
    rhs: Callable
    flat_guess: Callable
    world_pose: Callable
    rotor_arms: tuple
    rotor_spins: tuple
    histories: tuple
    path: tuple
    doc: str = ""
    input_label: str = "rotor acceleration [rad/s^2]"

    @property
    def n_x(self) -> int:
        return len(self.state_names)

    @property
    def n_u(self) -> int:
        return len(self.input_names)

    @property
    def dimension(self) -> int:
        """Number of position coordinates (3 for a 3D flight, 2 for a planar one)."""
        return len(self.position)

    @property
    def position_names(self) -> tuple:
        return tuple(self.state_names[i] for i in self.position)

    def boundary_state(self, vehicle, position, yaw: float = 0.0) -> np.ndarray:
        """Hover at ``position`` [m] with heading ``yaw`` [rad] (where the model has one): all
        rates and velocities zero, level, every rotor at the vehicle's hover speed."""
        x = np.zeros(self.n_x)
        x[list(self.position)] = position
        if "psi" in self.state_names:
            x[self.state_names.index("psi")] = yaw
        x[self.rotors] = vehicle.hover_speed
        return x


_MODELS: dict[str, Model] = {}


def register(model: Model) -> Model:
    """Make ``model`` known by its name (each models/ module registers its MODEL)."""
    _MODELS[model.name] = model
    return model


def registered() -> tuple:
    """The names of the known models."""
    return tuple(_MODELS)


def get_model(name: str) -> Model:
    try:
        return _MODELS[name]
    except KeyError:
        raise InputError(f"unknown vehicle model '{name}'; known: "
                         + ", ".join(sorted(_MODELS))) from None


def model_of(vehicle) -> Model:
    """The model of a vehicle (its ``model_name``)."""
    return get_model(vehicle.model_name)


def smoothstep7(s):
    """Septic rest-to-rest profile with zero velocity, acceleration and jerk at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**4 * (35 - 84 * s + 70 * s**2 - 20 * s**3)


def derivative(f, t, n: int = 1):
    """n-th derivative of samples ``f`` (first axis) over times ``t``, second order."""
    for _ in range(n):
        f = np.gradient(f, t, axis=0, edge_order=2)
    return f
