"""The approach task run: its setup (:func:`approach_setup`: the path, the policy, the operator's route and
the controller's task), the simulation (:func:`run_approach`, the framework's
:func:`~vg_drake.diagrams.simulation.make_task_simulation` with the simulated operator) and its metrics: the
framework's :func:`~vg_drake.diagrams.simulation.task_metrics` and ``max_wall_penetration_m``, the largest
signed distance of the tool past any of the three planes over the run (negative: inside)."""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from vg_drake.diagrams import (
    END_TOLERANCE_M,
    ControlTask,
    make_task_simulation,
    run_task_simulation,
    task_metrics,
)
from vg_drake.human import Leg, Route
from vg_drake.paths import RbfPath
from vg_drake.robot import tool_pose_configuration
from vg_drake.systems import HumanOperator
from vg_drake.tasks.approach.policy import TRACK, ApproachPolicy
from vg_drake.tasks.approach.scenario import ApproachScenario, unit


@dataclass
class ApproachSetup:
    """What a run is built from."""

    scenario: ApproachScenario
    policy: ApproachPolicy
    route: Route
    task: ControlTask


def approach_setup(scenario: ApproachScenario, route: Route | None = None) -> ApproachSetup:
    """The path through the scenario's waypoints, the policy, the operator's route (default: to p_0, then
    along the path) and the controller's task."""
    scenario.validate()
    path = RbfPath.through_waypoints(scenario.path_points_W, scenario.stem_direction_W)
    middle = path.point(path.length / 2).X_WP
    q_opt = tool_pose_configuration(scenario.arm, middle)
    policy = ApproachPolicy(scenario, path, q_opt)
    reach = Leg.line("reach", scenario.start_W, policy.p_0)
    route = route or Route([reach, Leg.along_path("track", 0.0, path.length)], path)
    X_WT0 = RigidTransform(middle.rotation(), np.asarray(scenario.start_W, dtype=float))
    task = ControlTask.starting_at(
        X_WT0,
        arm=scenario.arm,
        path=path,
        policy=policy,
        admittance=scenario.admittance,
        operator=scenario.operator,
        q_nominal=q_opt,
    )
    return ApproachSetup(scenario, policy, route, task)


def run_approach(scenario: ApproachScenario, *, route: Route | None = None, until_complete: bool = False):
    """Simulates the scenario with the simulated operator on ``route``; returns the metrics and the logs."""
    setup = approach_setup(scenario, route)
    hand = HumanOperator(setup.route, scenario.operator, duration_s=scenario.duration_s)
    path = setup.task.path

    def done(logs: dict) -> bool:  # the tool on the path, at its end
        s_tool = path.project(logs["p_T"][-1], logs["s"][-1]).s
        return logs["zone"][-1] == TRACK and s_tool >= path.length - END_TOLERANCE_M

    logs = run_task_simulation(
        make_task_simulation(setup.task, hand, controller_config=scenario.controller_config()),
        scenario.duration_s,
        done=done if until_complete else None,
    )
    metrics = task_metrics(logs, setup.policy, setup.task.path)
    metrics["max_wall_penetration_m"] = float(wall_distances(logs["p_T"], scenario).max())
    return metrics, logs


def wall_distances(p_T: np.ndarray, scenario: ApproachScenario) -> np.ndarray:
    """Per sample and wall, the tool's signed distance past the plane [m] (negative: inside)."""
    return np.column_stack([(p_T - w.point_W) @ unit(w.normal_W, "normal_W") for w in scenario.walls])
