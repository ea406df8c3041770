"""Replay a result in MeshCat: trajectory source -> quadrotor geometry -> SceneGraph ->
MeshcatVisualizer, in real time in a browser, or recorded into a standalone HTML page.

Propellers turn at a rate proportional to the rotor speeds, slowed by ``spin_scale`` (a
912 rad/s rotor turns 145 times a second, which a 30 frame/s animation cannot show).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import (Box, Cylinder, FramePoseVector, GeometryFrame, GeometryInstance,
                              MakePhongIllustrationProperties, Meshcat, MeshcatVisualizer,
                              MeshcatVisualizerParams, Rgba, Role, SceneGraph, Sphere)
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from . import dynamics as dyn
from .errors import InputError
from .results import Result

MOTOR1 = Rgba(0.1, 0.3, 1.0, 1.0)  # motor 1 in blue, as in morbidi2016 Fig. 3
OTHER = Rgba(0.85, 0.85, 0.85, 1.0)
BODY = Rgba(0.25, 0.25, 0.28, 1.0)


class QuadrotorGeometry(LeafSystem):
    """Poses of the body and its propellers from (x, y, z, roll, pitch, yaw, one spin angle
    per rotor).

    Rotor j sits at the end of an arm at body-frame angle ``rotor_arms[j]`` [rad] (the
    model's: rotors 1 and 3 on the x axis, 2 and 4 on y for the 3D quadrotor; right on +x,
    left on -x for the planar one); rotor 1 is blue.
    """

    def __init__(self, scene_graph: SceneGraph, rotor_arms=(0.0, np.pi / 2, np.pi,
                                                            3 * np.pi / 2),
                 arm: float = 0.175, prop_radius: float = 0.12, name: str = "quadrotor"):
        super().__init__()
        self.source_id = scene_graph.RegisterSource(f"drake_energy_{name}")
        self.arm = arm
        self.rotor_arms = tuple(rotor_arms)
        self.body_frame = scene_graph.RegisterFrame(self.source_id,
                                                    GeometryFrame("quadrotor_body"))
        self._add(scene_graph, self.body_frame, "body", Box(0.12, 0.12, 0.05), BODY)
        for j, angle in enumerate(self.rotor_arms):
            X = RigidTransform(RotationMatrix.MakeZRotation(angle)) @ RigidTransform(
                [arm / 2, 0, 0])
            self._add(scene_graph, self.body_frame, f"arm{j}", Box(arm, 0.02, 0.015), BODY, X)
        self.prop_frames = []
        for j in range(len(self.rotor_arms)):
            frame = scene_graph.RegisterFrame(self.source_id, self.body_frame,
                                              GeometryFrame(f"propeller{j + 1}"))
            color = MOTOR1 if j == 0 else OTHER
            self._add(scene_graph, frame, f"prop{j + 1}", Box(2 * prop_radius, 0.025, 0.006),
                      color)
            self._add(scene_graph, frame, f"hub{j + 1}", Cylinder(0.018, 0.03), color)
            self.prop_frames.append(frame)
        self.DeclareVectorInputPort("pose_and_spin", 6 + len(self.rotor_arms))
        self.DeclareAbstractOutputPort("geometry_pose",
                                       lambda: AbstractValue.Make(FramePoseVector()),
                                       self._calc_poses)

    def _add(self, scene_graph, frame, name, shape, color, X=None):
        g = scene_graph.RegisterGeometry(
            self.source_id, frame, GeometryInstance(X or RigidTransform(), shape, name))
        scene_graph.AssignRole(self.source_id, g, MakePhongIllustrationProperties(
            [color.r(), color.g(), color.b(), color.a()]))

    def _calc_poses(self, context, output):
        q = self.get_input_port(0).Eval(context)
        poses = output.get_mutable_value()
        poses.clear()
        X_WB = RigidTransform(RollPitchYaw(q[3], q[4], q[5]), q[0:3])
        poses.set_value(self.body_frame, X_WB)
        for j, (frame, angle) in enumerate(zip(self.prop_frames, self.rotor_arms)):
            offset = self.arm * np.array([np.cos(angle), np.sin(angle), 0.0])
            poses.set_value(frame, RigidTransform(RotationMatrix.MakeZRotation(q[6 + j]),
                                                  offset + [0, 0, 0.02]))


def result_model(result: Result):
    """The model a result was computed with (its problem's ``model``, else found from its
    state names)."""
    from .models import get_model, registered
    name = result.problem.get("model") if isinstance(result.problem, dict) else None
    if name in registered():
        return get_model(name)
    for candidate in registered():
        model = get_model(candidate)
        if list(result.state_names[:model.n_x]) == list(model.state_names):
            return model
    raise InputError("replay needs a result of a known model (states "
                     + " ".join(result.state_names) + ")")


def pose_trajectory(result: Result, spin_scale: float = 0.02,
                    samples: int = 600) -> PiecewisePolynomial:
    """(x, y, z, roll, pitch, yaw, one spin angle per rotor) on a dense grid; the model maps
    its states to the world pose (a planar result flies in the world xz-plane)."""
    model = result_model(result)
    t = np.linspace(result.t[0], result.t[-1], samples)
    x, _ = result.sample(t)  # the transcription's own interpolant between knots
    col = {n: x[:, result.state_names.index(n)] for n in model.state_names}
    pose = model.world_pose(col)
    rotor_names = model.state_names[model.rotors]
    spins = [sign * spin_scale * dyn.cumulative_trapezoid(col[name], t)
             for name, sign in zip(rotor_names, model.rotor_spins)]
    data = np.vstack([pose["x"], pose["y"], pose["z"], pose["roll"], pose["pitch"],
                      pose["yaw"], *spins])
    return PiecewisePolynomial.FirstOrderHold(t, data)


def start_meshcat() -> Meshcat:
    """A MeshCat server on a free local port, or an InputError saying none is free."""
    try:
        return Meshcat()
    except RuntimeError as e:
        raise InputError(f"cannot start MeshCat (no free port?): {e}") from None


PATH_COLORS = (Rgba(0.9, 0.4, 0.1, 1.0), Rgba(0.2, 0.6, 0.9, 1.0), Rgba(0.6, 0.2, 0.8, 1.0))


def replay(result, *, meshcat: Meshcat | None = None, realtime: bool = True,
           record: bool = True, spin_scale: float = 0.02) -> Meshcat:
    """Play ``result`` (or a list of results, side by side: e.g. the optimum and the
    closed-loop baseline) in MeshCat, optionally at real time, and keep the recording."""
    results = list(result) if isinstance(result, (list, tuple)) else [result]
    meshcat = meshcat or start_meshcat()
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    paths = []
    for i, r in enumerate(results):
        model = result_model(r)
        geometry = builder.AddSystem(QuadrotorGeometry(scene_graph, model.rotor_arms,
                                                       name=f"quadrotor{i}"))
        source = builder.AddSystem(TrajectorySource(pose_trajectory(r, spin_scale)))
        builder.Connect(source.get_output_port(0), geometry.get_input_port(0))
        builder.Connect(geometry.get_output_port(0),
                        scene_graph.get_source_pose_port(geometry.source_id))
        pose = model.world_pose({n: r.state(n) for n in model.state_names})
        path = np.vstack([pose["x"], pose["y"], pose["z"]])
        meshcat.SetLine(f"/drake_energy/path{i}" if i else "/drake_energy/path", path, 2.0,
                        PATH_COLORS[i % len(PATH_COLORS)])
        paths.append(path)
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    diagram = builder.Build()
    path = paths[0]
    for name, k, color in (("start", 0, Rgba(0.1, 0.8, 0.2, 1)), ("goal", -1,
                                                                   Rgba(0.9, 0.1, 0.1, 1))):
        meshcat.SetObject(f"/drake_energy/{name}", Sphere(0.08), color)
        meshcat.SetTransform(f"/drake_energy/{name}", RigidTransform(path[:, k]))
    center = 0.5 * (path[:, 0] + path[:, -1])
    extent = max(float(np.ptp(path, axis=1).max()), 1.0)
    meshcat.SetCameraPose(center + extent * np.array([0.8, -1.1, 0.6]), center)
    simulator = Simulator(diagram)
    if realtime:
        simulator.set_target_realtime_rate(1.0)
    if record:
        meshcat.StartRecording(frames_per_second=30.0)
    simulator.Initialize()
    simulator.AdvanceTo(max(r.t[-1] for r in results))
    if record:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    return meshcat


def write_html(result, path, *, spin_scale: float = 0.02) -> None:
    """Record the replay (one result or a list) and write a standalone page."""
    meshcat = replay(result, realtime=False, spin_scale=spin_scale)
    with open(path, "w") as f:
        f.write(meshcat.StaticHtml())
