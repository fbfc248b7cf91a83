"""The guided controller as its own Diagram, for any task: what runs on the robot's side, whether the arm is
simulated in-process (a task's diagram wires it to the station and the operator, as
:func:`vg_drake.tasks.buzzwire.diagram.make_buzzwire` does) or real, behind LCM
(:mod:`vg_drake.diagrams.lcm_cell`). There is one controller; both use this factory.

A task gives it a :class:`ControlTask`: the arm, its guide policy (:class:`vg_drake.guides.policy.
GuidePolicy`) and path, the start posture and the admittance settings. Inside: the admittance virtual
robot with its arm watchdog (:class:`vg_drake.guides.arm_watchdog.ArmWatchdog`), the guide selector with
the task's policy, the path proxy (the paper's Fig. 1 blocks) and, for a raw F/T reading, the tool-load
compensation.

.. pydrake_system::

    name: controller
    input_ports:
    - position_measured
    - velocity_estimated
    - torque_external
    - wrench
    - wrench_sequence (optional)
    - status_time (optional)
    output_ports:
    - position_commanded
    - torque_feedforward
    - desired_state
    - virtual_tool
    - J_pinv
    - zone
    - on_path
    - blend_weight
    - switch_energy
    - proxy_s
    - s_dot
    - s_dot_max

Inputs are what a cell gives: the measured joint positions [rad] and velocities [rad/s], the external joint
torques tau_ext [N m], the F/T reading F_S_S ``[tau; f]`` in the sensor frame S (compensated for the tool's
load, or raw with ``ft_compensation="gravity"``), its sequence number or time stamp (``wrench_sequence``:
the virtual robot holds when it stands still for ``max_stale_steps`` steps) and the arm status's time stamp
(``status_time`` [s]: the watchdog holds when it stands still for ``max_status_age_s``). Outputs: the joint
position command q_v, zero feed-forward torque (the virtual robot commands motion only), ``desired_state``
``[q_v; v_v]`` for a station that tracks a state, and what a task's recorder samples.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer

from vg_drake import paper
from vg_drake.guides.arm_watchdog import WatchdogConfig
from vg_drake.guides.coupled_loop import CoupledAxis, HandImpedance, check_coupled_stability
from vg_drake.guides.plausibility import PlausibilityLimits
from vg_drake.guides.policy import GuidePolicy
from vg_drake.guides.stability import check_sampled_stability
from vg_drake.human.config import OperatorConfig
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.ft_sensor import ToolLoadCompensation
from vg_drake.systems.guide_selector import GuideSelector
from vg_drake.systems.path_proxy import PathProxy, PathProxyConfig
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig
from vg_drake.validation import require_positive_numbers

FT_COMPENSATIONS = ("none", "gravity")


@dataclass
class AdmittanceSettings:
    """The virtual robot's dynamics and the speed bounds (paper Sec. 4 and Fig. 9: the paper's values are the
    defaults).

    Attributes:
        damping: D along positions [N s/m] (paper: 20). stiffness: K across the wire [N/m] (paper: 2000).
        filter_cutoff_per_s: D/M of the force filter [1/s] (paper: 400).
        rotational_damping [N m s/rad], rotational_stiffness [N m/rad]: the same for orientations.
        path_speed_max_m_per_s: the path-speed bound of Eq. 37 (paper: 0.25 m/s).
        joint_speed_max_rad_per_s: the joint bound of Eq. 39 (paper: 1 rad/s).
        enforce_joint_speed: also cap the virtual robot's whole joint velocity at the joint bound (the
            default; false is the paper's behaviour: Eq. 41 bounds only the task part, so null-space motion
            can exceed it).
        joint_acceleration_max_rad_per_s2: the bound on the virtual robot's commanded joint acceleration
            (ours, not the paper's: a safety limit; ``.inf`` for none).
        max_frozen_s, max_drift_rate, max_drift_s: the slow-sensor-fault checks of the fail-safe (ours: a
            reading that repeats exactly, holding a force, for longer than ``max_frozen_s`` [s]; a force
            growing faster than ``max_drift_rate`` [N/s] for longer than ``max_drift_s`` [s]; 0 turns a
            check off: :mod:`vg_drake.guides.plausibility`).
    """

    damping: float = paper.DAMPING_N_S_PER_M
    stiffness: float = paper.STIFFNESS_N_PER_M
    filter_cutoff_per_s: float = paper.FILTER_CUTOFF_PER_S
    rotational_damping: float = 2.0
    rotational_stiffness: float = 50.0
    path_speed_max_m_per_s: float = paper.PATH_SPEED_MAX_M_PER_S
    joint_speed_max_rad_per_s: float = paper.JOINT_SPEED_MAX_RAD_PER_S
    enforce_joint_speed: bool = True
    joint_acceleration_max_rad_per_s2: float = 30.0
    max_frozen_s: float = PlausibilityLimits.max_frozen_s
    max_drift_rate: float = PlausibilityLimits.max_drift_rate
    max_drift_s: float = PlausibilityLimits.max_drift_s

    def validate(self) -> None:
        require_positive_numbers(
            self,
            "admittance",
            "damping",
            "stiffness",
            "filter_cutoff_per_s",
            "rotational_damping",
            "rotational_stiffness",
            "path_speed_max_m_per_s",
            "joint_speed_max_rad_per_s",
        )
        value = self.joint_acceleration_max_rad_per_s2
        if not value > 0:  # (+inf allowed: no bound)
            raise ValueError(f"admittance.joint_acceleration_max_rad_per_s2 must be positive, got {value!r}")
        PlausibilityLimits(self.max_frozen_s, self.max_drift_rate, self.max_drift_s).validate("admittance.")


@dataclass
class ControlTask:
    """What the controller needs of a task.

    Attributes:
        arm: "lwr4" or "iiwa14".
        path: the path the proxy runs on.
        policy: the guide selector's policy.
        q0: the start posture [rad] (the virtual robot's, unless the config gives another).
        X_WT0: the tool's pose at q0 (where the policy's first command is evaluated).
        admittance: the virtual robot's dynamics and speed bounds.
        hand: the operator's hand at the grip (mass 0: the controller adds the tool's where the reading is
            raw), for the coupled-loop check.
    """

    arm: str
    path: RbfPath
    policy: GuidePolicy
    q0: np.ndarray
    X_WT0: RigidTransform
    admittance: AdmittanceSettings
    hand: HandImpedance

    @staticmethod
    def starting_at(
        X_WT0: RigidTransform,
        *,
        arm: str,
        path: RbfPath,
        policy: GuidePolicy,
        admittance: AdmittanceSettings,
        operator: OperatorConfig,
        q_nominal: np.ndarray | None = None,
    ) -> "ControlTask":
        """The task whose start posture puts the tool at X_WT0 (inverse kinematics nearest ``q_nominal``),
        checked against the hand of ``operator``."""
        q0 = tool_pose_configuration(arm, X_WT0, **({} if q_nominal is None else {"q_nominal": q_nominal}))
        return ControlTask(arm, path, policy, q0, X_WT0, admittance, operator_hand(operator))


def operator_hand(operator: OperatorConfig) -> HandImpedance:
    """The operator's hand at the grip for the coupled-loop check: the person the seed draws, at its stiffest
    (fully co-contracted, :meth:`OperatorConfig.stiffest_hand`), massless (the controller adds the tool's
    mass where the reading is raw)."""
    stiffness, damping = operator.individual().stiffest_hand()
    return HandImpedance(mass=0.0, damping=damping, stiffness=stiffness)


@dataclass
class ControllerConfig:
    """How the controller runs.

    Attributes:
        control_period_s: the period of every block [s] (1 ms in simulation; the arm status's period on a
            cell: 5 ms for drake-iiwa-driver's default, 1 ms where it runs FRI at 1 ms).
        ft_compensation: ``"none"``: the wrench input is already the hand's (the simulated sensor compensates
            the tool's load from the physics); ``"gravity"``: it is raw and the controller removes the
            tool's weight at the measured posture.
        watchdog: the arm watchdog's settings.
        max_stale_steps: the virtual robot holds when ``wrench_sequence`` stood still for more control
            steps than this.
        command_delay_ticks: how many more ticks a command takes to reach the arm (0 in-process; 1 over
            LCM), for the coupled-loop check.
        position_bandwidth_hz, position_damping_ratio: the arm's position loop, for the coupled-loop check.
        allow_unstable_gains: run guides whose sampled admittance or coupled loop is unstable.
        q0: the virtual robot's initial joint positions [rad]; empty for the scenario's start (a cell
            starts from the measured posture, so the first command is where the arm is).
    """

    control_period_s: float = 0.001
    ft_compensation: str = "none"
    watchdog: WatchdogConfig = field(default_factory=WatchdogConfig)
    max_stale_steps: int = 5
    command_delay_ticks: int = 0
    position_bandwidth_hz: float = 40.0
    position_damping_ratio: float = 1.0
    allow_unstable_gains: bool = False
    q0: list[float] = field(default_factory=list)

    def validate(self) -> None:
        if not (self.control_period_s > 0 and self.control_period_s < 1.0):
            raise ValueError(f"control_period_s must be in (0, 1) s, got {self.control_period_s!r}")
        if self.ft_compensation not in FT_COMPENSATIONS:
            raise ValueError(
                f"ft_compensation must be one of {FT_COMPENSATIONS}, got {self.ft_compensation!r}"
            )
        self.watchdog.validate()


def controller_systems(
    task: ControlTask, config: ControllerConfig
) -> tuple[VirtualRobotConfig, PathProxyConfig]:
    """The virtual robot's (with the config's arm watchdog) and the path proxy's settings for a task at the
    config's rate."""
    admittance = task.admittance
    robot_config = VirtualRobotConfig(
        arm=task.arm,
        level="velocity",
        time_step=config.control_period_s,
        force_filter=True,
        joint_speed_limit=[admittance.joint_speed_max_rad_per_s] * 7
        if admittance.enforce_joint_speed
        else [],
        joint_acceleration_limit=[admittance.joint_acceleration_max_rad_per_s2] * 7,
        max_stale_steps=config.max_stale_steps,
        max_frozen_s=admittance.max_frozen_s,
        max_drift_rate=admittance.max_drift_rate,
        max_drift_s=admittance.max_drift_s,
        allow_unstable_gains=config.allow_unstable_gains,
        arm_watchdog=config.watchdog,
    )
    proxy_config = PathProxyConfig(
        arm=task.arm,
        damping=admittance.damping,
        path_speed_max_m_per_s=admittance.path_speed_max_m_per_s,
        joint_speed_limit=[admittance.joint_speed_max_rad_per_s] * 7,
        time_step=config.control_period_s,
    )
    return robot_config, proxy_config


def check_gains(task: ControlTask, config: ControllerConfig) -> None:
    """Refuses the policy's zone guides (its ``templates()``) the controller could not run stably at
    ``config``'s period (unless it allows unstable gains): first a guide whose sampled admittance is unstable
    (:func:`vg_drake.guides.stability.check_sampled_stability`, UnstableGuideError: what the virtual robot
    checks of a command), then one whose loop with the task's operator hand and the arm is
    (:func:`vg_drake.guides.coupled_loop.check_coupled_stability`, UnstableLoopError). With
    ``ft_compensation="gravity"`` the tool's inertia is not removed from the reading: the hand is modelled
    carrying the tool's mass. Needs no diagram, so a cell's controller checks before it connects."""
    if config.allow_unstable_gains:
        return
    templates = task.policy.templates()
    for template in templates.values():
        check_sampled_stability(template, "velocity", config.control_period_s)
    plant = MultibodyPlant(time_step=0.0)
    tool_mass_kg = add_arm_with_tool(plant, task.arm).sensor.body().default_mass()
    hand = HandImpedance(
        mass=task.hand.mass + (tool_mass_kg if config.ft_compensation == "gravity" else 0.0),
        damping=task.hand.damping,
        stiffness=task.hand.stiffness,
    )
    axis = CoupledAxis(
        level="velocity",
        force_filter=True,
        position_bandwidth_hz=config.position_bandwidth_hz,
        position_damping_ratio=config.position_damping_ratio,
        time_step=config.control_period_s,
        command_delay_ticks=config.command_delay_ticks,
    )
    check_coupled_stability(templates, axis, hand)


def make_controller(task: ControlTask, config: ControllerConfig | None = None) -> Diagram:
    """The controller Diagram (named "controller"; subsystems "virtual_robot", "guide_selector",
    "path_proxy" and, with ``ft_compensation="gravity"``, "tool_load_compensation") for a
    task. The policy's guides are checked first (:func:`check_gains`)."""
    config = config if config is not None else ControllerConfig()
    config.validate()
    check_gains(task, config)  # the selector's guides reach the robot packed: checked here
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, task.arm)
    plant.Finalize()
    robot_config, proxy_config = controller_systems(task, config)
    period = config.control_period_s
    builder = DiagramBuilder()
    q0 = list(config.q0) if len(config.q0) else list(task.q0)
    policy = task.policy
    initial_command = policy.command(policy.initial_zone, task.X_WT0, 0.0)
    robot = builder.AddNamedSystem(
        "virtual_robot", AdmittanceVirtualRobot(robot_config, q0=q0, command=initial_command)
    )
    n = len(q0)
    selector = builder.AddNamedSystem("guide_selector", GuideSelector(policy, num_joints=n, time_step=period))
    proxy = builder.AddNamedSystem("path_proxy", PathProxy(task.path, proxy_config))
    # The blocks exchange one packed vector each way (one evaluation per step; see the systems' docs).
    builder.Connect(robot.GetOutputPort("virtual_tool"), selector.GetInputPort("virtual_tool"))
    builder.Connect(selector.GetOutputPort("guide_command"), robot.GetInputPort("guide_command"))
    builder.Connect(robot.GetOutputPort("virtual_tool"), proxy.GetInputPort("virtual_tool"))
    builder.Connect(selector.GetOutputPort("on_path"), proxy.GetInputPort("active"))
    # (read only in the zones where the policy says it reads the proxy)
    builder.Connect(proxy.GetOutputPort("proxy_state"), selector.GetInputPort("proxy_state"))
    command = builder.AddNamedSystem("command_parts", Demultiplexer([n, n]))
    builder.Connect(robot.GetOutputPort("desired_state"), command.get_input_port())

    builder.ExportInput(robot.GetInputPort("position_measured"), "position_measured")
    builder.ExportInput(robot.GetInputPort("velocity_estimated"), "velocity_estimated")
    builder.ExportInput(robot.GetInputPort("external_torque"), "torque_external")
    if config.ft_compensation == "gravity":
        compensation = builder.AddNamedSystem(
            "tool_load_compensation", ToolLoadCompensation(plant, model.sensor)
        )
        builder.ConnectInput("position_measured", compensation.GetInputPort("position_measured"))
        builder.ExportInput(compensation.GetInputPort("raw_wrench"), "wrench")
        builder.Connect(compensation.GetOutputPort("wrench"), robot.GetInputPort("measured_wrench"))
    else:
        builder.ExportInput(robot.GetInputPort("measured_wrench"), "wrench")
    builder.ExportInput(robot.GetInputPort("wrench_sequence"), "wrench_sequence")
    builder.ExportInput(robot.GetInputPort("status_time"), "status_time")

    builder.ExportOutput(command.get_output_port(0), "position_commanded")
    zero = builder.AddNamedSystem("no_feedforward", ConstantVectorSource([0.0] * n))
    builder.ExportOutput(zero.get_output_port(), "torque_feedforward")
    builder.ExportOutput(robot.GetOutputPort("desired_state"), "desired_state")
    builder.ExportOutput(robot.GetOutputPort("virtual_tool"), "virtual_tool")
    builder.ExportOutput(robot.GetOutputPort("J_pinv"), "J_pinv")
    for name in ("zone", "on_path", "blend_weight", "switch_energy"):
        builder.ExportOutput(selector.GetOutputPort(name), name)
    builder.ExportOutput(proxy.GetOutputPort("s"), "proxy_s")
    for name in ("s_dot", "s_dot_max"):
        builder.ExportOutput(proxy.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("controller")
    return diagram
