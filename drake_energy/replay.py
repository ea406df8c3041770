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
    """Poses of the body and four propellers from (x, y, z, phi, theta, psi, 4 spin angles).

    Rotor j sits on the arm at angle (j - 1) * 90 degrees from the body x axis (rotors 1 and
    3 on the x axis, 2 and 4 on the y axis, as eq. (4) uses them).  With ``rotors=2`` (the
    planar vehicle) only the right (+x, blue) and left (-x) rotors are drawn.
    """

    def __init__(self, scene_graph: SceneGraph, arm: float = 0.175, prop_radius: float = 0.12,
                 rotors: int = 4, name: str = "quadrotor"):
        super().__init__()
        self.source_id = scene_graph.RegisterSource(f"drake_energy_{name}")
        self.arm = arm
        self.body_frame = scene_graph.RegisterFrame(self.source_id,
                                                    GeometryFrame("quadrotor_body"))
        self._add(scene_graph, self.body_frame, "body", Box(0.12, 0.12, 0.05), BODY)
        for i, angle in enumerate((0.0, np.pi / 2) if rotors == 4 else (0.0,)):
            arm_box = Box(2 * arm, 0.02, 0.015)
            X = RigidTransform(RotationMatrix.MakeZRotation(angle), [0, 0, 0])
            self._add(scene_graph, self.body_frame, f"arm{i}", arm_box, BODY, X)
        self.prop_frames = []
        self.rotor_index = list(range(4)) if rotors == 4 else [0, 2]
        for j in self.rotor_index:
            frame = scene_graph.RegisterFrame(self.source_id, self.body_frame,
                                              GeometryFrame(f"propeller{j + 1}"))
            color = MOTOR1 if j == 0 else OTHER
            self._add(scene_graph, frame, f"prop{j + 1}", Box(2 * prop_radius, 0.025, 0.006),
                      color)
            self._add(scene_graph, frame, f"hub{j + 1}", Cylinder(0.018, 0.03), color)
            self.prop_frames.append(frame)
        self.DeclareVectorInputPort("pose_and_spin", 10)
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
        for j, frame in zip(self.rotor_index, self.prop_frames):
            angle = (j * np.pi / 2)
            offset = self.arm * np.array([np.cos(angle), np.sin(angle), 0.0])
            poses.set_value(frame, RigidTransform(RotationMatrix.MakeZRotation(q[6 + j]),
                                                  offset + [0, 0, 0.02]))


def pose_trajectory(result: Result, spin_scale: float = 0.02,
                    samples: int = 600) -> PiecewisePolynomial:
    """(x, y, z, phi, theta, psi, spin angles) on a dense grid from a 3D or planar result.

    A planar result flies in the world xz-plane: its pitch theta (thrust along
    (-sin theta, cos theta)) is a rotation of -theta about the world y axis; the right rotor
    is drawn as rotor 1 (+x), the left as rotor 3 (-x).
    """
    names = result.state_names
    t = np.linspace(result.t[0], result.t[-1], samples)
    if "w_r" in names:
        zero = np.zeros_like(t)
        col = {n: np.interp(t, result.t, result.state(n)) for n in ("x", "z", "theta",
                                                                     "w_r", "w_l")}
        col.update(y=zero, phi=zero, psi=zero, theta=-col["theta"], w1=col["w_r"], w2=zero,
                   w3=col["w_l"], w4=zero)
    elif "w1" in names:
        col = {n: np.interp(t, result.t, result.state(n)) for n in
               ("x", "y", "z", "phi", "theta", "psi", "w1", "w2", "w3", "w4")}
    else:
        raise InputError("replay needs rotor speeds (w1..w4, or w_r, w_l) in the result; got "
                         "states " + " ".join(names))
    spins = []
    for j, sign in zip(range(4), (1.0, -1.0, 1.0, -1.0)):  # 1, 3 counter-clockwise
        w = col[f"w{j + 1}"]
        angle = dyn.cumulative_trapezoid(w, t)
        spins.append(sign * spin_scale * angle)
    data = np.vstack([col["x"], col["y"], col["z"], col["phi"], col["theta"], col["psi"],
                      *spins])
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
        planar = "w_r" in r.state_names
        geometry = builder.AddSystem(QuadrotorGeometry(scene_graph, rotors=2 if planar else 4,
                                                       name=f"quadrotor{i}"))
        source = builder.AddSystem(TrajectorySource(pose_trajectory(r, spin_scale)))
        builder.Connect(source.get_output_port(0), geometry.get_input_port(0))
        builder.Connect(geometry.get_output_port(0),
                        scene_graph.get_source_pose_port(geometry.source_id))
        y = np.zeros_like(r.t) if planar else r.state("y")
        path = np.vstack([r.state("x"), y, r.state("z")])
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
