"""What the studio's page sets: the controls (goal, end time, wind, payload, vehicle,
obstacles), its sliders and buttons, and the problem the controls ask for."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ...core.errors import InputError
from ...outputs.results import Result
from ...problems import FixedTime, FreeTime, Problem
from ...problems.world import Sphere

PRESETS_3D = ("phantom2", "q1", "q2")  # the vehicles "switch vehicle" cycles through
MAX_OBSTACLES = 30
BUTTONS = {"solve": "solve (verified, mesh refined)", "add": "add obstacle",
           "remove": "remove selected obstacle", "vehicle": "switch vehicle",
           "free": "free end time on/off", "fly": "fly it (closed loop)", "save": "save flight",
           "undo": "undo"}

# Example goals of the shipped scenes (their files' comments): goal [m], time mode, rotor
# acceleration bound [rad/s^2] (ganchaudhuri's for the Phantom 2's motor).
SCENE_FLIGHTS = {"poles": ((10.0, 0.0, 2.0), FixedTime(12.0), 1000.0),
                 "courtyard": ((14.0, 0.0, 1.0), FreeTime(0.5, 60.0), 1000.0)}


@dataclass(frozen=True)
class Controls:
    """What the page sets: the goal [m] and its yaw [deg], the end time [s] or, with
    ``free_time``, its bounds [s], the wind speed [m/s] and the direction it blows towards
    [deg from +x, anticlockwise], a payload [kg] added to the vehicle's mass, the vehicle
    (a key of the studio's vehicles), the obstacles and the selected one."""

    goal: tuple
    goal_yaw_deg: float
    tf: float
    free_time: bool
    tf_min: float
    tf_max: float
    wind_speed: float
    wind_dir_deg: float
    payload_kg: float
    vehicle: str
    obstacles: tuple
    selected: int = 0

    @staticmethod
    def of(problem: Problem, vehicle: str) -> "Controls":
        t = problem.time
        wind = np.asarray(problem.vehicle.wind, float)
        free = isinstance(t, FreeTime)
        lo, hi = t.tf_bounds
        return Controls(goal=tuple(problem.goal), goal_yaw_deg=math.degrees(problem.goal_yaw),
                        tf=float(t.fixed_tf if t.fixed_tf is not None else problem.tf_guess()),
                        free_time=free, tf_min=float(lo if free else 0.5),
                        tf_max=float(hi if free else max(60.0, 2 * t.tf_bounds[1])),
                        wind_speed=float(np.hypot(wind[0], wind[1])),
                        wind_dir_deg=float(math.degrees(math.atan2(wind[1], wind[0]))),
                        payload_kg=0.0, vehicle=vehicle, obstacles=tuple(problem.world.obstacles))


@dataclass(frozen=True)
class Slider:
    key: str
    label: str
    lo: float
    hi: float
    step: float

    def rounded(self, value: float) -> float:
        """``value`` within the slider's range, rounded to its step's decimals (a payload
        of 0.1 + 0.2 kg reads 0.3, not 0.30000000000000004)."""
        decimals = max(0, -math.floor(math.log10(self.step) + 1e-9))
        return round(float(np.clip(value, self.lo, self.hi)), decimals)


def sliders(base: Problem) -> list:
    """The page's sliders for flights like ``base`` (the goal's within its geofence or
    reach)."""
    g, w = np.asarray(base.goal, float), base.world
    reach = max(10.0, 2.0 * float(np.max(np.abs(np.subtract(base.goal, base.start)))))
    lo = np.asarray(base.start, float) - reach
    hi = np.asarray(base.start, float) + reach
    if w.geofence is not None:
        lo, hi = np.asarray(w.geofence[0::2]), np.asarray(w.geofence[1::2])
    if w.floor is not None:
        lo[2] = w.floor
    lo, hi = np.minimum(lo, g), np.maximum(hi, g)
    out = [Slider(f"goal_{a}", f"goal {a} [m]", float(np.floor(lo[i])), float(np.ceil(hi[i])),
                  0.05) for i, a in enumerate("xyz")]
    out += [Slider("goal_yaw_deg", "goal yaw [deg]", -180.0, 180.0, 1.0),
            Slider("tf", "end time [s]", 0.5, 120.0, 0.1),
            Slider("tf_min", "free: tf min [s]", 0.5, 60.0, 0.1),
            Slider("tf_max", "free: tf max [s]", 1.0, 120.0, 0.1),
            Slider("wind_speed", "wind speed [m/s]", 0.0, 15.0, 0.1),
            Slider("wind_dir_deg", "wind towards [deg]", -180.0, 180.0, 5.0),
            Slider("payload_kg", "payload [kg]", 0.0, 2.0, 0.05),
            Slider("selected", "obstacle #", 0.0, MAX_OBSTACLES - 1.0, 1.0)]
    out += [Slider(f"obstacle_{a}", f"obstacle {a} [m]", float(np.floor(lo[i])),
                   float(np.ceil(hi[i])), 0.05) for i, a in enumerate("xyz")]
    out.append(Slider("obstacle_size", "obstacle size [m]", 0.05, 5.0, 0.05))
    return out


def slider_values(c: Controls) -> dict:
    """The sliders' values for controls ``c``."""
    d = dict(goal_x=c.goal[0], goal_y=c.goal[1], goal_z=c.goal[2],
             goal_yaw_deg=c.goal_yaw_deg, tf=c.tf, tf_min=c.tf_min, tf_max=c.tf_max,
             wind_speed=c.wind_speed, wind_dir_deg=c.wind_dir_deg, payload_kg=c.payload_kg,
             selected=float(c.selected))
    if c.obstacles:
        o = c.obstacles[min(c.selected, len(c.obstacles) - 1)]
        d.update(obstacle_x=o.centre[0], obstacle_y=o.centre[1], obstacle_z=o.centre[2],
                 obstacle_size=o.extent)
    return d


def with_values(c: Controls, v: dict, changed: set) -> Controls:
    """Controls ``c`` with the slider values ``v`` (only the ``changed`` keys are read); an
    obstacle's size is its shape's ``extent`` (a sphere's or cylinder's radius, half a
    box's largest side: the box scaled)."""
    goal = tuple(v[f"goal_{a}"] if f"goal_{a}" in changed else c.goal[i]
                 for i, a in enumerate("xyz"))
    kw = {k: v[k] for k in ("goal_yaw_deg", "tf", "tf_min", "tf_max", "wind_speed",
                            "wind_dir_deg", "payload_kg") if k in changed}
    obstacles = list(c.obstacles)
    selected = int(round(v["selected"])) if "selected" in changed else c.selected
    if obstacles and changed & {"obstacle_x", "obstacle_y", "obstacle_z", "obstacle_size"}:
        k = min(selected, len(obstacles) - 1)
        o = obstacles[k]
        if "obstacle_size" in changed:
            o = o.scaled(v["obstacle_size"])
        o = o.moved(tuple(float(v[f"obstacle_{a}"]) if f"obstacle_{a}" in changed
                          else float(o.centre[i]) for i, a in enumerate("xyz")))
        obstacles[k] = o
    return dataclasses.replace(c, goal=goal, obstacles=tuple(obstacles), selected=selected,
                               **kw)


def with_press(c: Controls, key: str, vehicles: list, path=None, start=None) -> Controls:
    """Controls ``c`` after the button ``key`` (add, remove, vehicle, free; another: ``c``);
    "add" puts a sphere (r 0.5 m) across the middle of ``path`` (3, M), else halfway from
    ``start`` to the goal."""
    if key == "add":
        if len(c.obstacles) >= MAX_OBSTACLES:
            raise InputError(f"at most {MAX_OBSTACLES} obstacles")
        centre = (path[:, path.shape[1] // 2] if path is not None
                  else 0.5 * (np.asarray(c.goal) + np.asarray(start)))
        # to the centimetre, as the obstacle sliders (step 0.05 m) give it: the read-out
        # names it (a path's midpoint is 2.3456789 m)
        o = Sphere(tuple(round(float(v), 2) + 0.0 for v in centre), 0.5)
        return dataclasses.replace(c, obstacles=c.obstacles + (o,), selected=len(c.obstacles))
    if key == "remove" and c.obstacles:
        k = min(c.selected, len(c.obstacles) - 1)
        return dataclasses.replace(c, obstacles=c.obstacles[:k] + c.obstacles[k + 1:],
                                   selected=max(0, k - 1))
    if key == "vehicle":
        return dataclasses.replace(c, vehicle=vehicles[(vehicles.index(c.vehicle) + 1)
                                                       % len(vehicles)], payload_kg=0.0)
    if key == "free":
        return dataclasses.replace(c, free_time=not c.free_time)
    return c


def studio_problem(base: Problem, c: Controls, vehicle) -> Problem:
    """The problem the controls ask for (InputError naming what is wrong)."""
    v = vehicle.with_mass(vehicle.m + c.payload_kg) if c.payload_kg else vehicle
    if c.wind_speed > 0:
        drag = v.drag if any(v.drag) else v.reference_drag
        if not any(drag):
            raise InputError(f"wind acts through drag: vehicle '{v.name}' has no drag or "
                             "reference drag in its file")
        a = math.radians(c.wind_dir_deg)
        v = v.in_air(drag=drag, wind=(c.wind_speed * math.cos(a), c.wind_speed * math.sin(a),
                                      0.0))
    time_mode = FreeTime(c.tf_min, c.tf_max) if c.free_time else FixedTime(c.tf)
    return dataclasses.replace(base, vehicle=v, goal=tuple(c.goal),
                               goal_yaw=math.radians(c.goal_yaw_deg), time=time_mode,
                               world=dataclasses.replace(base.world, obstacles=c.obstacles))


def problem_of_result(result: Result, vehicle=None) -> Problem:
    """The 3D problem a result was solved for, read by ``Problem.from_dict`` (its extra terms
    and battery plan kept), on ``vehicle`` (a preset, a file, a vehicle; None: the result's
    own, by value); a time mode the studio has no sliders for (an energy budget, the fastest
    or the farthest flight) becomes the end time the result flew."""
    from ...flight.tracking import planned_vehicle
    p = result.problem or {}
    if len(p.get("goal", ())) != 3:
        raise InputError("the studio plans 3D flights; this result is not one "
                         f"(model {p.get('model')!r})")
    problem = Problem.from_dict(p, None if vehicle is None else planned_vehicle(result, vehicle))
    if not isinstance(problem, Problem):
        raise InputError(f"the studio plans 3D flights; this result is not one (model "
                         f"{problem.model.name!r})")
    if not isinstance(problem.time, (FixedTime, FreeTime)):
        problem = dataclasses.replace(problem, time=FixedTime(float(result.tf_s)))
    return problem


def scene_problem(scene: str, vehicle="phantom2") -> Problem:
    """A flight through a scene (a shipped name or a file): the shipped scenes' example
    goals (their files' comments), else scenario 1's goal in 20 s."""
    from ...problems.scene_files import load_scene
    from ...vehicles.files import get_vehicle
    world = load_scene(scene)
    goal, time_mode, accel = SCENE_FLIGHTS.get(str(scene), ((4.0, 5.0, 6.0), FixedTime(20.0),
                                                           None))
    v = get_vehicle(vehicle) if isinstance(vehicle, str) else vehicle
    return Problem(vehicle=v, goal=goal, time=time_mode, max_rotor_accel=accel, world=world,
                   name=f"scene {scene}")
