"""A task's controller on an iiwa cell over LCM, and a simulated cell behind the same protocol.

The protocol is drake-iiwa-driver's: the arm publishes ``lcmt_iiwa_status`` on ``IIWA_STATUS`` at its status
period (5 ms by default) and takes ``lcmt_iiwa_command`` (joint positions) on ``IIWA_COMMAND``; an F/T
sensor's driver publishes ``lcmt_force_torque`` (raw, in the sensor frame S) on ``FT_SENSOR``. Channel
names, rates and the URL are a :class:`DriverConfig` (a scenario's ``driver`` section). A task gives the
cell a :class:`CellTask`: its controller's :class:`~vg_drake.diagrams.controller.ControlTask`, the driver's
settings, the run's length and its simulated operator (Buzz-Wire: :func:`vg_drake.tasks.buzzwire.cell.
buzzwire_cell`).

- :class:`CellController` runs the controller (:func:`vg_drake.diagrams.controller.make_controller`, the
  same Diagram the in-process simulation runs) in its own Simulator, one
  tick per arriving status (or per period without one), its inputs from the latest status and F/T
  messages, and publishes the position command after each tick, stamped with the status's utime. It
  removes the tool's weight from the raw reading at the measured posture and holds (its watchdogs) on a
  stale status or F/T reading or an arm that does not follow.
- :func:`add_cell_robot_sim` is the simulated cell: the iiwa14 station (MultibodyPlant) with the simulated
  operator; it publishes the status at the status period and the F/T reading, computed from the simulated
  physics, and tracks the commanded positions (differentiated at the status period, as the driver's
  interpolation does).
- :func:`run_controller` and :func:`run_robot_sim` run either end at real time in its own process;
  :func:`run_cell_in_process` runs both in one process over ``memq://``, the cell's Simulator stepped and
  the controller ticked on each status, as fast as it goes (for tests and comparisons).

Start-up, either order: the simulated cell publishes its status at rest until the first command arrives
and only then starts its clock (and the operator); the controller waits for the first status
(``start_timeout_s``), refuses a measured posture farther than ``start_tolerance_rad`` from the task's
start on any joint (:class:`StartPostureError`), and starts its virtual robot at the measured posture, so
its first command is where the arm is.
"""

import logging
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from drake import lcmt_force_torque, lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.lcm import DrakeLcm
from pydrake.manipulation import (
    IiwaCommandReceiver,
    IiwaControlMode,
    IiwaStatusSender,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
    StateInterpolatorWithDiscreteDerivative,
)

from vg_drake.diagrams.controller import ControllerConfig, ControlTask, check_gains, make_controller
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.diagrams.wiring import connect_operator
from vg_drake.robot.models import tool_poses
from vg_drake.systems.cell_watchdog import WatchdogConfig
from vg_drake.systems.interactive_hand import SliderHand
from vg_drake.systems.lcm_wrench import ForceTorqueSender
from vg_drake.systems.virtual_robot import TOOL_P, TOOL_R, TOOL_V
from vg_drake.validation import require_positive_numbers

_LOG = logging.getLogger(__name__)
CELL_ARM = "iiwa14"
CELL_STATE_LOG = "cell_state"
SILENT_TICK_PERIODS = 1.5  # without a status, the controller ticks after this many periods
RECEIVED_LOG = "position_received"
CELL_LOG_PERIOD_S = 0.01  # the simulated cell logs its measured state and the commands it received this often


DEFAULT_LCM_URL = "udpm://239.255.76.67:7667?ttl=0"


@dataclass
class DriverConfig:
    """The LCM side of a cell (``vg-drake controller`` and ``vg-drake robot-sim``; docs/real_cell.md).

    Attributes:
        lcm_url: the LCM URL both ends use. The default is Drake's, with ttl=0: the traffic stays on this
            host. A lab network needs ttl=1 (it then reaches every host of the subnet).
        status_channel, command_channel: drake-iiwa-driver's channels (lcmt_iiwa_status, lcmt_iiwa_command).
        ft_channel: the F/T sensor's channel (lcmt_force_torque, [N] and [N m] in the sensor frame S, raw:
            the tool's weight is removed by the controller).
        status_period_s: the period of the arm's status [s] (5 ms: drake-iiwa-driver's default; 1 ms where
            FRI runs at 1 ms); the controller runs at it.
        ft_period_s: how often the simulated cell publishes the F/T reading [s].
        max_status_age_s: the controller holds when no new status arrived for this long [s].
        max_wrench_age_s: the controller holds when no new F/T reading arrived for this long [s].
        start_tolerance_rad: the controller starts only when every joint is within this of the scenario's
            start posture [rad].
        start_timeout_s: how long the controller waits for the first status before it gives up [s].
    """

    lcm_url: str = DEFAULT_LCM_URL
    status_channel: str = "IIWA_STATUS"
    command_channel: str = "IIWA_COMMAND"
    ft_channel: str = "FT_SENSOR"
    status_period_s: float = 0.005
    ft_period_s: float = 0.005
    max_status_age_s: float = 0.05
    max_wrench_age_s: float = 0.05
    start_tolerance_rad: float = 0.1
    start_timeout_s: float = 10.0

    def validate(self) -> None:
        require_positive_numbers(
            self,
            "driver",
            "status_period_s",
            "ft_period_s",
            "max_status_age_s",
            "max_wrench_age_s",
            "start_tolerance_rad",
            "start_timeout_s",
        )
        for name in ("status_channel", "command_channel", "ft_channel"):
            if not getattr(self, name):
                raise ValueError(f"driver.{name} must be a channel name, got {getattr(self, name)!r}")
        if not self.lcm_url.startswith(("udpm://", "memq://")):
            raise ValueError(f"driver.lcm_url must be a udpm:// or memq:// URL, got {self.lcm_url!r}")
        if self.max_status_age_s < self.status_period_s:
            raise ValueError(
                f"driver.max_status_age_s must be at least the status period {self.status_period_s!r} s, "
                f"got {self.max_status_age_s!r}"
            )


@dataclass
class CellTask:
    """What a cell needs of a task.

    Attributes:
        control: the controller's task (its start posture ``q0`` is the cell's).
        driver: the LCM side.
        duration_s: how long a run lasts [s] (unless the caller says otherwise).
        make_operator: builds the simulated operator of ``vg-drake robot-sim`` (a hand system with a
            ``tool_motion`` input and an ``applied_wrench`` output).
    """

    control: ControlTask
    driver: DriverConfig
    duration_s: float
    make_operator: Callable[[], LeafSystem]


class StartPostureError(RuntimeError):
    """The measured posture is too far from the scenario's start for the controller to take over."""


class NoStatusError(RuntimeError):
    """No arm status arrived within the driver's start timeout."""


def require_cell_arm(arm: str) -> None:
    if arm != CELL_ARM:
        raise ValueError(
            f"the iiwa LCM protocol drives an {CELL_ARM}: scenario arm must be {CELL_ARM!r}, got {arm!r}"
        )


def cell_controller_config(driver: DriverConfig, q0) -> ControllerConfig:
    """The controller's settings on a cell: at the status period, raw F/T, watchdogs from the driver."""
    return ControllerConfig(
        control_period_s=driver.status_period_s,
        ft_compensation="gravity",
        watchdog=WatchdogConfig(max_status_age_s=driver.max_status_age_s),
        max_stale_steps=max(1, round(driver.max_wrench_age_s / driver.status_period_s)),
        command_delay_ticks=1,
        q0=list(q0),
    )


class CellController:
    """The controller's end of the link: the controller Diagram (:func:`make_controller`, the one the
    in-process simulation runs) ticked once per control period by its own Simulator, its inputs taken from
    the latest status and F/T messages, its position command published after each tick.

    :meth:`serve` ticks once per arriving status (drake-iiwa-driver expects a command in answer to each
    status), or after SILENT_TICK_PERIODS without one (then the watchdog sees the status stand still and
    holds), so the command answers the status it was computed from: its ``utime`` echoes the status's."""

    def __init__(
        self, task: ControlTask, driver: DriverConfig, lcm, q0, slider_hand: SliderHand | None = None
    ):
        self.driver, self._lcm = driver, lcm
        self._slider_hand = slider_hand
        self.period = driver.status_period_s
        self.diagram = make_controller(task, cell_controller_config(driver, q0))
        self.simulator = Simulator(self.diagram)
        context = self.simulator.get_mutable_context()
        n = len(q0)
        self._inputs = {
            name: self.diagram.GetInputPort(name).FixValue(context, np.zeros(size))
            for name, size in (
                ("position_measured", n),
                ("velocity_estimated", n),
                ("torque_external", n),
                ("wrench", 6),
                ("wrench_sequence", 1),
                ("status_time", 1),
            )
        }
        self._set("position_measured", q0)
        self._set("status_time", [np.nan])  # none yet: the watchdog holds
        self._command_port = self.diagram.GetOutputPort("position_commanded")
        self._tool_port = self.diagram.GetOutputPort("virtual_tool")
        self._robot = self.diagram.GetSubsystemByName("virtual_robot")
        self.simulator.Initialize()
        load_compiled_kernels(self.diagram, self.simulator.get_context())
        self.status: lcmt_iiwa_status | None = None
        self.wrench: lcmt_force_torque | None = None
        self.new_status = False
        self.listening = True  # False: statuses are dropped (a test's silent driver)
        self.ticks = 0
        self.command_t: list[float] = []
        self.command_q: list[np.ndarray] = []
        self.tick_walls: list[float] = []  # the wall clock at each tick [s]
        lcm.Subscribe(driver.status_channel, self._on_status)
        lcm.Subscribe(driver.ft_channel, self._on_wrench)

    def _set(self, name: str, value) -> None:
        self._inputs[name].GetMutableData().set_value(np.asarray(value, dtype=float))

    def _on_status(self, data) -> None:
        if self.listening:
            self.status, self.new_status = lcmt_iiwa_status.decode(data), True

    def _on_wrench(self, data) -> None:
        self.wrench = lcmt_force_torque.decode(data)

    def tick(self) -> np.ndarray:
        """One control period on the latest messages; publishes and returns the position command."""
        status, wrench = self.status, self.wrench
        if status is not None:
            self._set("position_measured", status.joint_position_measured)
            self._set("velocity_estimated", status.joint_velocity_estimated)
            self._set("torque_external", status.joint_torque_external)
            self._set("status_time", [status.utime * 1e-6])
        if wrench is not None:
            reading = np.array([wrench.tx, wrench.ty, wrench.tz, wrench.fx, wrench.fy, wrench.fz])
            if self._slider_hand is not None:  # explicitly enabled: the sliders push the real arm
                tool = self._tool_port.Eval(self.simulator.get_context())
                R_WT = tool[TOOL_R].reshape(3, 3)
                hand = self._slider_hand.wrench(tool[TOOL_P], tool[TOOL_V][3:])
                reading = reading + self._robot.sensor_reading_of(hand, R_WT)
            self._set("wrench", reading)
            self._set("wrench_sequence", [wrench.timestamp * 1e-6])
        self.new_status = False
        self.tick_walls.append(time.perf_counter())
        self.ticks += 1
        # The blocks' updates at the previous tick's time run first in this call, on the inputs just set.
        self.simulator.AdvanceTo(self.ticks * self.period)
        q = np.array(self._command_port.Eval(self.simulator.get_context()))
        command = lcmt_iiwa_command()
        command.utime = status.utime if status is not None else 0
        command.num_joints, command.joint_position = len(q), list(q)
        command.num_torques, command.joint_torque = 0, []
        self._lcm.Publish(self.driver.command_channel, command.encode())
        self.command_t.append(self.simulator.get_context().get_time())
        self.command_q.append(q)
        return q

    def serve(self, duration_s: float, stop) -> None:
        """Ticks at the status's pace until ``duration_s`` of ticks or a stop. Without a status within
        SILENT_TICK_PERIODS (1.5) periods of the last tick it ticks anyway, so the watchdog sees the status
        stand still: a late status (jitter below half a period) is waited for, not answered by an extra
        tick that would run the controller's clock ahead of the cell's. A silent cell is then held within
        1.5 x max_status_age_s of wall time."""
        last = time.perf_counter()
        while self.ticks * self.period < duration_s - 1e-9 and not stop.requested:
            deadline = last + SILENT_TICK_PERIODS * self.period
            while not self.new_status and not stop.requested:
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    break
                self._lcm.HandleSubscriptions(max(1, int(remaining * 1e3)))
            while self._lcm.HandleSubscriptions(0) > 0:  # what else has arrived (the F/T of the same instant)
                pass
            last = time.perf_counter()
            self.tick()

    def holds(self) -> list:
        return self.diagram.GetSubsystemByName("watchdog").holds

    def fault_episodes(self) -> int:
        return self.diagram.GetSubsystemByName("virtual_robot").fault_episodes


def _stats(values: np.ndarray) -> dict:
    """Mean, standard deviation, median, 99th percentile and largest of ``values`` (empty: {})."""
    if values.size == 0:
        return {}
    return {
        "mean": float(values.mean()),
        "std": float(values.std()),
        "median": float(np.median(values)),
        "p99": float(np.percentile(values, 99)),
        "max": float(values.max()),
    }


def command_peaks(command_t: np.ndarray, command_q: np.ndarray) -> dict:
    """The largest joint speed [rad/s] and acceleration [rad/s^2] the position commands imply (their first
    and second differences over the command times)."""
    if len(command_t) < 3:
        return {}
    dt = np.diff(command_t)
    speed = np.diff(command_q, axis=0) / dt[:, None]
    acceleration = np.diff(speed, axis=0) / dt[1:, None]
    return {
        "max_joint_speed_rad_s": float(np.abs(speed).max()),
        "max_joint_acceleration_rad_s2": float(np.abs(acceleration).max()),
    }


class LinkMonitor:
    """Watches the link from the simulated cell's side (its own LCM subscriptions, handled whenever the
    diagram's LcmInterfaceSystem handles messages): when each status came back and each command came in
    (wall clock), and which status each command answered (its ``utime`` echoes the status's). The cell sends
    a status at every multiple of the status period (``utime`` the simulation time in us), so both are kept
    by that status's tick (None for a ``utime`` on no tick); the monitor hears its own statuses over the
    link, which (udpm) may drop a copy, so what was sent is that schedule."""

    def __init__(self, lcm, driver: DriverConfig):
        self.status_wall: dict[int, float] = {}  # tick -> when the status came back
        self.commands: list[tuple[float, int | None]] = []  # (when it came in, the tick it answered)
        self._period_s = driver.status_period_s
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
            "command_period_ms": _stats(np.diff(walls) * 1e3),
            "delay_ms": _stats(delays[delays >= 0] * 1e3),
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
        StateInterpolatorWithDiscreteDerivative(n, driver.status_period_s, suppress_initial_transient=True),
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
            publish_period=driver.status_period_s,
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
    return RobotSim(station, interpolator, LinkMonitor(lcm, driver))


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


def run_cell_in_process(
    cell: CellTask,
    duration_s: float,
    lcm_url: str = "memq://",
    *,
    status_stops_at: float | None = None,
    slider_hand: SliderHand | None = None,
) -> CellRun:
    """The simulated cell and the controller in one process over ``lcm_url`` (default memq://, in memory),
    as fast as it goes and deterministic: the cell's diagram steps at its 1 ms, and the controller ticks on
    each status it publishes (:meth:`CellController.serve` without the wall clock). ``status_stops_at``
    [s]: from then on the cell's statuses are dropped (a driver gone silent), the controller ticks once per
    period on the last one. ``slider_hand``: see :func:`run_controller`."""
    lcm, driver, task = DrakeLcm(lcm_url), cell.driver, cell.control
    diagram, simulator, robot = _robot_sim_simulator(cell, lcm)
    simulator.Initialize()
    controller = CellController(task, driver, lcm, task.q0, slider_hand)
    step = robot.station.GetSubsystemByName("plant").time_step()
    steps_per_tick = round(driver.status_period_s / step)
    for k in range(1, round(duration_s / step) + 1):
        simulator.AdvanceTo(k * step)
        lcm.HandleSubscriptions(0)
        silent = status_stops_at is not None and k * step >= status_stops_at
        if silent:
            controller.listening = False
            if k % steps_per_tick == 0:
                controller.tick()
        elif controller.new_status:
            controller.tick()
    return _cell_run(diagram, simulator, controller, robot)


def _robot_sim_simulator(cell: CellTask, lcm) -> tuple[Diagram, Simulator, RobotSim]:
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


def _cell_run(diagram: Diagram, simulator: Simulator, controller: CellController | None, robot) -> CellRun:
    context = simulator.get_context()
    log = diagram.GetSubsystemByName(CELL_STATE_LOG).FindLog(context)
    t, q = log.sample_times().copy(), log.data().T[:, :7].copy()
    received = diagram.GetSubsystemByName(RECEIVED_LOG).FindLog(context).data().T.copy()
    holds, episodes, command_t, command_q = [], 0, np.zeros(0), np.zeros((0, q.shape[1]))
    if controller is not None:
        holds, episodes = controller.holds(), controller.fault_episodes()
        command_t, command_q = np.array(controller.command_t), np.array(controller.command_q)
    return CellRun(t, q, received, command_t, command_q, holds, episodes, robot.monitor.figures())


# -- the two processes --------------------------------------------------------------------------------


class _Stop:
    """SIGINT (Ctrl-C) and SIGTERM end a run cleanly at the next chunk."""

    def __init__(self):
        self.requested = False
        self._previous = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum, frame) -> None:
        self.requested = True

    def restore(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


CHUNK_S = 0.05  # how often a real-time run checks for a stop [s]


def _advance(simulator: Simulator, duration_s: float, stop: _Stop) -> None:
    simulator.set_target_realtime_rate(1.0)
    simulator.ResetStatistics()  # real time is paced from now, not from Initialize()
    t = simulator.get_context().get_time()
    while t < duration_s - 1e-9 and not stop.requested:
        t = min(t + CHUNK_S, duration_s)
        simulator.AdvanceTo(t)


def wait_for_status(lcm: DrakeLcm, driver: DriverConfig, stop: _Stop | None = None) -> lcmt_iiwa_status:
    """The first status on the driver's channel; :class:`NoStatusError` after ``start_timeout_s``."""
    received = []
    subscription = lcm.Subscribe(
        driver.status_channel, lambda data: received.append(lcmt_iiwa_status.decode(data))
    )
    deadline = time.monotonic() + driver.start_timeout_s
    while not received and time.monotonic() < deadline and not (stop and stop.requested):
        lcm.HandleSubscriptions(10)
    del subscription
    if not received:
        raise NoStatusError(
            f"no {driver.status_channel} status on {driver.lcm_url} within {driver.start_timeout_s} s: "
            "is the driver (or vg-drake robot-sim) running with the same LCM URL?"
        )
    return received[-1]


def check_start_posture(q_measured, q_start, tolerance_rad: float) -> None:
    """Raises :class:`StartPostureError` naming every joint farther than ``tolerance_rad`` from the start."""
    error = np.asarray(q_measured, dtype=float) - np.asarray(q_start, dtype=float)
    far = np.flatnonzero(~(np.abs(error) <= tolerance_rad))
    if far.size:
        joints = ", ".join(
            f"joint {i + 1}: {q_measured[i]:+.3f} rad, start {q_start[i]:+.3f} rad" for i in far
        )
        raise StartPostureError(
            f"the arm is not at the task's start posture (tolerance {tolerance_rad} rad per joint): "
            f"{joints}. "
            "Move it there (e.g. with the teach pendant) before starting the controller."
        )


@dataclass
class ControllerRun:
    """What `vg-drake controller` gives back: its commands, holds and fault episodes, and its tick periods."""

    command_t: np.ndarray
    command_q: np.ndarray
    holds: list
    fault_episodes: int
    tick_periods_ms: np.ndarray

    def figures(self) -> dict:
        periods = self.tick_periods_ms
        return {
            "ticks": len(self.command_t),
            "tick_period_ms": _stats(periods),
            "holds": [list(hold) for hold in self.holds],
            "fault_episodes": self.fault_episodes,
            **command_peaks(self.command_t, self.command_q),
        }


def run_controller(
    cell: CellTask, duration_s: float | None = None, slider_hand: SliderHand | None = None
) -> ControllerRun:
    """The controller against a cell (or ``vg-drake robot-sim``) at the status's pace, until ``duration_s``
    (default the task's) of control time or Ctrl-C. ``slider_hand`` (a :class:`SliderHand`, only when a
    person explicitly enables it): its wrench on the virtual tool is added to every F/T reading, so Meshcat's
    sliders push the real arm."""
    task, driver = cell.control, cell.driver
    require_cell_arm(task.arm)
    check_gains(task, cell_controller_config(driver, task.q0))  # refused before anything connects
    lcm = DrakeLcm(driver.lcm_url)
    stop = _Stop()
    try:
        status = wait_for_status(lcm, driver, stop)
        q_measured = np.asarray(status.joint_position_measured, dtype=float)
        check_start_posture(q_measured, task.q0, driver.start_tolerance_rad)
        controller = CellController(task, driver, lcm, q_measured, slider_hand)
        _LOG.info("controller: started at the measured posture, %.1f ms period", 1e3 * driver.status_period_s)
        controller.serve(duration_s if duration_s is not None else cell.duration_s, stop)
        return ControllerRun(
            np.array(controller.command_t),
            np.array(controller.command_q),
            controller.holds(),
            controller.fault_episodes(),
            np.diff(controller.tick_walls) * 1e3,
        )
    finally:
        stop.restore()


def run_robot_sim(cell: CellTask, duration_s: float | None = None) -> CellRun:
    """The simulated cell at real time: publishes its status at rest until the first command arrives, then
    simulates until ``duration_s`` (default the task's) or Ctrl-C."""
    driver = cell.driver
    lcm = DrakeLcm(driver.lcm_url)
    stop = _Stop()
    try:
        diagram, simulator, robot = _robot_sim_simulator(cell, lcm)
        if not _publish_at_rest_until_commanded(lcm, driver, cell.control.q0, stop):
            return _cell_run(diagram, simulator, None, robot)
        simulator.Initialize()  # the first status and F/T reading of the simulation go out now
        robot.monitor.commands.clear()  # the link's figures are the run's, not the wait's
        robot.monitor.status_wall.clear()
        _LOG.info("robot-sim: first command received; simulating at real time")
        _advance(simulator, duration_s if duration_s is not None else cell.duration_s, stop)
        return _cell_run(diagram, simulator, None, robot)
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


def _publish_at_rest_until_commanded(lcm: DrakeLcm, driver: DriverConfig, q0, stop: _Stop) -> bool:
    """Publishes the arm's status at rest at ``q0`` every status period until a command arrives (True) or a
    stop is requested (False)."""
    commanded = []
    subscription = lcm.Subscribe(driver.command_channel, lambda data: commanded.append(True))
    message = status_at_rest(q0)
    start = time.monotonic()
    while not commanded and not stop.requested:
        message.utime = int((time.monotonic() - start) * 1e6)
        lcm.Publish(driver.status_channel, message.encode())
        lcm.HandleSubscriptions(int(driver.status_period_s * 1000))
    del subscription
    return bool(commanded)
