"""Offline robot models: the one parser helper that adds an arm and its ring tool to a plant.

Every model ships in ``models/`` (installed as the package data ``vg_drake_models``) and is resolved
through ``package://vg_drake/...``; nothing here touches Drake's remote ``drake_models`` package.
"""

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex

ARM_URLS = {
    "lwr4": "package://vg_drake/lwr4/lwr4.urdf",
    "iiwa14": "package://vg_drake/iiwa14/iiwa14.urdf",
}
RING_TOOL_URL = "package://vg_drake/tools/ring_tool.urdf"


def models_dir() -> Path:
    """The folder holding ``package.xml`` and the model files."""
    return Path(str(files("vg_drake_models")))


def make_parser(plant: MultibodyPlant) -> Parser:
    """A Parser that resolves ``package://vg_drake/`` to the shipped models, offline."""
    parser = Parser(plant)
    parser.package_map().Add("vg_drake", str(models_dir()))
    return parser


@dataclass(frozen=True)
class ArmModel:
    """Handles to an arm and its tool inside one plant.

    Frames in monogram notation: ``flange`` is the arm's mounting flange, ``sensor`` the F/T sensor frame S
    (coincident with the flange), ``tool`` the tool frame T at the ring centre.
    """

    name: str
    arm: ModelInstanceIndex
    tool: ModelInstanceIndex
    flange: Frame
    sensor: Frame
    tool_frame: Frame


def check_arm(arm: str) -> None:
    """Raises ValueError naming the known arms unless ``arm`` is one of them."""
    if arm not in ARM_URLS:
        raise ValueError(f"arm must be one of {sorted(ARM_URLS)}, got {arm!r}")


def add_arm_with_tool(
    plant: MultibodyPlant, arm: str = "lwr4", X_WBase: RigidTransform | None = None
) -> ArmModel:
    """Adds the arm named ``arm`` ("lwr4" or "iiwa14") welded to the world, with the ring tool welded to
    its flange. The plant must not be finalized yet."""
    check_arm(arm)
    parser = make_parser(plant)
    (arm_instance,) = parser.AddModels(url=ARM_URLS[arm])
    plant.RenameModelInstance(arm_instance, arm)
    (tool_instance,) = parser.AddModels(url=RING_TOOL_URL)
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName("link_0", arm_instance),
        X_WBase if X_WBase is not None else RigidTransform(),
    )
    flange = plant.GetFrameByName("flange", arm_instance)
    sensor = plant.GetFrameByName("ring_tool", tool_instance)
    plant.WeldFrames(flange, sensor, RigidTransform())
    return ArmModel(
        name=arm,
        arm=arm_instance,
        tool=tool_instance,
        flange=flange,
        sensor=sensor,
        tool_frame=plant.GetFrameByName("tool_center", tool_instance),
    )


def tool_pose(arm: str, q) -> RigidTransform:
    """X_WT of the ring centre with the arm at joint positions ``q`` [rad] (base at the world origin)."""
    return tool_poses(arm, [q])[0]


def tool_poses(arm: str, postures) -> list[RigidTransform]:
    """X_WT at each of ``postures`` (rows of joint positions [rad]), from one plant."""
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, arm)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    poses = []
    for q in postures:
        plant.SetPositions(context, q)
        poses.append(model.tool_frame.CalcPoseInWorld(context))
    return poses
