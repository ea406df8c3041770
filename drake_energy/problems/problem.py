"""The flight problems: boundary states, bounds, a time mode (:mod:`.modes`) and the terms
(:mod:`.terms`) each part of the problem brings, constraints with their checks."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from ..core.errors import InputError
from ..models import Model, model_of
from ..core.registry import find, register, type_name
from ..vehicles.params import PlanarVehicle, Vehicle, check_wind, from_data, to_data
from . import terms as T
from .battery import BatteryPlan, terms as battery_terms, validate as validate_battery
from .world import World
from .modes import FixedTime, FreeTime, TimeMode, _check_positive, described_mode

# Fields describe() writes in their own form (the rest: every other dataclass field by
# value, so that a new field round-trips with no code here).
_OWN_FORM = {"vehicle", "time", "via", "world", "state_bounds", "max_rotor_accel",
             "extra_terms"}


@dataclass(frozen=True)
class Waypoint:
    """A point the flight passes through [m], in order: at a free passing time or at
    ``time`` [s], flying through it or, with ``stop``, at rest there."""

    position: tuple
    time: float | None = None
    stop: bool = False


class _FlightProblem:
    """What the 3D and the planar problem share (no fields; subclasses are dataclasses with
    ``vehicle``, ``goal``, ``start``, ``time``, ``max_rotor_accel``, ``state_bounds``;
    each registered by its import path, :mod:`drake_energy.core.registry`)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        register(cls)

    @property
    def model(self) -> Model:
        """The vehicle's model (:mod:`drake_energy.models`)."""
        return model_of(self.vehicle)

    def describe(self) -> dict:
        """A JSON-friendly description of the problem; :meth:`from_dict` inverts it."""
        t, v = self.time, self.vehicle
        d = dict(type=type_name(type(self)), name=self.name, kind=self.kind,
                 model=self.model.name, vehicle=v.name,
                 mass_kg=v.m, start=list(self.start), goal=list(self.goal),
                 regeneration=self.regeneration,
                 hover_speed_rad_s=v.hover_speed, w_max_rad_s=v.w_max,
                 max_rotor_accel=self.rotor_accel_limit)  # the true limits (not the plan's)
        if v.energy.avionics_power:  # the avionics' constant draw [W], in the energy
            d["avionics_power_W"] = v.energy.avionics_power
        d.update(self._describe_extra())
        if self.via:
            d["via"] = [dict(position=list(w.position), time=w.time, stop=w.stop)
                        for w in self.via]
        d["time"] = t.describe()
        if self.state_bounds:
            d["state_bounds"] = {k: list(b) for k, b in self.state_bounds.items()}
        d["world"] = self.world.describe()
        if self.extra_terms:
            d["extra_terms"] = [T.term_to_dict(term) for term in self.extra_terms]
        for f in self.__dataclass_fields__:
            if f not in _OWN_FORM and f not in d:
                d[f] = to_data(getattr(self, f))
        d["vehicle_params"] = to_data(v)
        return d

    @staticmethod
    def from_dict(d: dict, vehicle=None) -> "Problem | PlanarProblem":
        """The problem :meth:`describe` wrote (a :class:`Problem` or, for a planar
        vehicle, a :class:`PlanarProblem`): ``Problem.from_dict(p.describe()) == p``.
        ``vehicle``: fly this vehicle instead of the described one.  A description
        without the vehicle by value (written before it was) names a preset: it is read
        with the description's mass, rotor limits, drag and wind; one without its type
        key is the problem of the vehicle's model, and its time mode is the ``kind`` and
        the fields beside it."""
        v = vehicle if vehicle is not None else described_vehicle(d)
        if "type" in d:
            cls = find(d["type"], _FlightProblem, "problem")
        else:
            cls = PlanarProblem if model_of(v).dimension == 2 else Problem
        fields = cls.__dataclass_fields__
        kw = {f: from_data(d[f]) for f in fields if f not in _OWN_FORM and f in d}
        accel = d.get("max_rotor_accel")
        kw.update(
            vehicle=v, time=described_mode(d),
            max_rotor_accel=None if accel == v.max_rotor_accel else accel,
            state_bounds={k: tuple(b) for k, b in (d.get("state_bounds") or {}).items()},
            via=tuple(Waypoint(tuple(w["position"]), w.get("time"), bool(w.get("stop")))
                      for w in d.get("via") or ()),
            world=World.from_dict(d["world"]) if d.get("world") is not None
            else World.empty(),  # written before the world: empty space
            extra_terms=tuple(T.term_from_dict(t) for t in d.get("extra_terms") or ()))
        return cls(**kw)

    def _validate_via(self, dim: int, axes: str):
        via = tuple(w if isinstance(w, Waypoint) else Waypoint(tuple(w)) for w in self.via)
        object.__setattr__(self, "via", via)
        times = [w.time for w in via if w.time is not None]
        for w in via:
            if len(w.position) != dim or not all(math.isfinite(float(c)) for c in w.position):
                raise InputError(f"a waypoint (--via) needs {dim} finite coordinates {axes} in "
                                 f"m, got {tuple(w.position)}")
            if w.time is not None:
                _check_positive("a waypoint time (--via-time)", w.time)
        if any(b <= a for a, b in zip(times, times[1:])):
            raise InputError(f"waypoint times (--via-time) must increase along the waypoints, "
                             f"got {times}")
        if via and not self.time.takes_waypoints:
            raise InputError("waypoints are for fixed time, free time or an energy budget")
        t_end = self.time.tf_bounds[1]
        if times and times[-1] >= t_end:
            raise InputError(f"the last waypoint time (--via-time) {times[-1]:g} s is not before "
                             f"the end time ({t_end:g} s)")

    @property
    def waypoint_positions(self) -> list:
        """start, the waypoints, goal [m]."""
        return [self.start] + [tuple(float(c) for c in w.position) for w in self.via] + [
            self.goal]

    def _require_dimension(self, dim: int, other: str):
        if self.model.dimension != dim:
            raise InputError(
                f"vehicle '{self.vehicle.name}' flies the {self.model.name} model "
                f"({self.model.dimension} position coordinates "
                f"{' '.join(self.model.position_names).upper()}): {other}")

    @property
    def rotor_accel_limit(self) -> float | None:
        """The rotors' |acceleration| limit [rad/s^2] (the problem's, else the vehicle's) or
        None: what the flight may use, the plan keeping its ``headroom`` below it."""
        if self.max_rotor_accel is not None:
            return self.max_rotor_accel
        return self.vehicle.max_rotor_accel

    @property
    def accel_bound(self) -> float | None:
        """The plan's |rotor acceleration| bound [rad/s^2] or None: the limit less the
        ``headroom``."""
        a = self.rotor_accel_limit
        return None if a is None else a * (1.0 - self.headroom)

    @property
    def w_max_plan(self) -> float:
        """The plan's rotor-speed bound [rad/s]: the vehicle's w_max less the ``headroom``
        (the flight flies with the vehicle's w_max)."""
        return self.vehicle.w_max * (1.0 - self.headroom)

    @property
    def kind(self) -> str:
        return self.time.kind

    @property
    def terms(self) -> list:
        """The problem's terms (:mod:`.terms`), each with its constraints and its check, in
        the order they enter the transcription; the time mode comes last."""
        out = [T.BoundaryStates(self), T.Bounds(self)]
        if self.rotor_bounds_between_knots:
            out.append(T.RotorBoundsBetweenKnots(self))
        if not self.regeneration:
            out.append(T.DrawnEnergy(self))
        if self.via:
            out.append(T.Waypoints(self))
        return out + self.world.terms(self) + battery_terms(self) + list(self.extra_terms)

    def tf_guess(self) -> float:
        """End time [s] used to build the initial guess."""
        return self.time.tf_guess(self)

    def state_lower_upper(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper state bounds (n_x): rotor speeds in [0, w_max] always (less
        the headroom: :attr:`w_max_plan`); the problem's bounds override the vehicle's."""
        m = self.model
        lo = np.full(m.n_x, -np.inf)
        hi = np.full(m.n_x, np.inf)
        lo[m.rotors] = 0.0
        hi[m.rotors] = self.w_max_plan
        merged = {name: (a, b) for name, a, b in self.vehicle.state_bounds}
        merged.update(self.state_bounds)
        for name, (a, b) in merged.items():
            i = m.state_names.index(name)
            lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
        return lo, hi

    def _validate(self, dim: int, axes: str):
        """The vehicle can hover; positions, accel bound, state bounds and the boundary
        states against them; the world and the points in it; an energy budget has its
        rotor-acceleration bound."""
        v = self.vehicle
        h = self.headroom
        if not (isinstance(h, (int, float)) and 0.0 <= h < 1.0):
            raise InputError(f"the headroom (--headroom) must be a percentage in [0, 100), got "
                             f"{100 * h if isinstance(h, (int, float)) else h!r}")
        thrust_weight = v.n_rotors * v.kappa_b * self.w_max_plan**2 / (v.m * v.g)
        if not thrust_weight > 1.0:
            raise InputError(f"vehicle '{v.name}' cannot hover: thrust/weight "
                             f"{thrust_weight:.2f} at its w_max {v.w_max:g} rad/s"
                             + (f" less the {100 * h:g} % headroom (--headroom)" if h else "")
                             + f" with mass {v.m:g} kg (needs > 1)")
        if any(getattr(v, "wind", ())):
            check_wind(v, v.m, v.drag, v.wind)
        self.time.validate(self)
        for label, p in (("goal", self.goal), ("start", self.start)):
            if len(p) != dim or not all(math.isfinite(float(c)) for c in p):
                raise InputError(f"the {label} (--{label}) needs {dim} finite coordinates {axes} "
                                 f"in m for vehicle '{self.vehicle.name}', got {tuple(p)}")
        object.__setattr__(self, "goal", tuple(float(c) for c in self.goal))
        object.__setattr__(self, "start", tuple(float(c) for c in self.start))
        self._validate_via(dim, axes)
        if not isinstance(self.world, World):
            raise InputError(f"world must be a drake_energy World, got {type(self.world)}")
        points = {"start": self.start, "goal": self.goal}
        points.update({f"waypoint {i + 1}": w.position for i, w in enumerate(self.via)})
        self.world.validate(self, points)
        validate_battery(self)
        if self.max_rotor_accel is not None and not self.max_rotor_accel > 0:
            raise InputError(
                f"--max-rotor-accel must be positive (rad/s^2), got {self.max_rotor_accel}")
        names = self.model.state_names
        for name, (lo, hi) in self.state_bounds.items():
            if name not in names:
                raise InputError(f"unknown state '{name}' in state bounds; known: "
                                 + " ".join(names))
            if lo > hi:
                raise InputError(f"state bound for {name} has lower {lo} > upper {hi}")
        lo, hi = self.state_lower_upper()
        for label, x in (("start", self.x_start), ("goal", self.x_goal)):
            bad = [(names[i], x[i], lo[i], hi[i]) for i in range(len(names))
                   if (label == "start" or i in self.terminal_indices)
                   and not lo[i] - 1e-9 <= x[i] <= hi[i] + 1e-9]
            if bad:
                n, val, lo_i, hi_i = bad[0]
                raise InputError(f"the {label} state is outside the state bounds of "
                                 f"{self.vehicle.name}: {n} = {val:g} not in "
                                 f"[{lo_i:g}, {hi_i:g}]")


def described_vehicle(d: dict, base=None):
    """The vehicle of a problem's description: by value, else its preset (see
    :meth:`_FlightProblem.from_dict`); with a ``base`` vehicle, that one given the
    description's mass, rotor-speed limit, drag and wind."""
    if base is None and d.get("vehicle_params"):
        return from_data(d["vehicle_params"])
    from ..vehicles.files import get_vehicle
    v = base if base is not None else get_vehicle(d.get("vehicle", ""))
    if d.get("mass_kg"):
        v = v.with_mass(float(d["mass_kg"]))
    v = v.with_limits(w_max=d.get("w_max_rad_s"))
    if "drag" in d and hasattr(v, "in_air"):
        v = v.in_air(drag=tuple(d["drag"]), wind=tuple(d.get("wind", (0.0, 0.0, 0.0))))
    return v


@dataclass(frozen=True)
class Problem(_FlightProblem):
    """Hover-to-hover flight of a 3D quadrotor (morbidi2016 eq. 13 boundary states).

    Positions [m], yaw [rad]; both ends have zero velocities, zero roll and pitch and
    all rotors at the vehicle's hover speed.  ``state_bounds`` maps state names of
    its model to (lower, upper) in SI units.
    """

    vehicle: Vehicle
    goal: tuple
    time: TimeMode
    start: tuple = (0.0, 0.0, 0.0)
    start_yaw: float = 0.0
    goal_yaw: float = 0.0
    max_rotor_accel: float | None = None  # |a_j| bound [rad/s^2]; None: vehicle default
    state_bounds: dict = field(default_factory=dict)
    name: str = ""
    rotor_bounds_between_knots: bool = True  # rotor speeds within bounds between knots too
    regeneration: bool = True  # the drives return braking energy (False: count e*i > 0 only)
    via: tuple = ()  # Waypoints (or positions) passed in order
    world: World = field(default_factory=World)  # floor, geofence, obstacles (default: z >= 0)
    extra_terms: tuple = ()  # further Terms (frozen dataclasses), placed after the world's
    battery: BatteryPlan | None = None  # reserve, least voltage, start charge (problems.battery)
    headroom: float = 0.0  # the plan keeps this share [-] below w_max and the accel limit

    terminal_weight = None  # the goal state is a hard constraint

    def _describe_extra(self) -> dict:
        v = self.vehicle
        return dict(start_yaw=self.start_yaw, goal_yaw=self.goal_yaw, drag=list(v.drag),
                    wind=list(v.wind))

    def __post_init__(self):
        self._require_dimension(3, "a planar vehicle flies a PlanarProblem (its goal X Z), not a "
                                "Problem")
        self._validate(3, "X Y Z")

    @property
    def terminal_indices(self) -> tuple:
        """Every state is fixed at tf (hover at the goal), but those the time mode frees
        (the maximum range: the end position on the heading's line)."""
        free = getattr(self.time, "free_goal_states", ())
        names = self.model.state_names
        # the sphere's largest component, kept by its sign (terms.on_sphere, BoundaryStates)
        free = tuple(free) + T.on_sphere(self.model, names, self.x_goal)[1]
        return tuple(i for i in range(self.model.n_x) if names[i] not in free)

    @property
    def x_start(self) -> np.ndarray:
        """Initial state (n_x) in SI units: hover at the start."""
        return self.model.boundary_state(self.vehicle, self.start, self.start_yaw)

    @property
    def x_goal(self) -> np.ndarray:
        """Final state (n_x) in SI units: hover at the goal."""
        return self.model.boundary_state(self.vehicle, self.goal, self.goal_yaw)


@dataclass(frozen=True)
class PlanarProblem(_FlightProblem):
    """Rest-to-rest flight of the planar quadrotor, morbidi2021 eqs. (27)-(28).

    Positions (x, z) [m].  At t = 0: at rest, theta = 0, rotors at hover speed.  At T:
    position, velocity and angular velocity reach the goal through the penalty
    h = alpha ||x(T) - x_T||^2 (``terminal_weight`` = alpha [J per unit^2], 4e5 in the paper)
    or, with ``terminal_weight=None``, as equality constraints; theta and the rotor speeds
    are free at T.  Free rotor speeds let the optimum spin the rotors down at the end and
    recover their kinetic energy as negative e*i (regeneration, which the motor model
    allows); ``terminal_hover=True`` asks for hover (theta = 0, w = w_hover) at T instead.
    Only fixed or free end time (no energy budget).
    """

    vehicle: PlanarVehicle
    goal: tuple
    time: Union[FixedTime, FreeTime]
    start: tuple = (0.0, 0.0)
    terminal_weight: float | None = 4e5
    max_rotor_accel: float | None = None  # |u_j| bound [rad/s^2]; None: vehicle default
    state_bounds: dict = field(default_factory=dict)
    name: str = ""
    terminal_hover: bool = False  # also theta = 0 and hover rotor speeds at T (not the paper)
    rotor_bounds_between_knots: bool = True  # rotor speeds within bounds between knots too
    regeneration: bool = True  # the drives return braking energy (False: count e*i > 0 only)
    via: tuple = ()  # Waypoints (or positions (x, z)) passed in order
    world: World = field(default_factory=World)  # floor, geofence, obstacles (default: z >= 0)
    extra_terms: tuple = ()  # further Terms (frozen dataclasses), placed after the world's
    battery: BatteryPlan | None = None  # reserve, least voltage, start charge (problems.battery)
    headroom: float = 0.0  # the plan keeps this share [-] below w_max and the accel limit

    def _describe_extra(self) -> dict:
        return dict(terminal_weight=self.terminal_weight, terminal_hover=self.terminal_hover)

    @property
    def terminal_indices(self) -> tuple:
        """States imposed at T: positions, velocities and rates (x, vx, z, vz, theta_dot;
        the paper leaves theta, w_r, w_l free); all of them with ``terminal_hover``."""
        m = self.model
        if self.terminal_hover:
            return tuple(range(m.n_x))
        return tuple(sorted(m.position + m.velocity + m.rates))

    def __post_init__(self):
        self._require_dimension(2, "a 3D vehicle flies a Problem (its goal X Y Z), not a "
                                "PlanarProblem")
        if not isinstance(self.time, (FixedTime, FreeTime)):
            raise InputError("the planar problem (morbidi2021) has fixed or free end time, "
                             "not an energy budget")
        w = self.terminal_weight
        if w is not None and not (isinstance(w, (int, float)) and math.isfinite(w) and w > 0):
            raise InputError(f"the terminal penalty weight (--terminal-weight) must be > 0, got "
                             f"{w} (None, or "
                             "--hard-terminal, for equality constraints)")
        self._validate(2, "X Z")

    @property
    def x_start(self) -> np.ndarray:
        """Initial state (n_x) in SI units: at rest, level, rotors at hover."""
        return self.model.boundary_state(self.vehicle, self.start)

    @property
    def x_goal(self) -> np.ndarray:
        """Target state x_T (n_x); only ``terminal_indices`` are imposed."""
        return self.model.boundary_state(self.vehicle, self.goal)

    def tf_guess(self) -> float:
        """End time [s] for the initial guess: the fixed T, else 1.2 T_min (the paper's
        free-time optima are 1.08-1.3 T_min) within the bounds."""
        t = self.time
        if t.fixed_tf is not None:
            return t.fixed_tf
        return float(np.clip(1.2 * t.tf_min, t.tf_min, t.tf_max))


GUESS_SPEED_SHARE = 0.9  # the max-range guess: 0.9 of the speed, 0.9 of the fastest flight


def max_range_problem(vehicle, *, heading_rad: float = 0.0, reserve_pct: float = 0.0,
                      start: tuple = (0.0, 0.0, 0.0), energy_J: float | None = None,
                      **kwargs) -> Problem:
    """The farthest hover-to-hover flight of ``vehicle`` along ``heading_rad`` [rad] on its
    battery down to ``reserve_pct`` [%] (or on ``energy_J`` [J]): a :class:`Problem` with the
    :class:`~.modes.MaxRange` mode, its guess the steady best-range flight of
    :func:`drake_energy.performance.endurance.endurance`.  The flight needs drag to have a
    finite range:
    a vehicle whose plan has none flies with its ``reference_drag`` (``describe()`` says so
    under ``drag``); ``kwargs`` go to the Problem (world, max_rotor_accel, name, ...)."""
    from ..models.aero import flies_forward
    from ..performance.endurance import drag_of, endurance
    from .modes import MaxRange
    if getattr(vehicle, "battery", None) is None:  # (endurance says it too, after the drag)
        raise InputError(f"vehicle '{vehicle.name}' has no battery: the farthest flight needs "
                         "its pack ([battery] capacity_As, voltage in its file)")
    if flies_forward(vehicle):  # drag (its CdA), but the quadratic-drag OCP does not converge
        raise InputError(
            f"--max-range does not plan a forward-flight vehicle yet: '{vehicle.name}' has "
            f"drag (its [forward_flight] CdA {vehicle.forward_flight.CdA:g} m^2, quadratic), "
            "but the farthest-flight problem is not solved on it; drake-energy endurance "
            f"--vehicle {vehicle.name} gives its steady best range")
    drag, _ = drag_of(vehicle)
    vehicle = vehicle.in_air(drag=drag)
    steady = endurance(vehicle, reserve_pct=reserve_pct)
    budget = steady.best_range_power_W * steady.best_range_time_s
    if energy_J is not None:
        _check_positive("the energy budget", energy_J)
        if energy_J > budget * (1 + 1e-9):
            raise InputError(f"the energy budget {energy_J:g} J is more than the battery of "
                             f"'{vehicle.name}' gives down to a {reserve_pct:g} % reserve "
                             f"({budget:.0f} J)")
        budget = float(energy_J)
    tf = budget / steady.best_range_power_W
    # the guess cruises below the fastest level flight (its ramps need thrust to spare)
    distance = GUESS_SPEED_SHARE * min(steady.best_range_speed_m_s,
                                       GUESS_SPEED_SHARE * steady.max_speed_m_s) * tf
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    start = tuple(float(v) for v in start)
    goal = (start[0] + c * distance, start[1] + s * distance, start[2])
    mode = MaxRange(budget, heading_rad=float(heading_rad), tf_guess_s=tf,
                    tf_max=min(max(4.0 * tf, 10.0), 3600.0), reserve_pct=float(reserve_pct))
    return Problem(vehicle=vehicle, goal=goal, time=mode, start=start, **kwargs)
