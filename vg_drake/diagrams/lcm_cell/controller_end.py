"""The controller's end of the link (:mod:`vg_drake.diagrams.lcm_cell`): :class:`CellController` ticks the
controller Diagram on the arm's statuses, on their clock, and publishes its commands; :func:`run_controller`
runs it against a cell at the status's pace, after the start-up checks (:func:`wait_for_status`,
:func:`check_start_posture`), and runs them again when the arm comes back as a new session."""

import logging
import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from drake import lcmt_force_torque, lcmt_iiwa_command, lcmt_iiwa_status
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.controller import ControlTask, check_gains, make_controller
from vg_drake.diagrams.lcm_cell.config import (
    ArmRestartedError,
    CellTask,
    DriverConfig,
    NoStatusError,
    StartPostureError,
    cell_controller_config,
    require_cell_arm,
)
from vg_drake.diagrams.lcm_cell.figures import command_peaks, link_stats, wall_clock_speed
from vg_drake.diagrams.lcm_cell.stops import Stop
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.systems.interactive_hand import SliderHand
from vg_drake.systems.virtual_robot import TOOL_P, TOOL_R, TOOL_V

_LOG = logging.getLogger(__name__)

SILENT_TICK_PERIODS = 1.5  # without a status, the controller ticks after this many status intervals
MAX_PERIODS_PER_STATUS = 4  # one status advances the controller's clock by at most this many periods
STATUS_INTERVALS = 20  # the status interval is the median of the last this many utime differences


class CellController:
    """The controller's end of the link: the controller Diagram (:func:`make_controller`, the one the
    in-process simulation runs) ticked once per control period by its own Simulator, its inputs taken from
    the latest status and F/T messages, its position command published after each tick.

    The controller's clock is the statuses' (their ``utime``, as drake-iiwa-driver's clients keep it): a
    status advances the Diagram by the whole control periods its utime has moved on since the status the
    clock was anchored to, so a driver at 1 kHz under a 5 ms controller gets a new command every fifth
    status (and the one before repeated in answer to the others), one at 100 Hz two periods' motion per
    status: the joint-speed bound holds in the arm's time whatever its rate. A jump of more periods than
    the driver's interval holds (the controller fell behind: catching up would step the arm), or a tick
    without a status, anchors the clock anew; statuses whose
    utime stands still (a driver waiting, its clock stopped) tick it on the wall clock after
    SILENT_TICK_PERIODS status intervals, as silence does, so the watchdog sees them stale.

    :meth:`serve` answers each arriving status (drake-iiwa-driver expects a command in answer to each), or
    ticks after SILENT_TICK_PERIODS status intervals without one (then the watchdog sees the status stand
    still and holds; such a tick publishes nothing: a robot that restarts must not take an old command as
    its first), so the command answers the status it was computed from: its ``utime`` echoes the
    status's.

    A status whose utime went back (a restarted driver or robot), or the first after more than
    ``max_status_age_s`` without one that finds the arm farther than ``start_tolerance_rad`` from the last
    command (it was moved while silent), raises :class:`ArmRestartedError` before anything is published
    for it."""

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
        self.closed = False  # True: the session is over, every message is dropped
        self.ticks = 0
        self.command_t: list[float] = []
        self.command_q: list[np.ndarray] = []
        self.tick_walls: list[float] = []  # the wall clock at each tick [s]
        self._bad_status = False  # the last status had a field that is not finite
        self._num_joints = n
        self._anchor: tuple[int, int] | None = None  # (status utime [us], the tick it maps to)
        self._last_utime: int | None = None
        self._status_seen_t = 0.0  # the controller's time when the last status was taken [s]
        self._utime_steps: deque = deque(maxlen=STATUS_INTERVALS)
        self._interval_s = period_s  # the driver's status interval (status_interval_s) [s]
        self._rate_told = False
        self.last_q = np.asarray(q0, dtype=float).copy()
        self.max_command_from_measured = 0.0  # the largest |command - latest measured posture| [rad]
        self.max_command_from_measured_t = 0.0  # when [s of control time]
        self._advanced_wall = time.perf_counter()  # when the Diagram last advanced (wall clock) [s]
        self.reanchors = 0  # how often the status clock moved on by more periods than one status may advance
        lcm.Subscribe(driver.status_channel, self._on_status)
        lcm.Subscribe(driver.ft_channel, self._on_wrench)

    def _set(self, name: str, value) -> None:
        self._inputs[name].GetMutableData().set_value(np.asarray(value, dtype=float))

    def _on_status(self, data) -> None:
        if self.listening and not self.closed:
            self.status, self.new_status = lcmt_iiwa_status.decode(data), True

    def _on_wrench(self, data) -> None:
        if not self.closed:
            self.wrench = lcmt_force_torque.decode(data)

    def tick(self) -> np.ndarray:
        """Takes the latest messages: advances the Diagram by the periods the status's clock moved on (one
        without a new status) and answers a new status with the position command (the last one again when
        the status did not reach the next period); returns it. Without a new status nothing is published."""
        status, wrench, fresh = self.status, self.wrench, self.new_status
        self.new_status = False
        if status is not None and not self._usable(status):
            status = None  # its time is not set: the status stands still and the watchdog holds
        periods = 1
        if status is not None and fresh:
            self._check_session(status)
            periods = self._periods(status.utime)
        elif not fresh:
            self._anchor = None  # a silent tick runs on the wall clock: the next status anchors anew
        now = time.perf_counter()
        if periods == 0 and now - self._advanced_wall > SILENT_TICK_PERIODS * max(
            self.period, self.status_interval_s()
        ):
            periods, self._anchor = 1, None  # the status clock stands still: a tick on the wall clock
        if status is not None:
            self._set("position_measured", status.joint_position_measured)
            self._set("velocity_estimated", status.joint_velocity_estimated)
            self._set("torque_external", status.joint_torque_external)
            self._set("status_time", [status.utime * 1e-6])
        if wrench is not None:
            self._set_wrench(wrench)
        if periods:
            self._advanced_wall = now
            self.tick_walls.append(now)
            self.ticks += periods
            # The blocks' updates at the previous tick's time run first in this call, on the inputs just set.
            self.simulator.AdvanceTo(self.ticks * self.period)
            self.last_q = np.array(self._command_port.Eval(self.simulator.get_context()))
            self.command_t.append(self.simulator.get_context().get_time())
            self.command_q.append(self.last_q)
        if status is not None and fresh:  # (a silent tick's status is an old measurement)
            distance = float(np.abs(self.last_q - np.asarray(status.joint_position_measured)).max())
            if distance > self.max_command_from_measured:
                self.max_command_from_measured = distance
                self.max_command_from_measured_t = self.ticks * self.period
        if fresh and self.status is not None:  # an answer to a status: a silent tick publishes nothing, so
            self._publish(self.last_q)  # a robot that comes back never hears a command of the old session
        return self.last_q

    def _set_wrench(self, wrench: lcmt_force_torque) -> None:
        reading = np.array([wrench.tx, wrench.ty, wrench.tz, wrench.fx, wrench.fy, wrench.fz])
        if self._slider_hand is not None:  # explicitly enabled: the sliders push the real arm
            tool = self._tool_port.Eval(self.simulator.get_context())
            R_WT = tool[TOOL_R].reshape(3, 3)
            hand = self._slider_hand.wrench(tool[TOOL_P], tool[TOOL_V][3:])
            reading = reading + self._robot.sensor_reading_of(hand, R_WT)
        self._set("wrench", reading)
        self._set("wrench_sequence", [wrench.timestamp * 1e-6])

    def _publish(self, q: np.ndarray) -> None:
        command = lcmt_iiwa_command()
        command.utime = self.status.utime  # (only a status is answered)
        command.num_joints, command.joint_position = len(q), list(q)
        command.num_torques, command.joint_torque = 0, []
        self._lcm.Publish(self.driver.command_channel, command.encode())

    def _periods(self, utime: int) -> int:
        """How many control periods the status clock moved on at ``utime`` [us] (0: not to the next)."""
        previous, self._last_utime = self._last_utime, utime
        if previous is not None and self._anchor is not None:
            self._utime_steps.append(utime - previous)
            steps = [step for step in self._utime_steps if step > 0]
            self._interval_s = float(np.median(steps)) * 1e-6 if steps else self.period
            self._tell_rate()
        if self._anchor is not None:
            anchor_utime, anchor_tick = self._anchor
            target = anchor_tick + math.floor((utime - anchor_utime) / (self.period * 1e6) + 0.5)
            if target - self.ticks <= self._periods_per_status():
                return max(target - self.ticks, 0)
            self.reanchors += 1
            _LOG.log(
                logging.INFO if self.reanchors == 1 else logging.DEBUG,
                "controller: %s utime moved %.1f ms more than its interval (the controller fell behind, or "
                "the driver skipped): the clock is anchored anew, those periods are not made up in one "
                "command (counted in the figures' status_clock_reanchors)",
                self.driver.status_channel,
                (utime - anchor_utime) * 1e-3 - (self.ticks - anchor_tick) * self.period * 1e3,
            )
        if utime == previous:  # anchored anew on a clock that has not moved: no period yet
            self._anchor = (utime, self.ticks)
            return 0
        self._anchor = (utime, self.ticks + 1)
        return 1

    def _periods_per_status(self) -> int:
        """The most periods one status may advance the clock by: the driver's interval in periods, rounded
        up (1 at the control period or faster, 2 for a 10 ms driver under 5 ms), at most
        MAX_PERIODS_PER_STATUS. More means the controller fell behind: catching up in one command would
        step the arm."""
        return min(MAX_PERIODS_PER_STATUS, max(1, math.ceil(self.status_interval_s() / self.period - 0.05)))

    def status_interval_s(self) -> float:
        """The driver's status interval [s]: the median of the last STATUS_INTERVALS utime steps that moved
        on (the control period until there are any), kept up to date as each status arrives."""
        return self._interval_s

    def _tell_rate(self) -> None:
        if self._rate_told or len(self._utime_steps) < STATUS_INTERVALS:
            return
        self._rate_told = True
        interval = self.status_interval_s()
        if abs(interval - self.period) > 0.2 * self.period:
            _LOG.warning(
                "controller: the driver sends a status every %.2f ms, the control period is %.2f ms: the "
                "controller runs on the statuses' clock, %s",
                interval * 1e3,
                self.period * 1e3,
                f"one tick every {self.period / interval:.3g} statuses"
                if interval < self.period
                else f"{interval / self.period:.3g} periods per status",
            )

    def _check_session(self, status: lcmt_iiwa_status) -> None:
        """Raises :class:`ArmRestartedError` if ``status`` starts a new session (the class doc)."""
        channel, t = self.driver.status_channel, self.ticks * self.period
        if self._last_utime is not None and status.utime < self._last_utime:
            raise ArmRestartedError(
                f"{channel} utime went back from {self._last_utime * 1e-6:.3f} s to "
                f"{status.utime * 1e-6:.3f} s: the arm's driver restarted"
            )
        silent_for = t - self._status_seen_t
        if self._last_utime is not None and silent_for > self.driver.max_status_age_s:
            moved = float(np.abs(np.asarray(status.joint_position_measured) - self.last_q).max())
            if moved > self.driver.start_tolerance_rad:
                raise ArmRestartedError(
                    f"{channel} came back after {silent_for:.3f} s without a status with the arm "
                    f"{moved:.3f} rad from the last command (more than driver.start_tolerance_rad "
                    f"{self.driver.start_tolerance_rad} rad): it was moved while silent"
                )
        self._status_seen_t = t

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
        """Answers each status until ``duration_s`` of control time or a stop. Without a status within
        SILENT_TICK_PERIODS (1.5) status intervals (or control periods, the longer) of the last one it ticks
        anyway, so the watchdog sees the status stand still: a late status (jitter below half an interval)
        is waited for, not answered by an extra tick that would run the controller's clock ahead of the
        cell's. A silent cell is then held within 1.5 x max_status_age_s of wall time."""
        last = time.perf_counter()
        while self.ticks * self.period < duration_s - 1e-9 and not stop.requested:
            deadline = last + SILENT_TICK_PERIODS * max(self.period, self.status_interval_s())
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
        return self.diagram.GetSubsystemByName("virtual_robot").arm_holds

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
    received, waiting = [], [True]
    # (pydrake's Subscribe gives no way to unsubscribe: the handler keeps nothing once the wait is over)
    lcm.Subscribe(channel, lambda data: received.append(message_type.decode(data)) if waiting[0] else None)
    deadline = time.monotonic() + driver.start_timeout_s
    while not received and time.monotonic() < deadline and not (stop and stop.requested):
        lcm.HandleSubscriptions(10)
    waiting[0] = False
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
    """What `vg-drake controller` gives back: its commands (their control times, positions and wall-clock
    times), holds and fault episodes, its tick periods, the sessions (the start and, for each restart, the
    control time and the reason) and the largest distance of a command from the measured posture."""

    command_t: np.ndarray
    command_q: np.ndarray
    holds: list
    fault_episodes: int
    tick_periods_ms: np.ndarray
    command_walls: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sessions: list = field(default_factory=list)
    max_command_from_measured_rad: float = 0.0
    max_command_from_measured_at_s: float = 0.0
    status_clock_reanchors: int = 0

    def figures(self) -> dict:
        periods = self.tick_periods_ms
        return {
            "ticks": len(self.command_t),
            "tick_period_ms": link_stats(periods),
            "holds": [list(hold) for hold in self.holds],
            "fault_episodes": self.fault_episodes,
            "sessions": [list(session) for session in self.sessions],
            "max_command_from_measured_rad": self.max_command_from_measured_rad,
            "max_command_from_measured_at_s": self.max_command_from_measured_at_s,
            "status_clock_reanchors": self.status_clock_reanchors,
            "max_joint_speed_wall_clock_rad_s": wall_clock_speed(self.command_walls, self.command_q),
            **command_peaks(self.command_t, self.command_q),
        }


def run_controller(
    cell: CellTask, duration_s: float | None = None, slider_hand: SliderHand | None = None
) -> ControllerRun:
    """The controller against a cell (or ``vg-drake robot-sim``) at the status's pace, until ``duration_s``
    (default the task's) of control time or Ctrl-C. ``slider_hand`` (a :class:`SliderHand`, only when a
    person explicitly enables it): its wrench on the virtual tool is added to every F/T reading, so Meshcat's
    sliders push the real arm.

    When the arm comes back as a new session (:class:`ArmRestartedError`: a restarted driver or robot, an
    arm moved while its statuses were away), the old session publishes nothing more and the start checks
    run again on the new session's statuses: it waits for a status and an F/T reading, and starts anew from
    the measured posture (a new controller, the task from its start, for the time left) if that is within
    ``start_tolerance_rad`` of the task's start; otherwise it ends with :class:`StartPostureError` saying
    why."""
    task, driver = cell.control, cell.driver
    require_cell_arm(task.arm)
    check_gains(task, cell_controller_config(driver, cell.control_period_s, task.q0))  # before connecting
    lcm = DrakeLcm(driver.lcm_url)
    stop = Stop()
    left = duration_s if duration_s is not None else cell.duration_s
    run = ControllerRun(
        np.zeros(0), np.zeros((0, len(task.q0))), [], 0, np.zeros(0), sessions=[(0.0, "start")]
    )
    try:
        while True:
            controller = _start_session(cell, lcm, stop, slider_hand, restarted=len(run.sessions) > 1)
            try:
                controller.serve(left, stop)
                return _add_session(run, controller)
            except ArmRestartedError as restart:
                controller.closed = True  # this session hears nothing more
                _add_session(run, controller)
                left -= controller.ticks * controller.period
                _LOG.warning("controller: a new session: %s; running the start checks again", restart)
                run.sessions.append((float(run.command_t[-1]) if len(run.command_t) else 0.0, str(restart)))
                if left <= 1e-9 or stop.requested:
                    return run
    finally:
        stop.restore()


def _start_session(cell: CellTask, lcm, stop, slider_hand, restarted: bool) -> CellController:
    """The start checks (a status, the start posture, an F/T reading) and a controller at the measured
    posture."""
    task, driver = cell.control, cell.driver
    status = wait_for_status(lcm, driver, stop)
    q_measured = np.asarray(status.joint_position_measured, dtype=float)
    try:
        check_start_posture(q_measured, task.q0, driver.start_tolerance_rad)
    except StartPostureError as error:
        if restarted:
            raise StartPostureError(f"the arm came back as a new session, and {error}") from None
        raise
    first_wrench = wait_for_wrench(lcm, driver, stop)
    controller = CellController(task, driver, lcm, q_measured, cell.control_period_s, slider_hand)
    controller.wrench = first_wrench  # a reading from the first tick on
    _LOG.info("controller: started at the measured posture, %.1f ms period", 1e3 * controller.period)
    return controller


def _add_session(run: ControllerRun, controller: CellController) -> ControllerRun:
    """``run`` with ``controller``'s session appended (its control times after the sessions before)."""
    offset = float(run.command_t[-1]) if len(run.command_t) else 0.0
    if controller.command_t:
        run.command_t = np.concatenate([run.command_t, offset + np.array(controller.command_t)])
        run.command_q = np.vstack([run.command_q, np.array(controller.command_q)])
        run.command_walls = np.concatenate([run.command_walls, controller.tick_walls])
    run.holds += [
        (offset + start, None if end is None else offset + end, cause)
        for start, end, cause in controller.holds()
    ]
    run.fault_episodes += controller.fault_episodes()
    run.status_clock_reanchors += controller.reanchors
    run.tick_periods_ms = np.concatenate([run.tick_periods_ms, np.diff(controller.tick_walls) * 1e3])
    if controller.max_command_from_measured > run.max_command_from_measured_rad:
        run.max_command_from_measured_rad = controller.max_command_from_measured
        run.max_command_from_measured_at_s = offset + controller.max_command_from_measured_t
    return run
