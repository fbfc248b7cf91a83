"""What a Buzz-Wire run is built from (:func:`buzzwire_setup`): the wire's path, the zone policy, the
operator's route and the start posture, and the controller's task of them."""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from vg_drake.diagrams.controller import ControlTask, operator_hand
from vg_drake.human.route import Route
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.tasks.buzzwire.route import buzzwire_route
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.zones import BuzzWirePolicy


@dataclass
class BuzzWireSetup:
    """What the diagram was built from: the wire path, the policy, the operator's route, the start."""

    scenario: BuzzWireScenario
    path: RbfPath
    policy: BuzzWirePolicy
    route: Route
    q0: np.ndarray
    p_start: np.ndarray

    def control_task(self) -> ControlTask:
        """What the controller needs of this setup."""
        return ControlTask(
            arm=self.scenario.arm,
            path=self.path,
            policy=self.policy,
            q0=self.q0,
            X_WT0=RigidTransform(self.policy.R_0, self.p_start),
            admittance=self.scenario.admittance,
            hand=operator_hand(self.scenario.operator),
        )


def buzzwire_setup(scenario: BuzzWireScenario) -> BuzzWireSetup:
    """The wire, the policy, the operator's route and the start configuration of a scenario."""
    scenario.validate()
    path = scenario.wire.make_path()
    q_opt = tool_pose_configuration(scenario.arm, path.point(path.length / 2).X_WP)
    policy = BuzzWirePolicy(scenario, path, q_opt)
    # The operator starts above p_A (on the arm's side of the wire plane) and nearer the arm's base.
    up, towards_base = scenario.operator.start_offset_m
    robot_side = -policy.wall.R_WR_translation.matrix()[:, 2]
    base = -np.array([policy.p_A[0], policy.p_A[1], 0.0]) / np.linalg.norm(policy.p_A[:2])
    p_start = policy.p_A + up * robot_side + towards_base * base
    q0 = tool_pose_configuration(scenario.arm, RigidTransform(policy.R_0, p_start), q_nominal=q_opt)
    return BuzzWireSetup(
        scenario,
        path,
        policy,
        buzzwire_route(path, p_start, policy.p_A, 2.0 * scenario.wire.clearance_m()),
        q0,
        p_start,
    )
