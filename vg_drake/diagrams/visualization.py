"""Meshcat drawing of the Buzz-Wire scene: the arm (MeshcatVisualizer), the wire as a tube, the zone-B
sphere around p_0, the zone-A wall in the wire's plane, and the hand force as an arrow at the ring.

Everything set here with a time goes into Meshcat's recording, so ``Meshcat.StaticHtml()`` after
``PublishRecording()`` is a self-contained replay.
"""

import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.spatial import rotation_with_axis_along

WIRE_COLOR = Rgba(0.85, 0.15, 0.65, 1.0)  # magenta: apart from the brass ring and the orange arm
ZONE_B_COLOR = Rgba(0.2, 0.6, 1.0, 0.25)
WALL_COLOR = Rgba(0.9, 0.2, 0.2, 0.15)
FORCE_COLOR = Rgba(0.1, 0.8, 0.2, 1.0)
FORCE_SCALE_M_PER_N = 0.02
PUBLISH_PERIOD_S = 1.0 / 30.0


class HandForceArrow(LeafSystem):
    """Draws the hand force at the tool as a cylinder along the force, FORCE_SCALE_M_PER_N long per N."""

    def __init__(self, meshcat):
        super().__init__()
        self._meshcat = meshcat
        self._pose = self.DeclareAbstractInputPort("X_WT", AbstractValue.Make(RigidTransform()))
        self._wrench = self.DeclareVectorInputPort("applied_wrench", 6)
        meshcat.SetObject("buzzwire/hand_force", Cylinder(0.002, 1.0), FORCE_COLOR)
        self.DeclarePeriodicPublishEvent(PUBLISH_PERIOD_S, 0.0, self._publish)

    def _publish(self, context) -> None:
        force = self._wrench.Eval(context)[3:]
        magnitude = float(np.linalg.norm(force))
        t = context.get_time()
        length = max(magnitude * FORCE_SCALE_M_PER_N, 1e-4)
        direction = force / magnitude if magnitude > 1e-9 else np.array([0.0, 0.0, 1.0])
        p_WT = self._pose.Eval(context).translation()
        X = RigidTransform(rotation_with_axis_along(direction, 2), p_WT + 0.5 * length * direction)
        self._meshcat.SetTransform("buzzwire/hand_force", X, t)
        self._meshcat.SetProperty("buzzwire/hand_force", "scale", [1.0, 1.0, length], t)


def draw_wire(meshcat, path, radius_m: float, segment_m: float = 0.005) -> None:
    """The wire as a chain of cylinders along the path."""
    s = np.linspace(0.0, path.length, max(2, int(np.ceil(path.length / segment_m)) + 1))
    points = path.positions(s)
    for k, (a, b) in enumerate(itertools.pairwise(points)):
        length = float(np.linalg.norm(b - a))
        name = f"buzzwire/wire/{k:04d}"
        meshcat.SetObject(name, Cylinder(radius_m, length * 1.05), WIRE_COLOR)
        meshcat.SetTransform(name, RigidTransform(rotation_with_axis_along(b - a, 2), 0.5 * (a + b)))


def add_buzzwire_visuals(builder, station, human, setup, meshcat) -> None:
    """Connects the arm's visualizer and the force arrow, and draws the static scene."""
    MeshcatVisualizer.AddToBuilder(
        builder,
        station.GetOutputPort("query_object"),
        meshcat,
        MeshcatVisualizerParams(publish_period=PUBLISH_PERIOD_S),
    )
    arrow = builder.AddNamedSystem("hand_force_arrow", HandForceArrow(meshcat))
    builder.Connect(station.GetOutputPort("X_WT"), arrow.GetInputPort("X_WT"))
    builder.Connect(human.GetOutputPort("applied_wrench"), arrow.GetInputPort("applied_wrench"))
    scenario, policy = setup.scenario, setup.policy
    draw_wire(meshcat, setup.path, scenario.wire.wire_radius_m)
    meshcat.SetObject("buzzwire/zone_B", Sphere(scenario.zones.approach_distance_m), ZONE_B_COLOR)
    meshcat.SetTransform("buzzwire/zone_B", RigidTransform(policy.p_0))
    meshcat.SetObject("buzzwire/zone_A_wall", Box(0.5, 0.5, 0.0005), WALL_COLOR)
    meshcat.SetTransform("buzzwire/zone_A_wall", RigidTransform(policy.wall.R_WR_translation, policy.p_A))
    frame_the_task(meshcat, setup)


# Where the camera looks from, relative to the wire's middle [m]: in front of and above the wire, on the
# arm's side, so that the wire, the ring and the hand-force arrow fill the view.
CAMERA_OFFSET_M = np.array([0.22, 0.22, 0.24])


def frame_the_task(meshcat, setup) -> None:
    """Points Meshcat's camera at the wire's middle from CAMERA_OFFSET_M, live and in the replay, and hides
    the world triad, which would stand in the view."""
    target = np.array(setup.path.point(setup.path.length / 2).X_WP.translation(), dtype=float)
    meshcat.SetProperty("/Axes", "visible", False)
    meshcat.SetCameraPose(target + CAMERA_OFFSET_M, target)
