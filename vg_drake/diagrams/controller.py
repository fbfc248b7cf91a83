"""The Buzz-Wire controller as its own Diagram: what runs on the robot's side, whether the arm is simulated
in-process (:func:`vg_drake.diagrams.buzzwire.make_buzzwire` wires it to the station and the operator) or
real, behind LCM (:mod:`vg_drake.diagrams.lcm_cell`). There is one controller; both use this factory.

Inside: the admittance virtual robot, the guide selector with its zone policy, the path proxy (the paper's
Fig. 1 blocks), the arm watchdog (:class:`vg_drake.systems.cell_watchdog.CellWatchdog`) and, for a raw F/T
reading, the tool-load compensation.

.. pydrake_system::

    name: buzzwire_controller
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
    - blend_weight
    - switch_energy
    - s_dot
    - s_dot_max

Inputs are what a cell gives: the measured joint positions [rad] and velocities [rad/s], the external joint
torques tau_ext [N m], the F/T reading F_S_S ``[tau; f]`` in the sensor frame S (compensated for the tool's
load, or raw with ``ft_compensation="gravity"``), its sequence number or time stamp (``wrench_sequence``:
the virtual robot holds when it stands still for ``max_stale_steps`` steps) and the arm status's time stamp
(``status_time`` [s]: the watchdog holds when it stands still for ``max_status_age_s``). Outputs: the joint
position command q_v, zero feed-forward torque (the virtual robot commands motion only), ``desired_state``
``[q_v; v_v]`` for a station that tracks a state, and what the Buzz-Wire recorder samples.
"""

from dataclasses import dataclass, field

from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer

from vg_drake.buzzwire.zones import Zone
from vg_drake.guides.coupled_loop import CoupledAxis, HandImpedance, check_coupled_stability
from vg_drake.guides.stability import check_sampled_stability
from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.cell_watchdog import CellWatchdog, WatchdogConfig
from vg_drake.systems.ft_sensor import ToolLoadCompensation
from vg_drake.systems.guide_selector import GuideSelector
from vg_drake.systems.path_proxy import PathProxy, PathProxyConfig
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

FT_COMPENSATIONS = ("none", "gravity")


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


def controller_systems(setup, config: ControllerConfig) -> tuple[VirtualRobotConfig, PathProxyConfig]:
    """The virtual robot's and the path proxy's settings for a Buzz-Wire setup at the config's rate."""
    admittance = setup.scenario.admittance
    robot_config = VirtualRobotConfig(
        arm=setup.scenario.arm,
        level="velocity",
        time_step=config.control_period_s,
        force_filter=True,
        joint_speed_limit=[admittance.joint_speed_max_rad_per_s] * 7
        if admittance.enforce_joint_speed
        else [],
        joint_acceleration_limit=[admittance.joint_acceleration_max_rad_per_s2] * 7,
        max_stale_steps=config.max_stale_steps,
        allow_unstable_gains=config.allow_unstable_gains,
    )
    proxy_config = PathProxyConfig(
        arm=setup.scenario.arm,
        damping=admittance.damping,
        linear_speed_max=admittance.path_speed_max_m_per_s,
        joint_speed_limit=[admittance.joint_speed_max_rad_per_s] * 7,
        time_step=config.control_period_s,
    )
    return robot_config, proxy_config


def check_gains(setup, config: ControllerConfig) -> None:
    """Refuses the zone guides the controller could not run stably at ``config``'s period (unless it allows
    unstable gains): first a guide whose sampled admittance is unstable
    (:func:`vg_drake.guides.stability.check_sampled_stability`, UnstableGuideError: what the virtual robot
    checks of a command), then one whose loop with the scenario's operator hand and the arm is
    (:func:`vg_drake.guides.coupled_loop.check_coupled_stability`, UnstableLoopError). With
    ``ft_compensation="gravity"`` the tool's inertia is not removed from the reading: the hand is modelled
    carrying the tool's mass. Needs no diagram, so a cell's controller checks before it connects."""
    if config.allow_unstable_gains:
        return
    templates = setup.policy.templates()
    for template in templates.values():
        check_sampled_stability(template, "velocity", config.control_period_s)
    plant = MultibodyPlant(time_step=0.0)
    tool_mass_kg = add_arm_with_tool(plant, setup.scenario.arm).sensor.body().default_mass()
    operator = setup.scenario.operator
    hand = HandImpedance(
        mass=tool_mass_kg if config.ft_compensation == "gravity" else 0.0,
        damping=operator.hand_damping,
        stiffness=operator.hand_stiffness,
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


def make_buzzwire_controller(setup, config: ControllerConfig | None = None) -> Diagram:
    """The controller Diagram (named "buzzwire_controller"; subsystems "virtual_robot", "guide_selector",
    "path_proxy", "watchdog" and, with ``ft_compensation="gravity"``, "tool_load_compensation") for a
    :class:`vg_drake.diagrams.buzzwire.BuzzWireSetup`. The zone guides are checked first
    (:func:`check_gains`)."""
    config = config if config is not None else ControllerConfig()
    config.validate()
    check_gains(setup, config)  # the selector's guides reach the robot packed: checked here
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, setup.scenario.arm)
    plant.Finalize()
    robot_config, proxy_config = controller_systems(setup, config)
    period = config.control_period_s
    builder = DiagramBuilder()
    q0 = list(config.q0) if len(config.q0) else list(setup.q0)
    initial_command = setup.policy.command(Zone.A, RigidTransform(setup.policy.R_0, setup.p_start), 0.0)
    robot = builder.AddNamedSystem(
        "virtual_robot", AdmittanceVirtualRobot(robot_config, q0=q0, command=initial_command)
    )
    selector = builder.AddNamedSystem("guide_selector", GuideSelector(setup.policy, time_step=period))
    proxy = builder.AddNamedSystem("path_proxy", PathProxy(setup.path, proxy_config))
    n = len(q0)
    watchdog = builder.AddNamedSystem(
        "watchdog", CellWatchdog(plant.GetVelocityUpperLimits(), period, config.watchdog)
    )
    # The blocks exchange one packed vector each way (one evaluation per step; see the systems' docs).
    builder.Connect(robot.GetOutputPort("virtual_tool"), selector.GetInputPort("virtual_tool"))
    builder.Connect(selector.GetOutputPort("guide_command"), robot.GetInputPort("guide_command"))
    builder.Connect(robot.GetOutputPort("virtual_tool"), proxy.GetInputPort("virtual_tool"))
    builder.Connect(selector.GetOutputPort("on_wire"), proxy.GetInputPort("active"))
    if setup.scenario.guides == "proxy":
        builder.Connect(proxy.GetOutputPort("proxy_state"), selector.GetInputPort("proxy_state"))
    builder.Connect(watchdog.GetOutputPort("hold"), robot.GetInputPort("hold"))
    command = builder.AddNamedSystem("command_parts", Demultiplexer([n, n]))
    builder.Connect(robot.GetOutputPort("desired_state"), command.get_input_port())
    builder.Connect(command.get_output_port(0), watchdog.GetInputPort("position_commanded"))

    builder.ExportInput(watchdog.GetInputPort("position_measured"), "position_measured")
    builder.ExportInput(watchdog.GetInputPort("velocity_estimated"), "velocity_estimated")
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
    builder.ExportInput(watchdog.GetInputPort("status_time"), "status_time")

    builder.ExportOutput(command.get_output_port(0), "position_commanded")
    zero = builder.AddNamedSystem("no_feedforward", ConstantVectorSource([0.0] * n))
    builder.ExportOutput(zero.get_output_port(), "torque_feedforward")
    builder.ExportOutput(robot.GetOutputPort("desired_state"), "desired_state")
    builder.ExportOutput(robot.GetOutputPort("virtual_tool"), "virtual_tool")
    builder.ExportOutput(robot.GetOutputPort("J_pinv"), "J_pinv")
    for name in ("zone", "blend_weight", "switch_energy"):
        builder.ExportOutput(selector.GetOutputPort(name), name)
    for name in ("s_dot", "s_dot_max"):
        builder.ExportOutput(proxy.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("buzzwire_controller")
    return diagram
