"""The paper's Fig. 1 without guides: a hand wrench acts on the tool of the stiff arm, the F/T sensor
measures it, the admittance virtual robot turns it into motion, and the arm tracks the virtual robot.

.. pydrake_system::

    name: admittance_loop
    output_ports:
    - applied_wrench
    - desired_state
    - X_WV
    - V_WV
    - measured_state
    - X_WT
    - V_WT
    - measured_wrench
    - external_torque

The only path from the arm back to the virtual robot is the measured wrench (Fig. 1).
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.guides.command import GuideCommand
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig


def make_scripted_wrench(times_s, wrenches_W) -> TrajectorySource:
    """A hand wrench F_T_W ``[tau; f]`` [N m; N] interpolated linearly between samples, held after the last.

    ``wrenches_W`` has one row of six numbers per time in ``times_s`` (strictly increasing, >= 2 samples).
    """
    times = np.asarray(times_s, dtype=float)
    samples = np.asarray(wrenches_W, dtype=float)
    if times.ndim != 1 or times.size < 2 or np.any(np.diff(times) <= 0):
        raise ValueError(f"times_s must be at least two increasing times [s], got {times_s!r}")
    if samples.shape != (times.size, 6) or not np.all(np.isfinite(samples)):
        raise ValueError(
            f"wrenches_W must be {times.size} rows of six finite numbers, got shape {samples.shape}"
        )
    source = TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, samples.T))
    source.set_name("scripted_wrench")
    return source


def make_admittance_loop(
    hand,
    *,
    command: GuideCommand | None = None,
    station_config: StationConfig | None = None,
    robot_config: VirtualRobotConfig | None = None,
    hand_output: str = "y0",
    export_hand_inputs: bool = False,
) -> Diagram:
    """Wires ``hand`` (a System whose output ``hand_output`` is F_T_W) into station + virtual robot.

    ``command`` defaults to holding the initial tool pose with the paper's gains. The virtual robot starts
    at the station's ``q0``; its kinematic model is the station's arm. With ``export_hand_inputs`` the
    hand's input ports become the diagram's, named ``hand_<name>`` (a PassThrough hand makes the hand
    wrench a diagram input, as the linearisation of the loop needs).
    """
    station_config = station_config if station_config is not None else StationConfig()
    robot_config = robot_config if robot_config is not None else VirtualRobotConfig()
    if robot_config.arm != station_config.arm:
        raise ValueError(
            f"robot_config.arm {robot_config.arm!r} must equal station_config.arm {station_config.arm!r}"
        )
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_arm_station(station_config))
    q0 = np.asarray(station_config.q0, dtype=float)
    if command is None:
        command = GuideCommand(X_WD=tool_pose(station_config.arm, q0))
    robot = builder.AddNamedSystem(
        "virtual_robot", AdmittanceVirtualRobot(robot_config, q0=q0, command=command)
    )
    builder.AddNamedSystem("hand", hand)
    hand_port: OutputPort = hand.GetOutputPort(hand_output)
    builder.Connect(hand_port, station.GetInputPort("applied_wrench"))
    builder.Connect(station.GetOutputPort("measured_wrench"), robot.GetInputPort("measured_wrench"))
    builder.Connect(robot.GetOutputPort("desired_state"), station.GetInputPort("desired_state"))
    builder.ExportOutput(hand_port, "applied_wrench")
    if export_hand_inputs:
        for i in range(hand.num_input_ports()):
            builder.ExportInput(hand.get_input_port(i), f"hand_{hand.get_input_port(i).get_name()}")
    for name in ("desired_state", "X_WV", "V_WV"):
        builder.ExportOutput(robot.GetOutputPort(name), name)
    for name in ("measured_state", "X_WT", "V_WT", "measured_wrench", "external_torque"):
        builder.ExportOutput(station.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("admittance_loop")
    return diagram
