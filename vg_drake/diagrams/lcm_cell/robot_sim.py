"""The simulated cell behind drake-iiwa-driver's protocol (:mod:`vg_drake.diagrams.lcm_cell`):
:func:`add_cell_robot_sim` (the station, the task's simulated operator, the LCM systems and a
:class:`LinkMonitor`), :func:`run_robot_sim` at real time, and what a run of it gives (:class:`CellRun`)."""

import logging
import time
from dataclasses import dataclass

import numpy as np
from drake import lcmt_force_torque, lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.lcm import DrakeLcm
from pydrake.manipulation import (
    IiwaCommandReceiver,
    IiwaControlMode,
    IiwaStatusSender,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    StateInterpolatorWithDiscreteDerivative,
)

from vg_drake.diagrams.lcm_cell.config import CELL_ARM, CellTask, DriverConfig, require_cell_arm
from vg_drake.diagrams.lcm_cell.controller_end import CellController
from vg_drake.diagrams.lcm_cell.figures import command_peaks, link_stats
from vg_drake.diagrams.lcm_cell.stops import Stop, advance
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.diagrams.wiring import connect_operator
from vg_drake.robot.models import add_arm_with_tool, tool_poses
from vg_drake.systems.ft_sensor import ToolLoadCompensation
from vg_drake.systems.lcm_wrench import ForceTorqueSender

_LOG = logging.getLogger(__name__)

CELL_STATE_LOG = "cell_state"


RECEIVED_LOG = "position_received"


CELL_LOG_PERIOD_S = 0.01  # the simulated cell logs its measured state and the commands it received this often


class LinkMonitor:
    """Watches the link from the simulated cell's side (its own LCM subscriptions, handled whenever the
    diagram's LcmInterfaceSystem handles messages): when each status came back and each command came in
    (wall clock), and which status each command answered (its ``utime`` echoes the status's). The cell sends
    a status at every multiple of the status period (``utime`` the simulation time in us), so both are kept
    by that status's tick (None for a ``utime`` on no tick); the monitor hears its own statuses over the
    link, which (udpm) may drop a copy, so what was sent is that schedule."""

    def __init__(self, lcm, driver: DriverConfig, period_s: float):
        self.status_wall: dict[int, float] = {}  # tick -> when the status came back
        self.commands: list[tuple[float, int | None]] = []  # (when it came in, the tick it answered)
        self._period_s = period_s
        lcm.Subscribe(driver.status_channel, self._on_status)
        lcm.Subscribe(driver.command_channel, self._on_command)

    def _tick(self, utime: int) -> int | None:
        """The status period ``utime`` [us] falls on (the cell stamps the simulation time, truncated to the
        microsecond), or None if it falls on none."""
        period_us = self._period_s * 1e6
        tick = round(utime / period_us)
        return tick if abs(utime - tick * period_us) <= 1.0 else None

    def _on_status(self, data) -> None:
        tick = self._tick(lcmt_iiwa_status.decode(data).utime)
        if tick is not None:
            self.status_wall.setdefault(tick, time.perf_counter())

    def _on_command(self, data) -> None:
        self.commands.append((time.perf_counter(), self._tick(lcmt_iiwa_command.decode(data).utime)))

    def figures(self) -> dict:
        """The link's figures, from the first command that answers one of the run's statuses on (not the
        wait's, still in flight). The protocol's counts, independent of timing: the statuses sent (the
        schedule up to the last one heard), the commands received, the distinct statuses a command answered,
        the commands that answered no status sent, and those that answered an older status than the command
        before them. The timing: the largest wall-clock gap between consecutive statuses heard back (the
        cell's own outages: a starved process sends none), the commands that came within a fifth of a period
        of the one before (bunched: the cell may take only the later), the command period's statistics and the
        status-to-command delay [ms] (median, 99th percentile, largest; over the statuses heard back)."""
        heard = self.status_wall
        last = max(heard, default=-1)
        answers = [tick is not None and tick <= last for _, tick in self.commands]
        first = answers.index(True) if any(answers) else len(answers)
        commands, answers = self.commands[first:], answers[first:]
        walls = np.array([wall for wall, _ in commands])
        answered = [tick for (_, tick), answer in zip(commands, answers, strict=True) if answer]
        delays = np.array([wall - heard[tick] for wall, tick in commands if tick in heard])
        heard_walls = [heard[tick] for tick in sorted(heard)]
        return {
            "statuses": last + 1,
            "statuses_heard": len(heard),
            "commands": len(commands),
            "statuses_answered": len(set(answered)),
            "unanswerable_commands": answers.count(False),
            "out_of_order_commands": int(np.sum(np.diff(answered) < 0)),
            "largest_status_gap_ms": float(np.diff(heard_walls).max() * 1e3) if len(heard) > 1 else 0.0,
            "bunched_commands": int(np.sum(np.diff(walls) < 0.2 * self._period_s)),
            "command_period_ms": link_stats(np.diff(walls) * 1e3),
            "delay_ms": link_stats(delays[delays >= 0] * 1e3),
        }


@dataclass
class RobotSim:
    """The simulated cell's parts that a runner needs: the station, the command interpolator, the monitor."""

    station: Diagram
    interpolator: StateInterpolatorWithDiscreteDerivative
    monitor: LinkMonitor


def add_cell_robot_sim(builder: DiagramBuilder, cell: CellTask, lcm) -> RobotSim:
    """The simulated iiwa14 cell behind the LCM protocol, into ``builder``: the station (raw F/T reading),
    the task's simulated operator, the command subscriber and receiver, the status and F/T publishers, and a
    log of the measured state ("cell_state", every CELL_LOG_PERIOD_S)."""
    task, driver = cell.control, cell.driver
    station = builder.AddNamedSystem(
        "station",
        make_arm_station(StationConfig(arm=task.arm, q0=list(task.q0), ft_compensation="none")),
    )
    operator = builder.AddNamedSystem("operator", cell.make_operator())
    connect_operator(builder, station, operator)
    n = len(task.q0)
    measured = builder.AddNamedSystem("measured_state_parts", Demultiplexer([n, n]))
    builder.Connect(station.GetOutputPort("measured_state"), measured.get_input_port())

    command_subscriber = builder.AddNamedSystem(
        "command_subscriber",
        LcmSubscriberSystem.Make(driver.command_channel, lcmt_iiwa_command, lcm, use_cpp_serializer=True),
    )
    command = builder.AddNamedSystem(
        "command_receiver", IiwaCommandReceiver(n, IiwaControlMode.kPositionOnly)
    )
    builder.Connect(command_subscriber.get_output_port(), command.GetInputPort("lcmt_iiwa_command"))
    builder.Connect(measured.get_output_port(0), command.GetInputPort("position_measured"))
    interpolator = builder.AddNamedSystem(
        "command_interpolator",
        StateInterpolatorWithDiscreteDerivative(n, cell.control_period_s, suppress_initial_transient=True),
    )
    builder.Connect(command.GetOutputPort("position"), interpolator.get_input_port())
    builder.Connect(interpolator.get_output_port(), station.GetInputPort("desired_state"))

    status = builder.AddNamedSystem("status_sender", IiwaStatusSender(n))
    zero = builder.AddNamedSystem("no_torque_command", ConstantVectorSource(np.zeros(n)))
    builder.Connect(command.GetOutputPort("position"), status.GetInputPort("position_commanded"))
    builder.Connect(measured.get_output_port(0), status.GetInputPort("position_measured"))
    builder.Connect(measured.get_output_port(1), status.GetInputPort("velocity_estimated"))
    builder.Connect(zero.get_output_port(), status.GetInputPort("torque_commanded"))
    builder.Connect(station.GetOutputPort("external_torque"), status.GetInputPort("torque_external"))
    status_publisher = builder.AddNamedSystem(
        "status_publisher",
        LcmPublisherSystem.Make(
            driver.status_channel,
            lcmt_iiwa_status,
            lcm,
            publish_period=cell.control_period_s,
            use_cpp_serializer=True,
        ),
    )
    builder.Connect(status.get_output_port(), status_publisher.get_input_port())
    ft = builder.AddNamedSystem("ft_sender", ForceTorqueSender())
    builder.Connect(station.GetOutputPort("measured_wrench"), ft.GetInputPort("wrench"))
    ft_publisher = builder.AddNamedSystem(
        "ft_publisher",
        LcmPublisherSystem.Make(driver.ft_channel, lcmt_force_torque, lcm, publish_period=driver.ft_period_s),
    )
    builder.Connect(ft.GetOutputPort("lcmt_force_torque"), ft_publisher.get_input_port())
    LogVectorOutput(station.GetOutputPort("measured_state"), builder, CELL_LOG_PERIOD_S).set_name(
        CELL_STATE_LOG
    )
    LogVectorOutput(command.GetOutputPort("position"), builder, CELL_LOG_PERIOD_S).set_name(RECEIVED_LOG)
    return RobotSim(station, interpolator, LinkMonitor(lcm, driver, cell.control_period_s))


@dataclass
class CellRun:
    """What a cell run gives back: the measured state log (robot side), the commands (controller side), the
    holds, and the figures."""

    t: np.ndarray
    q: np.ndarray
    received_q: np.ndarray
    command_t: np.ndarray
    command_q: np.ndarray
    holds: list
    fault_episodes: int
    link: dict

    def figures(self) -> dict:
        """The run's figures: the link's (:meth:`LinkMonitor.figures`), the largest and RMS joint tracking
        error between the position the cell received and the one it measured [rad], and the holds."""
        figures = dict(self.link)
        if len(self.q):
            error = np.abs(self.received_q - self.q).max(axis=1)
            figures["tracking_error_rad"] = {
                "max": float(error.max()),
                "rms": float(np.sqrt((error**2).mean())),
            }
        figures["holds"] = [list(hold) for hold in self.holds]
        figures["fault_episodes"] = self.fault_episodes
        figures.update(command_peaks(self.command_t, self.command_q))
        return figures

    def tool_positions(self, arm: str = CELL_ARM) -> np.ndarray:
        """p_WT of the ring centre at each logged sample [m] (rows), from the measured joint positions."""
        return np.array([pose.translation() for pose in tool_poses(arm, self.q)]).reshape(-1, 3)

    def save(self, file: str) -> None:
        """The logs as a NumPy archive: t [s], q [rad], received_q [rad], p_T [m]."""
        np.savez(file, t=self.t, q=self.q, received_q=self.received_q, p_T=self.tool_positions())


def robot_sim_simulator(cell: CellTask, lcm) -> tuple[Diagram, Simulator, RobotSim]:
    """The simulated cell (:func:`add_cell_robot_sim`) with its LCM interface, in a Simulator whose command
    interpolator starts at the start posture and whose kernels are loaded (not yet initialized)."""
    require_cell_arm(cell.control.arm)
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
    robot = add_cell_robot_sim(builder, cell, lcm)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    interpolator_context = robot.interpolator.GetMyMutableContextFromRoot(context)
    robot.interpolator.set_initial_position(interpolator_context, cell.control.q0)
    load_compiled_kernels(diagram, simulator.get_context())
    return diagram, simulator, robot


def cell_run(diagram: Diagram, simulator: Simulator, controller: CellController | None, robot) -> CellRun:
    context = simulator.get_context()
    log = diagram.GetSubsystemByName(CELL_STATE_LOG).FindLog(context)
    t, q = log.sample_times().copy(), log.data().T[:, :7].copy()
    received = diagram.GetSubsystemByName(RECEIVED_LOG).FindLog(context).data().T.copy()
    holds, episodes, command_t, command_q = [], 0, np.zeros(0), np.zeros((0, q.shape[1]))
    if controller is not None:
        holds, episodes = controller.holds(), controller.fault_episodes()
        command_t, command_q = np.array(controller.command_t), np.array(controller.command_q)
    return CellRun(t, q, received, command_t, command_q, holds, episodes, robot.monitor.figures())


def run_robot_sim(cell: CellTask, duration_s: float | None = None) -> CellRun:
    """The simulated cell at real time: publishes its status at rest until the first command arrives, then
    simulates until ``duration_s`` (default the task's) or Ctrl-C."""
    driver = cell.driver
    lcm = DrakeLcm(driver.lcm_url)
    stop = Stop()
    try:
        diagram, simulator, robot = robot_sim_simulator(cell, lcm)
        if not _publish_at_rest_until_commanded(lcm, cell, stop):
            return cell_run(diagram, simulator, None, robot)
        simulator.Initialize()  # the first status and F/T reading of the simulation go out now
        robot.monitor.commands.clear()  # the link's figures are the run's, not the wait's
        robot.monitor.status_wall.clear()
        _LOG.info("robot-sim: first command received; simulating at real time")
        advance(simulator, duration_s if duration_s is not None else cell.duration_s, stop)
        return cell_run(diagram, simulator, None, robot)
    finally:
        stop.restore()


def status_at_rest(q) -> lcmt_iiwa_status:
    """An arm status at joint positions ``q`` [rad], at rest (velocities and torques zero), utime 0."""
    n = len(q)
    message = lcmt_iiwa_status()
    message.num_joints = n
    message.joint_position_measured = message.joint_position_commanded = message.joint_position_ipo = list(q)
    zero = [0.0] * n
    message.joint_velocity_estimated = message.joint_torque_measured = zero
    message.joint_torque_commanded = message.joint_torque_external = zero
    return message


def wrench_at_rest(arm: str, q) -> lcmt_force_torque:
    """The raw F/T reading of the arm's tool held still at ``q``: the tool's weight in the sensor frame S
    (what the controller's ToolLoadCompensation removes), timestamp 0."""
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, arm)
    plant.Finalize()
    compensation = ToolLoadCompensation(plant, model.sensor)
    context = compensation.CreateDefaultContext()
    compensation.GetInputPort("position_measured").FixValue(context, np.asarray(q, dtype=float))
    compensation.GetInputPort("raw_wrench").FixValue(context, np.zeros(6))
    load = -compensation.GetOutputPort("wrench").Eval(context)
    message = lcmt_force_torque()
    message.tx, message.ty, message.tz, message.fx, message.fy, message.fz = (float(v) for v in load)
    return message


def _publish_at_rest_until_commanded(lcm: DrakeLcm, cell: CellTask, stop: Stop) -> bool:
    """Publishes the arm's status and the F/T reading at rest at the task's start every control period
    until a command arrives (True) or a stop is requested (False), as a driver and an F/T sensor do. Their
    utime is 0, the time the simulation's first status will have: the cell's clock starts with the
    simulation, and never goes back (a controller takes a utime that goes back for a restarted robot)."""
    driver, q0 = cell.driver, cell.control.q0
    commanded = []
    lcm.Subscribe(driver.command_channel, lambda data: commanded.append(True) if not commanded else None)
    message, reading = status_at_rest(q0), wrench_at_rest(cell.control.arm, q0)
    message.utime = reading.timestamp = 0
    while not commanded and not stop.requested:
        lcm.Publish(driver.status_channel, message.encode())
        lcm.Publish(driver.ft_channel, reading.encode())
        lcm.HandleSubscriptions(int(cell.control_period_s * 1000))
    return bool(commanded)
