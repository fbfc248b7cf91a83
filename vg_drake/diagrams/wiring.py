"""Wiring of the framework's Diagrams into a simulation: a hand to the station (:func:`connect_operator`)
and a controller to the station as a cell's driver would (:func:`connect_station`)."""

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, DiscreteTimeDelay

from vg_drake.systems.sensor_faults import SensorFaults


def connect_operator(builder: DiagramBuilder, station, operator) -> None:
    """Wires a hand (:class:`HumanOperator` or :class:`InteractiveHand`) to the station: its wrench acts on
    the tool, it sees the tool's motion."""
    builder.Connect(operator.GetOutputPort("applied_wrench"), station.GetInputPort("applied_wrench"))
    builder.Connect(station.GetOutputPort("tool_motion"), operator.GetInputPort("tool_motion"))


def connect_station(
    builder: DiagramBuilder,
    station,
    controller,
    period: float,
    sensor_faults=None,
    command_delay_s: float = 0.0,
) -> None:
    """Wires a controller (:func:`vg_drake.diagrams.controller.make_controller`) to a simulated station
    (:func:`vg_drake.diagrams.station.make_arm_station`) as a cell's driver would: the measured state, tau_ext
    and the F/T reading in, the desired state out. With ``sensor_faults`` a :class:`SensorFaults` system
    (named "sensor_faults", stepped at the controller's ``period`` [s]) sits between the F/T sensor and the
    controller, whose watchdog reads its sequence number."""
    n = station.GetOutputPort("external_torque").size()
    measured = builder.AddNamedSystem("measured_state_parts", Demultiplexer([n, n]))
    builder.Connect(station.GetOutputPort("measured_state"), measured.get_input_port())
    builder.Connect(measured.get_output_port(0), controller.GetInputPort("position_measured"))
    builder.Connect(measured.get_output_port(1), controller.GetInputPort("velocity_estimated"))
    if sensor_faults:
        faults = builder.AddNamedSystem("sensor_faults", SensorFaults(sensor_faults, time_step=period))
        builder.Connect(station.GetOutputPort("measured_wrench"), faults.GetInputPort("wrench_in"))
        builder.Connect(faults.GetOutputPort("wrench_out"), controller.GetInputPort("wrench"))
        builder.Connect(faults.GetOutputPort("sequence"), controller.GetInputPort("wrench_sequence"))
    else:
        builder.Connect(station.GetOutputPort("measured_wrench"), controller.GetInputPort("wrench"))
    builder.Connect(station.GetOutputPort("external_torque"), controller.GetInputPort("torque_external"))
    desired = controller.GetOutputPort("desired_state")
    step = station.GetSubsystemByName("plant").time_step()
    delay_steps = round(command_delay_s / step)
    if delay_steps > 0:
        delay = builder.AddNamedSystem("command_delay", DiscreteTimeDelay(step, delay_steps, 2 * n))
        builder.Connect(desired, delay.get_input_port())
        desired = delay.get_output_port()
    builder.Connect(desired, station.GetInputPort("desired_state"))
