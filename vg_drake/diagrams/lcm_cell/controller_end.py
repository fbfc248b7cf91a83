"""The controller's end of the link (:mod:`vg_drake.diagrams.lcm_cell`): :class:`CellController` ticks the
controller Diagram once per arm status and publishes its commands; :func:`run_controller` runs it against
a cell at the status's pace, after the start-up checks (:func:`wait_for_status`,
:func:`check_start_posture`)."""

import logging
import time
from dataclasses import dataclass

import numpy as np
from drake import lcmt_force_torque, lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.controller import ControlTask, check_gains, make_controller
from vg_drake.diagrams.lcm_cell.config import (
    CellTask,
    DriverConfig,
    NoStatusError,
    StartPostureError,
    cell_controller_config,
    require_cell_arm,
)
from vg_drake.diagrams.lcm_cell.figures import command_peaks, link_stats
from vg_drake.diagrams.lcm_cell.stops import Stop
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.systems.interactive_hand import SliderHand
from vg_drake.systems.virtual_robot import TOOL_P, TOOL_R, TOOL_V

_LOG = logging.getLogger(__name__)

SILENT_TICK_PERIODS = 1.5  # without a status, the controller ticks after this many periods


class CellController:
    """The controller's end of the link: the controller Diagram (:func:`make_controller`, the one the
    in-process simulation runs) ticked once per control period by its own Simulator, its inputs taken from
    the latest status and F/T messages, its position command published after each tick.

    :meth:`serve` ticks once per arriving status (drake-iiwa-driver expects a command in answer to each
    status), or after SILENT_TICK_PERIODS without one (then the watchdog sees the status stand still and
    holds), so the command answers the status it was computed from: its ``utime`` echoes the status's."""

    def __init__(
        self,
        task: ControlTask,
        driver: DriverConfig,
        lcm,
        q0,
        period_s: float,
        slider_hand: SliderHand | None = None,
    ):
        self.driver, self._lcm = driver, lcm
        self._slider_hand = slider_hand
        self.period = period_s
        self.diagram = make_controller(task, cell_controller_config(driver, period_s, q0))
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
        self._bad_status = False  # the last status had a field that is not finite
        self._num_joints = n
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
        if status is not None and not self._usable(status):
            status = None  # its time is not set: the status stands still and the watchdog holds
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
        command.utime = self.status.utime if self.status is not None else 0
        command.num_joints, command.joint_position = len(q), list(q)
        command.num_torques, command.joint_torque = 0, []
        self._lcm.Publish(self.driver.command_channel, command.encode())
        self.command_t.append(self.simulator.get_context().get_time())
        self.command_q.append(q)
        return q

    def _usable(self, status: lcmt_iiwa_status) -> bool:
        """Whether a status can be read: ValueError naming the message and the count if it is for another
        number of joints; False (and a warning, once a run of them) if a field is not finite."""
        n = self._num_joints
        fields = ("joint_position_measured", "joint_velocity_estimated", "joint_torque_external")
        counts = {"num_joints": status.num_joints, **{name: len(getattr(status, name)) for name in fields}}
        wrong = {name: count for name, count in counts.items() if count != n}
        if wrong:
            raise ValueError(
                f"{self.driver.status_channel} (lcmt_iiwa_status) at utime {status.utime} has {wrong} "
                f"where the controller drives {n} joints: is the driver for another arm?"
            )
        bad = [name for name in fields if not np.all(np.isfinite(getattr(status, name)))]
        if bad and not self._bad_status:
            _LOG.warning(
                "controller: %s %s not finite at utime %d: ignored (the arm's status counts as stale, the "
                "watchdog holds)",
                self.driver.status_channel,
                " and ".join(bad),
                status.utime,
            )
        self._bad_status = bool(bad)
        return not bad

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


def wait_for_status(lcm: DrakeLcm, driver: DriverConfig, stop: Stop | None = None) -> lcmt_iiwa_status:
    """The first status on the driver's channel; :class:`NoStatusError` after ``start_timeout_s``."""
    return _first_message(
        lcm,
        driver,
        driver.status_channel,
        lcmt_iiwa_status,
        stop,
        "status",
        "the driver (or vg-drake robot-sim)",
    )


def wait_for_wrench(lcm: DrakeLcm, driver: DriverConfig, stop: Stop | None = None) -> lcmt_force_torque:
    """The first F/T reading on the driver's F/T channel; :class:`NoStatusError` after ``start_timeout_s``
    (without it the controller would read an all-zero reading, less the tool's weight: a push)."""
    return _first_message(
        lcm,
        driver,
        driver.ft_channel,
        lcmt_force_torque,
        stop,
        "F/T reading",
        "the F/T sensor's driver (or vg-drake robot-sim) publishing lcmt_force_torque",
    )


def _first_message(lcm, driver: DriverConfig, channel: str, message_type, stop, what: str, who: str):
    received = []
    subscription = lcm.Subscribe(channel, lambda data: received.append(message_type.decode(data)))
    deadline = time.monotonic() + driver.start_timeout_s
    while not received and time.monotonic() < deadline and not (stop and stop.requested):
        lcm.HandleSubscriptions(10)
    del subscription
    if not received:
        raise NoStatusError(
            f"no {channel} {what} on {driver.lcm_url} within {driver.start_timeout_s} s: is {who} running "
            "with the same LCM URL?"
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
            "tick_period_ms": link_stats(periods),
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
    check_gains(task, cell_controller_config(driver, cell.control_period_s, task.q0))  # before connecting
    lcm = DrakeLcm(driver.lcm_url)
    stop = Stop()
    try:
        status = wait_for_status(lcm, driver, stop)
        q_measured = np.asarray(status.joint_position_measured, dtype=float)
        check_start_posture(q_measured, task.q0, driver.start_tolerance_rad)
        first_wrench = wait_for_wrench(lcm, driver, stop)
        controller = CellController(task, driver, lcm, q_measured, cell.control_period_s, slider_hand)
        controller.wrench = first_wrench  # a reading from the first tick on
        _LOG.info("controller: started at the measured posture, %.1f ms period", 1e3 * controller.period)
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
