"""Linear models of the framework's sub-systems at an operating point, each from :func:`linearize` on the
real system (the same LeafSystems and Diagrams the simulations use), with the hand's power port as input
and output: the wrench F (6, ``[tau; f]``) in and the matching spatial velocity (6, ``[w; v]``) out, so
that ``F . V`` is the power the hand puts in.

- :func:`virtual_robot_model`: the admittance virtual robot at either level, with or without the force
  filter, continuous or sampled, with a fixed :class:`GuideCommand`, about configuration q (at rest);
  F is F_T_W (``wrench_frame="world"``), V is V_WV.
- :func:`path_proxy_model`: the path proxy at path parameter s (at rest); F is the wrench, V is V_WP.
- :func:`zone_models`: the virtual robot with each zone's command of a task's guide policy.
- :func:`closed_loop_model`: the sampled implementation: virtual robot and the stiff position-controlled
  arm (MultibodyPlant, F/T sensor, 1 kHz), from the hand wrench on the tool to the real tool velocity
  V_WT; it includes the sensor's and the position loop's lag.

Each model is taken at a rest point: the state given (q, the station's q0, s) is the start of
:func:`rest_point`'s search, which moves it onto the nearest equilibrium with the hand wrench at zero, to a
residual below ``REST_TOLERANCE``, and :func:`linearize` refuses the point if it is not at rest. The
model's ``x0`` is where it was taken.

The models are small-signal: the virtual robot's joint-acceleration bound, a saturation that does not act
near rest, is left out (``small_signal``), as the speed and joint limits are by the operating point.
"""

from dataclasses import replace

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.primitives import PassThrough

from vg_drake.analysis.linearize import LinearModel, linearize, rest_point
from vg_drake.diagrams.admittance_loop import make_admittance_loop
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides.command import GuideCommand
from vg_drake.guides.policy import GuidePolicy, ProxyState
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.systems.path_proxy import PathProxy, PathProxyConfig
from vg_drake.systems.virtual_robot import ARM_ACCELERATION_LIMITS, AdmittanceVirtualRobot, VirtualRobotConfig

REST_TOLERANCE = 1e-9


def small_signal(config: VirtualRobotConfig) -> VirtualRobotConfig:
    """``config`` without the joint-acceleration bound: the finite differences of :func:`linearize` (steps of
    1e-3 in a sampled state) would make the saturation act where an infinitesimal motion does not."""
    return replace(config, joint_acceleration_limit=[np.inf] * len(ARM_ACCELERATION_LIMITS[config.arm]))


def _at_rest(system, context, inputs: list[str], outputs: list[str]) -> LinearModel:
    """The linearisation at the rest point nearest the context's state (see the module doc)."""
    rest_point(system, context, tolerance=REST_TOLERANCE)
    return linearize(system, context, inputs, outputs, rest_tolerance=REST_TOLERANCE)


def virtual_robot_model(config: VirtualRobotConfig, q: np.ndarray, command: GuideCommand) -> LinearModel:
    """The virtual robot F_T_W -> V_WV at the rest point nearest q (state: q, and v at the acceleration level
    or in discrete time, and F_hat with the force filter; see AdmittanceVirtualRobot)."""
    robot = AdmittanceVirtualRobot(replace(small_signal(config), wrench_frame="world"), q0=q, command=command)
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    robot.GetInputPort("external_torque").FixValue(context, np.zeros(robot.num_joints()))
    return _at_rest(robot, context, ["measured_wrench"], ["V_WV"])


def path_proxy_model(path: RbfPath, config: PathProxyConfig, s: float) -> LinearModel:
    """The path proxy wrench -> V_WP at s, at rest."""
    proxy = PathProxy(path, replace(config, s0=s))
    context = proxy.CreateDefaultContext()
    proxy.GetInputPort("wrench").FixValue(context, np.zeros(6))
    return _at_rest(proxy, context, ["wrench"], ["V_WP"])


def closed_loop_model(
    robot_config: VirtualRobotConfig, station_config: StationConfig, command: GuideCommand | None = None
) -> LinearModel:
    """Hand wrench on the tool -> real tool velocity V_WT through the F/T sensor, the sampled virtual robot
    and the position-controlled arm, about the station's q0 at rest (discrete, period of both)."""
    if robot_config.time_step != station_config.time_step:
        raise ValueError(
            f"robot_config.time_step {robot_config.time_step!r} must equal station_config.time_step "
            f"{station_config.time_step!r} (one discrete loop)"
        )
    loop = make_admittance_loop(
        PassThrough(6),
        command=command,
        station_config=station_config,
        robot_config=small_signal(robot_config),
        hand_output="y",
        export_hand_inputs=True,
    )
    context = loop.CreateDefaultContext()
    loop.GetInputPort("hand_u").FixValue(context, np.zeros(6))
    return _at_rest(loop, context, ["hand_u"], ["V_WT"])


def zone_models(
    policy: GuidePolicy,
    arm: str,
    poses: dict[int, RigidTransform],
    q_nominal: np.ndarray,
    time_step: float = 0.0,
    s: float = 0.0,
    proxy: ProxyState | None = None,
) -> dict[str, LinearModel]:
    """The virtual robot (velocity level with the force filter; continuous or sampled at ``time_step``)
    linearised with each zone's command of a task's ``policy``, at that zone's pose in ``poses`` (reached by
    inverse kinematics from ``q_nominal``), the command evaluated with the path position ``s`` and the proxy
    state ``proxy``; keyed by the policy's zone names."""
    config = VirtualRobotConfig(arm=arm, level="velocity", time_step=time_step, force_filter=True)
    models = {}
    for zone, X_WT in poses.items():
        q = tool_pose_configuration(arm, X_WT, q_nominal=q_nominal)
        models[policy.zone_names[zone]] = virtual_robot_model(config, q, policy.command(zone, X_WT, s, proxy))
    return models
