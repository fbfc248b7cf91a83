"""The paths floor: paths in SE(3) from normalized RBFs (:class:`RbfPath`, Eq. 29-36), the path-velocity
bounds (Eq. 37-42) and the quality of a fit against its samples."""

from vg_drake.paths.quality import fit_deviation
from vg_drake.paths.rbf_path import PathPoint, Projection, RbfPath, tangent_frame_quaternions
from vg_drake.robot.speed_bounds import joint_speed_bound, path_speed_bound, task_speed_bound

__all__ = [
    "PathPoint",
    "Projection",
    "RbfPath",
    "fit_deviation",
    "joint_speed_bound",
    "path_speed_bound",
    "tangent_frame_quaternions",
    "task_speed_bound",
]
