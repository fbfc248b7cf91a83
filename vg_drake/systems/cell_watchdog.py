"""The controller's watchdog on the arm: holds the virtual robot when the arm's status stops arriving or the
arm does not do what it is told.

At every control step it checks, in this order:

- the status is fresh: ``status_time`` (the driver's time stamp of the last status, [s]; optional) changed
  within the last ``max_status_age_s`` of this system's own clock;
- the arm follows: ``|q_commanded - q_measured|`` at most ``max_tracking_error_rad`` per joint, and
  ``|v_measured|`` at most ``speed_margin`` times the joint speed limits.

The first that fails gives the hold code (``ARM_STATUS_STALE`` or ``ARM_NOT_FOLLOWING`` of
:data:`vg_drake.guides.unified_law.LAW_FAULTS`; 0 when all pass) on ``hold``, a state output for the virtual
robot's ``hold`` input (it reads the verdict of the step before, one control period late). Before the first
status (``status_time`` NaN) the status counts as stale. Every hold is logged when it begins (warning, with
time and cause) and ends (info) and kept in :attr:`holds` (a simulation's, not a warm-up's:
:mod:`vg_drake.warming`).

.. pydrake_system::

    name: CellWatchdog
    input_ports:
    - position_measured
    - velocity_estimated
    - position_commanded
    - status_time (optional)
    output_ports:
    - hold
"""

import logging
import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from vg_drake.guides.unified_law import ARM_NOT_FOLLOWING, ARM_STATUS_STALE, LAW_FAULTS, LAW_OK
from vg_drake.jit import kernel
from vg_drake.validation import require_positive
from vg_drake.warming import is_warming_up

_LOG = logging.getLogger(__name__)


@dataclass
class WatchdogConfig:
    """Settings of :class:`CellWatchdog`.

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


class CellWatchdog(LeafSystem):
    """The watchdog of the module doc, at period ``time_step`` for an arm with ``speed_limit`` [rad/s]."""

    def __init__(self, speed_limit, time_step: float, config: WatchdogConfig | None = None):
        super().__init__()
        self._config = config = config if config is not None else WatchdogConfig()
        config.validate()
        speed = np.asarray(speed_limit, dtype=float)
        n = len(speed)
        self._speed_bound = config.speed_margin * speed
        if not (math.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step must be positive, got {time_step!r}")
        self._q = self.DeclareVectorInputPort("position_measured", n)
        self._v = self.DeclareVectorInputPort("velocity_estimated", n)
        self._q_commanded = self.DeclareVectorInputPort("position_commanded", n)
        self._status_time = self.DeclareVectorInputPort("status_time", 1)
        self._code = self.DeclareDiscreteState([float(LAW_OK)])
        # [the last status time seen, this clock's time when it changed]: none seen yet
        self._status = self.DeclareDiscreteState([math.nan, -math.inf])
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("hold", self._code)
        self.holds: list[tuple[float, float | None, str]] = []
        self._logged = LAW_OK
        # Loads the kernel now: before the first status the verdict does not reach it, and a cell's first
        # status must not wait for numba's cache.
        arm_follows(np.zeros(n), np.zeros(n), np.zeros(n), 1.0, self._speed_bound)

    def verdict(self, context, last_status: float, changed_t: float) -> tuple[int, float, float]:
        """The hold code at this context, with the status time seen and when it last changed."""
        t = context.get_time()
        if self._status_time.HasValue(context):
            status = float(self._status_time.Eval(context)[0])
            if math.isnan(status):  # none received yet
                return ARM_STATUS_STALE, last_status, changed_t
            if status != last_status:
                last_status, changed_t = status, t
            if t - changed_t > self._config.max_status_age_s:
                return ARM_STATUS_STALE, last_status, changed_t
        if not arm_follows(
            self._q_commanded.Eval(context),
            self._q.Eval(context),
            self._v.Eval(context),
            self._config.max_tracking_error_rad,
            self._speed_bound,
        ):
            return ARM_NOT_FOLLOWING, last_status, changed_t
        return LAW_OK, last_status, changed_t

    def _update(self, context, discrete_state) -> None:
        last_status, changed_t = context.get_discrete_state(self._status).value()
        code, last_status, changed_t = self.verdict(context, last_status, changed_t)
        discrete_state.set_value(self._code, [float(code)])
        discrete_state.set_value(self._status, [last_status, changed_t])
        if code != self._logged and not is_warming_up():
            self._log_holds(context.get_time(), code)

    def _log_holds(self, t: float, code: int) -> None:
        if self._logged != LAW_OK:
            start, _, cause = self.holds[-1]
            self.holds[-1] = (start, t, cause)
            _LOG.info("CellWatchdog at t=%.3f s: hold ended (%s, %.3f s)", t, cause, t - start)
        if code != LAW_OK:
            self.holds.append((t, None, LAW_FAULTS[code]))
            _LOG.warning("CellWatchdog at t=%.3f s: holding the arm: %s", t, LAW_FAULTS[code])
        self._logged = code
