"""What a cell is made of (:mod:`vg_drake.diagrams.lcm_cell`): the LCM side's settings
(:class:`DriverConfig`, a scenario's ``driver`` section), a task's view of a cell (:class:`CellTask`), the
start-up errors and the controller's settings on a cell."""

from collections.abc import Callable
from dataclasses import dataclass

from pydrake.systems.framework import LeafSystem

from vg_drake.diagrams.controller import ControllerConfig, ControlTask
from vg_drake.guides.arm_watchdog import WatchdogConfig
from vg_drake.validation import require_positive_numbers

CELL_ARM = "iiwa14"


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
    ft_period_s: float = 0.005
    max_status_age_s: float = 0.05
    max_wrench_age_s: float = 0.05
    start_tolerance_rad: float = 0.1
    start_timeout_s: float = 10.0

    def validate(self) -> None:
        require_positive_numbers(
            self,
            "driver",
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

    def check_period(self, control_period_s: float) -> None:
        """Raises ValueError if the status ages allowed are shorter than the control (status) period."""
        for name in ("max_status_age_s", "max_wrench_age_s"):
            if getattr(self, name) < control_period_s:
                raise ValueError(
                    f"driver.{name} must be at least the control period {control_period_s!r} s, "
                    f"got {getattr(self, name)!r}"
                )


@dataclass
class CellTask:
    """What a cell needs of a task.

    Attributes:
        control: the controller's task (its start posture ``q0`` is the cell's).
        driver: the LCM side.
        control_period_s: the scenario's control period [s]: the arm's status period, which the controller
            runs at and ``vg-drake robot-sim`` publishes at (5 ms: drake-iiwa-driver's default; 1 ms where
            FRI runs at 1 ms).
        duration_s: how long a run lasts [s] (unless the caller says otherwise).
        make_operator: builds the simulated operator of ``vg-drake robot-sim`` (a hand system with a
            ``tool_motion`` input and an ``applied_wrench`` output).
    """

    control: ControlTask
    driver: DriverConfig
    control_period_s: float
    duration_s: float
    make_operator: Callable[[], LeafSystem]

    def __post_init__(self) -> None:
        self.driver.check_period(self.control_period_s)


class StartPostureError(RuntimeError):
    """The measured posture is too far from the scenario's start for the controller to take over."""


class ArmRestartedError(RuntimeError):
    """The arm's statuses say it is a new session: their utime went back (the driver, or the robot,
    restarted), or they stopped and came back with the arm moved from the last command. The controller
    publishes nothing more of the old session; :func:`~vg_drake.diagrams.lcm_cell.run_controller` runs its
    start checks again."""


class NoStatusError(RuntimeError):
    """No arm status (or no F/T reading) arrived within the driver's start timeout."""


def require_cell_arm(arm: str) -> None:
    if arm != CELL_ARM:
        raise ValueError(
            f"the iiwa LCM protocol drives an {CELL_ARM}: scenario arm must be {CELL_ARM!r}, got {arm!r}"
        )


def cell_controller_config(driver: DriverConfig, control_period_s: float, q0) -> ControllerConfig:
    """The controller's settings on a cell: at the control (status) period, raw F/T, watchdogs from the
    driver."""
    return ControllerConfig(
        control_period_s=control_period_s,
        ft_compensation="gravity",
        watchdog=WatchdogConfig(max_status_age_s=driver.max_status_age_s),
        max_stale_steps=max(1, round(driver.max_wrench_age_s / control_period_s)),
        command_delay_ticks=1,
        q0=list(q0),
    )
