"""Slow F/T sensor faults that a hand cannot make: a reading that freezes while its sequence number counts,
and a force that keeps growing at a steady rate (a drifting bias). The per-tick checks of
:class:`ReadingPlausibility`, which the virtual robot's fail-safe runs on every reading (task-free: they
read the F/T reading alone).

- **Frozen**: the reading repeats to within ``FROZEN_TOLERANCE`` (1e-9 N, N m: a real sensor's noise and
  quantisation are thousands of times larger, so only a driver that resends its last value repeats it)
  while it holds a force of at least ``FROZEN_FORCE_FLOOR`` (0.5 N; a frozen zero pushes nothing), for
  longer than ``max_frozen_s``. Valid again when the reading changes.
- **Drifting**: a force component's rate of change (the reading low-passed with ``DRIFT_SMOOTHING_S``,
  50 ms, differenced over ``DRIFT_RATE_WINDOW_S``, 100 ms: the tremor averages out, and a step is over
  within the two) stays above ``max_drift_rate`` [N/s] with one sign for longer than ``max_drift_s``.
  A hand pushes in bursts: it reaches its force within a few hundred milliseconds and then holds or
  corrects (a minute of minimum-jerk pushes rising by up to 15 N in 0.2-0.4 s is never a drift, nor is
  a 5 N/s lean: ``tests/test_sensor_faults.py``). The fault holds until the smoothed force is back
  within ``DRIFT_RELEASE`` (2 N) plus ``DRIFT_RELEASE_SHARE`` (a quarter) of the drift's rise of its
  value where the ramp began (the hand's own force changes meanwhile): a bias that stays is not released
  (re-bias the sensor).
"""

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from vg_drake.guides.unified_law import LAW_OK, WRENCH_DRIFTING, WRENCH_FROZEN

FROZEN_TOLERANCE = 1e-9  # [N, N m]
FROZEN_FORCE_FLOOR = 0.5  # [N]
DRIFT_SMOOTHING_S = 0.05  # [s]
DRIFT_RATE_WINDOW_S = 0.1  # [s]
DRIFT_RELEASE = 2.0  # [N]
DRIFT_RELEASE_SHARE = 0.25  # of the drift's rise


@dataclass
class PlausibilityLimits:
    """The thresholds of :class:`ReadingPlausibility` (0 turns a check off).

    Attributes:
        max_frozen_s: the longest a reading holding a force may repeat exactly [s].
        max_drift_rate: a force component growing faster than this [N/s] ...
        max_drift_s: ... with one sign for longer than this [s] is a drift.
    """

    max_frozen_s: float = 0.25
    max_drift_rate: float = 10.0
    max_drift_s: float = 0.4

    def validate(self, owner: str = "") -> None:
        """Raises ValueError naming the first threshold that is not a non-negative number."""
        for name in ("max_frozen_s", "max_drift_rate", "max_drift_s"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{owner}{name} must be a non-negative number (0: off), got {value!r}")


class ReadingPlausibility:
    """The checks of the module doc on a sequence of readings ``[tau; f]`` (sensor frame), one call per
    control step of ``time_step`` [s]. A reading that is not finite or holds a force above
    ``plausible_force`` [N] is the law's own fault (WRENCH_NOT_FINITE, WRENCH_IMPLAUSIBLE): it is passed
    over, the checks' state kept for the next valid one."""

    def __init__(self, limits: PlausibilityLimits, time_step: float, plausible_force: float = np.inf):
        self._limits, self._h, self._plausible_force = limits, float(time_step), float(plausible_force)
        self._last: np.ndarray | None = None
        self._frozen_steps = 0
        self._smooth = np.zeros(3)
        self._window: deque = deque(maxlen=max(2, round(DRIFT_RATE_WINDOW_S / self._h) + 1))
        self._ramp_s = np.zeros(3)
        self._ramp_start = np.zeros(3)
        self._drifting = False
        self._held_from = np.zeros(3)
        self._rise = np.zeros(3)
        self._started = False

    def check(self, reading: np.ndarray) -> int:
        """The fault code of this reading (LAW_OK, WRENCH_FROZEN or WRENCH_DRIFTING), updating the state."""
        reading = np.asarray(reading, dtype=float)
        if not (np.all(np.isfinite(reading)) and np.linalg.norm(reading[3:]) <= self._plausible_force):
            return LAW_OK  # the law's own check holds for it
        code = self._frozen(reading)
        drifting = self._drift(reading[3:])
        return code if code != LAW_OK else (WRENCH_DRIFTING if drifting else LAW_OK)

    def _frozen(self, reading: np.ndarray) -> int:
        limit = self._limits.max_frozen_s
        repeats = self._last is not None and np.abs(reading - self._last).max() <= FROZEN_TOLERANCE
        self._last = reading.copy()
        holds_force = np.linalg.norm(reading[3:]) >= FROZEN_FORCE_FLOOR
        self._frozen_steps = self._frozen_steps + 1 if repeats and holds_force else 0
        return WRENCH_FROZEN if limit > 0 and self._frozen_steps * self._h > limit + 1e-12 else LAW_OK

    def _drift(self, force: np.ndarray) -> bool:
        h, limits = self._h, self._limits
        if not self._started:
            self._smooth, self._started = force.copy(), True
        previous = self._smooth.copy()
        self._smooth += min(1.0, h / DRIFT_SMOOTHING_S) * (force - self._smooth)
        self._window.append(self._smooth.copy())
        rate = (self._window[-1] - self._window[0]) / (h * (len(self._window) - 1 or 1))
        if limits.max_drift_s <= 0:
            return False
        ramping = np.abs(rate) > limits.max_drift_rate
        same_sign = np.sign(rate) == np.sign(self._smooth - self._ramp_start)
        starting = ramping & (self._ramp_s == 0.0)
        self._ramp_start = np.where(starting, previous, self._ramp_start)
        self._ramp_s = np.where(ramping & (starting | same_sign), self._ramp_s + h, 0.0)
        if np.any(self._ramp_s > limits.max_drift_s) and not self._drifting:
            self._drifting = True
            self._held_from = np.where(self._ramp_s > limits.max_drift_s, self._ramp_start, self._smooth)
            self._rise = np.zeros(3)
        if self._drifting:
            offset = np.abs(self._smooth - self._held_from)
            self._rise = np.maximum(self._rise, offset)
            if np.all(offset < DRIFT_RELEASE + DRIFT_RELEASE_SHARE * self._rise):
                self._drifting = False
        return self._drifting
