"""Meshcat drawing of a task's scene: the arm (MeshcatVisualizer) and the hand force as an arrow at the tool
(:func:`add_arm_visuals`), a path as a tube (:func:`draw_path`), a frame's axes (:func:`draw_frame`), and the
camera framed on a point of the task (:func:`frame_the_task`). A task adds its own objects (Buzz-Wire:
:mod:`vg_drake.tasks.buzzwire.visuals`). :class:`PlayPage` is the page's side for a person: lines of status
and a Finish button.

Everything set here with a time goes into Meshcat's recording, so ``Meshcat.StaticHtml()`` after
``PublishRecording()`` is a self-contained replay.
"""

import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Cylinder, MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.spatial import rotation_with_axis_along

PATH_COLOR = Rgba(0.85, 0.15, 0.65, 1.0)  # magenta: apart from the brass ring and the orange arm
FORCE_COLOR = Rgba(0.1, 0.8, 0.2, 1.0)
FORCE_SCALE_M_PER_N = 0.02
PUBLISH_PERIOD_S = 1.0 / 30.0
AXIS_COLORS = (Rgba(0.9, 0.1, 0.1, 1.0), Rgba(0.1, 0.75, 0.1, 1.0), Rgba(0.15, 0.3, 0.95, 1.0))  # x, y, z
FINISH_BUTTON = "Finish (F)"


class HandForceArrow(LeafSystem):
    """Draws the hand force at the tool as a cylinder along the force, FORCE_SCALE_M_PER_N long per N, as the
    Meshcat object ``name``."""

    def __init__(self, meshcat, name: str):
        super().__init__()
        self._meshcat, self._name = meshcat, name
        self._pose = self.DeclareAbstractInputPort("X_WT", AbstractValue.Make(RigidTransform()))
        self._wrench = self.DeclareVectorInputPort("applied_wrench", 6)
        meshcat.SetObject(name, Cylinder(0.002, 1.0), FORCE_COLOR)
        self.DeclarePeriodicPublishEvent(PUBLISH_PERIOD_S, 0.0, self._publish)

    def _publish(self, context) -> None:
        force = self._wrench.Eval(context)[3:]
        magnitude = float(np.linalg.norm(force))
        t = context.get_time()
        length = max(magnitude * FORCE_SCALE_M_PER_N, 1e-4)
        direction = force / magnitude if magnitude > 1e-9 else np.array([0.0, 0.0, 1.0])
        p_WT = self._pose.Eval(context).translation()
        X = RigidTransform(rotation_with_axis_along(direction, 2), p_WT + 0.5 * length * direction)
        self._meshcat.SetTransform(self._name, X, t)
        self._meshcat.SetProperty(self._name, "scale", [1.0, 1.0, length], t)


def add_arm_visuals(builder, station, hand, meshcat, prefix: str) -> None:
    """Connects the arm's visualizer and the force arrow of ``hand``'s ``applied_wrench`` (Meshcat object
    ``<prefix>/hand_force``)."""
    MeshcatVisualizer.AddToBuilder(
        builder,
        station.GetOutputPort("query_object"),
        meshcat,
        MeshcatVisualizerParams(publish_period=PUBLISH_PERIOD_S),
    )
    arrow = builder.AddNamedSystem("hand_force_arrow", HandForceArrow(meshcat, f"{prefix}/hand_force"))
    builder.Connect(station.GetOutputPort("X_WT"), arrow.GetInputPort("X_WT"))
    builder.Connect(hand.GetOutputPort("applied_wrench"), arrow.GetInputPort("applied_wrench"))


def draw_path(meshcat, path, radius_m: float, name: str, segment_m: float = 0.005, color=PATH_COLOR) -> None:
    """A path as a chain of cylinders along it (Meshcat objects ``<name>/0000``, ...)."""
    s = np.linspace(0.0, path.length, max(2, int(np.ceil(path.length / segment_m)) + 1))
    points = path.positions(s)
    for k, (a, b) in enumerate(itertools.pairwise(points)):
        length = float(np.linalg.norm(b - a))
        segment = f"{name}/{k:04d}"
        meshcat.SetObject(segment, Cylinder(radius_m, length * 1.05), color)
        meshcat.SetTransform(segment, RigidTransform(rotation_with_axis_along(b - a, 2), 0.5 * (a + b)))


# Where the camera looks from, relative to the task's point [m]: in front of and above it, on the arm's
# side, so that the path, the tool and the hand-force arrow fill the view.
CAMERA_OFFSET_M = np.array([0.22, 0.22, 0.24])


def frame_the_task(meshcat, target_W: np.ndarray) -> None:
    """Points Meshcat's camera at ``target_W`` from CAMERA_OFFSET_M, live and in the replay, and hides the
    world triad, which would stand in the view."""
    target = np.array(target_W, dtype=float)  # a fresh array: see docs/design.md (Meshcat is framed)
    meshcat.SetProperty("/Axes", "visible", False)
    meshcat.SetCameraPose(target + CAMERA_OFFSET_M, target)


def draw_frame(meshcat, name: str, X_WF: RigidTransform, length_m: float = 0.05, radius_m: float = 0.0015):
    """A frame's axes as three cylinders from its origin: x red, y green, z blue (Meshcat objects
    ``<name>/x``, ``<name>/y``, ``<name>/z``)."""
    R, p = X_WF.rotation().matrix(), X_WF.translation()
    for axis, (label, color) in enumerate(zip("xyz", AXIS_COLORS, strict=True)):
        direction = R[:, axis]
        X = RigidTransform(rotation_with_axis_along(direction, 2), p + 0.5 * length_m * direction)
        meshcat.SetObject(f"{name}/{label}", Cylinder(radius_m, length_m), color)
        meshcat.SetTransform(f"{name}/{label}", X)


class PlayPage:
    """The Meshcat page's side of a run a person does: a "Finish (F)" button (bound to the key F) and lines
    of status in the control panel (Meshcat has no text objects: each line is a button labelled with it,
    which does nothing when clicked). :meth:`show` replaces the lines when they change."""

    def __init__(self, meshcat):
        self._meshcat, self._lines = meshcat, []
        meshcat.AddButton(FINISH_BUTTON, "KeyF")

    def finish_requested(self) -> bool:
        """Whether the person pressed Finish (or its key F)."""
        return self._meshcat.GetButtonClicks(FINISH_BUTTON) > 0

    def show(self, lines: list[str]) -> None:
        """Shows ``lines`` (in order; a repeated line once) in place of the last ones."""
        unique = list(dict.fromkeys(lines))
        if unique == self._lines:
            return
        for line in self._lines:
            self._meshcat.DeleteButton(line, strict=False)
        for line in unique:
            self._meshcat.AddButton(line)
        self._lines = unique

    @property
    def lines(self) -> list[str]:
        """The lines shown now."""
        return list(self._lines)
