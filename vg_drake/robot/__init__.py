"""The robot floor: offline arm models, kinematics (damped inverse, joint limits), SE(3) helpers, tool-pose
inverse kinematics and the tool's load on the F/T sensor."""

from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.robot.kinematics import DampedInverse, JointLimits, damped_inverse
from vg_drake.robot.models import (
    ARM_URLS,
    ArmModel,
    add_arm_with_tool,
    check_arm,
    make_parser,
    models_dir,
    tool_pose,
)
from vg_drake.robot.spatial import pose_error, rotation_error, rotation_matrix_log, rotation_with_axis_along
from vg_drake.robot.tool_load import ToolInertia, tool_load_wrench_S

__all__ = [
    "ARM_URLS",
    "ArmModel",
    "DampedInverse",
    "JointLimits",
    "ToolInertia",
    "add_arm_with_tool",
    "check_arm",
    "damped_inverse",
    "make_parser",
    "models_dir",
    "pose_error",
    "rotation_error",
    "rotation_matrix_log",
    "rotation_with_axis_along",
    "tool_load_wrench_S",
    "tool_pose",
    "tool_pose_configuration",
]
