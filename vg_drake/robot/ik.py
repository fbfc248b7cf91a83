"""Joint configurations for tool poses, by Drake's InverseKinematics (used to set up scenarios)."""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from vg_drake.robot.models import add_arm_with_tool

# A relaxed posture of the 7-DOF arms holding the ring on a downward stem in front of the base.
RELAXED_Q = np.array([0.0, 0.8, 0.0, -1.2, 0.0, 1.0, 0.0])


def tool_pose_configuration(
    arm: str,
    X_WT: RigidTransform,
    q_nominal: np.ndarray = RELAXED_Q,
    position_tolerance_m: float = 1e-5,
    angle_tolerance_rad: float = 1e-4,
) -> np.ndarray:
    """Joint positions [rad] that put the tool frame at X_WT, nearest (least squares) to ``q_nominal``.

    Raises ValueError naming the pose if the solver finds none within the joint limits.
    """
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, arm)
    plant.Finalize()
    ik = InverseKinematics(plant)
    p = X_WT.translation()
    ik.AddPositionConstraint(
        model.tool_frame, np.zeros(3), plant.world_frame(), p - position_tolerance_m, p + position_tolerance_m
    )
    ik.AddOrientationConstraint(
        plant.world_frame(),
        X_WT.rotation(),
        model.tool_frame,
        X_WT.rotation().inverse().multiply(X_WT.rotation()),
        angle_tolerance_rad,
    )
    program = ik.get_mutable_prog()
    program.AddQuadraticErrorCost(np.eye(plant.num_positions()), q_nominal, ik.q())
    program.SetInitialGuess(ik.q(), q_nominal)
    result = Solve(program)
    if not result.is_success():
        raise ValueError(f"no joint configuration of {arm!r} reaches X_WT = {X_WT.GetAsMatrix34()!r}")
    return result.GetSolution(ik.q())
