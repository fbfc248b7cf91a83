"""The controller's watchdog on the arm: the virtual robot holds when the arm's status stops arriving or the
arm does not do what it is told (the virtual robot's own safety: :class:`ArmWatchdog` is part of
:class:`vg_drake.systems.virtual_robot.AdmittanceVirtualRobot`, given ``VirtualRobotConfig.arm_watchdog``).

At every control step it checks, in this order:

- the status is fresh: ``status_time`` (the driver's time stamp of the last status, [s]; optional) changed
  within the last ``max_status_age_s`` of the controller's own clock;
- the arm follows: ``|q_commanded - q_measured|`` at most ``max_tracking_error_rad`` per joint, and
  ``|v_measured|`` at most ``speed_margin`` times the joint speed limits.

The first that fails gives the hold code (``ARM_STATUS_STALE`` or ``ARM_NOT_FOLLOWING`` of
:data:`vg_drake.guides.unified_law.LAW_FAULTS`; 0 when all pass). The virtual robot keeps the verdict in
its state and holds for it at the next step (one control period late, as a watchdog system's state output
would reach it). Before the first status (``status_time`` NaN) the status counts as stale. Every hold is
logged when it begins (warning, with time and cause) and ends (info) and kept in :attr:`ArmWatchdog.holds`
(a simulation's, not a warm-up's: :mod:`vg_drake.warming`).
"""

import logging
import math
from dataclasses import dataclass

import numpy as np

from vg_drake.guides.unified_law import ARM_NOT_FOLLOWING, ARM_STATUS_STALE, LAW_FAULTS, LAW_OK
from vg_drake.jit import kernel, read_only
from vg_drake.validation import require_positive
from vg_drake.warming import is_warming_up

_LOG = logging.getLogger(__name__)


@dataclass
class WatchdogConfig:
    """Settings of :class:`ArmWatchdog`.

    Attributes:
        max_status_age_s: the longest time without a new status before the robot holds [s] (default: ten
            periods of the iiwa driver's 5 ms status).
        max_tracking_error_rad: the largest commanded-minus-measured joint position [rad] before the robot
            holds (the stiff arm tracks within milliradians; a blocked or stopped arm does not).
        speed_margin: the measured joint speed may exceed the limits by this factor [-] before the robot
            holds.
    """

    max_status_age_s: float = 0.05
    max_tracking_error_rad: float = 0.2
    speed_margin: float = 1.25

    def validate(self) -> None:
        require_positive(self, "max_status_age_s", "max_tracking_error_rad", "speed_margin")


@kernel
def arm_follows(q_commanded, q_measured, v_measured, max_error, speed_bound) -> bool:
    """Whether ``|q_commanded - q_measured| <= max_error`` [rad] and ``|v_measured| <= speed_bound``
    [rad/s] on every joint (a NaN on either side fails)."""
    for i in range(q_measured.shape[0]):
        if not (abs(q_commanded[i] - q_measured[i]) <= max_error and abs(v_measured[i]) <= speed_bound[i]):
            return False
    return True


class ArmWatchdog:
    """The checks of the module doc for an arm with ``speed_limit`` [rad/s], and the log of its holds."""

    def __init__(self, speed_limit, config: WatchdogConfig):
        config.validate()
        self._config = config
        speed = np.asarray(speed_limit, dtype=float)
        n = len(speed)
        self._speed_bound = config.speed_margin * speed
        self.holds: list[tuple[float, float | None, str]] = []
        self._logged = LAW_OK
        # Loads the kernel now: before the first status the verdict does not reach it, and a cell's first
        # status must not wait for numba's cache. (Typed as the virtual robot calls it: its command q_v is
        # a view of its discrete state, read-only; the measurements are ports' values.)
        arm_follows(read_only(np.zeros(n)), np.zeros(n), np.zeros(n), 1.0, self._speed_bound)

    @staticmethod
    def initial_state() -> list[float]:
        """The state a controller keeps for it: [the hold code, the last status time seen, its own time when
        that changed]: no hold, no status seen yet."""
        return [float(LAW_OK), math.nan, -math.inf]

    def verdict(self, t: float, state, status_time, q_commanded, q_measured, v_measured) -> list[float]:
        """The next state (:meth:`initial_state`'s layout, its code the hold code) at time ``t`` [s] from
        ``state``, the status's time stamp ``status_time`` (None where none is wired) and the arm's
        commanded and measured joint positions [rad] and measured velocities [rad/s]."""
        _, last_status, changed_t = state
        if status_time is not None:
            if math.isnan(status_time):  # none received yet
                return [float(ARM_STATUS_STALE), last_status, changed_t]
            if status_time != last_status:
                last_status, changed_t = status_time, t
            if t - changed_t > self._config.max_status_age_s:
                return [float(ARM_STATUS_STALE), last_status, changed_t]
        config = self._config
        follows = arm_follows(
            q_commanded, q_measured, v_measured, config.max_tracking_error_rad, self._speed_bound
        )
        return [float(LAW_OK if follows else ARM_NOT_FOLLOWING), last_status, changed_t]

    def log(self, t: float, code: int) -> None:
        """Logs and keeps a hold that begins or ends at ``t`` with the verdict ``code`` (none while warming
        up)."""
        if code == self._logged or is_warming_up():
            return
        if self._logged != LAW_OK:
            start, _, cause = self.holds[-1]
            self.holds[-1] = (start, t, cause)
            _LOG.info("the arm watchdog at t=%.3f s: hold ended (%s, %.3f s)", t, cause, t - start)
        if code != LAW_OK:
            self.holds.append((t, None, LAW_FAULTS[code]))
            _LOG.warning("the arm watchdog at t=%.3f s: holding the arm: %s", t, LAW_FAULTS[code])
        self._logged = code
