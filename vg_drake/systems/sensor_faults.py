"""Injected F/T sensor faults, between the sensor and the controller: what a real sensor and its driver do
wrong, to try the controller's fail-safe and watchdog on.

Each :class:`SensorFault` acts from ``start_s`` for ``duration_s`` on the reading ``F = [tau; f]``:

- ``dropout``: the driver repeats the last reading and its sequence number stops (a stalled bus);
- ``nan``: NaN in every component (a corrupted packet);
- ``spike``: ``magnitude`` [N] added to every force component (a glitch; 1e6 N for a wild one);
- ``bias_drift``: a force bias growing at ``magnitude`` [N/s] along every force axis (thermal drift);
- ``saturation``: every component clipped to ``+-magnitude`` [N, N m] (a sensor at its range);
- ``delay``: the reading of ``magnitude`` [s] earlier (a late driver thread);
- ``freeze``: the driver repeats the reading it had at ``start_s``, with ``magnitude`` [N] added to every
  force component (a push held in it), while its sequence number goes on counting (a driver thread that
  resends a stale buffer: no staleness check sees it).

Outside the windows the reading passes unchanged. ``sequence`` counts the readings (1 at t = 0, one more
per ``time_step``) and freezes during a dropout: the virtual robot's watchdog reads it.

.. pydrake_system::

    name: SensorFaults
    input_ports:
    - wrench_in
    output_ports:
    - wrench_out
    - sequence
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

FAULT_KINDS = ("dropout", "nan", "spike", "bias_drift", "saturation", "delay", "freeze")
DEFAULT_MAGNITUDES = {
    "dropout": 0.0,
    "nan": 0.0,
    "spike": 1e6,
    "bias_drift": 50.0,
    "saturation": 5.0,
    "delay": 0.02,
    "freeze": 5.0,
}


@dataclass
class SensorFault:
    """One fault episode. Attributes: kind (one of ``FAULT_KINDS``); start_s, duration_s [s]; magnitude (see
    the module doc for its unit per kind; None for the kind's default)."""

    kind: str
    start_s: float = 1.0
    duration_s: float = 0.2
    magnitude: float | None = None

    def __post_init__(self):
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"kind must be one of {FAULT_KINDS}, got {self.kind!r}")
        for name in ("start_s", "duration_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a non-negative number of seconds, got {value!r}")
        if self.magnitude is None:
            self.magnitude = DEFAULT_MAGNITUDES[self.kind]
        if not (np.isfinite(self.magnitude) and self.magnitude >= 0):
            raise ValueError(f"magnitude must be a non-negative number, got {self.magnitude!r}")

    def active(self, t: float) -> bool:
        return self.start_s <= t < self.start_s + self.duration_s


class SensorFaults(LeafSystem):
    """Applies ``faults`` to the wrench it passes (module doc)."""

    def __init__(self, faults: list[SensorFault], *, time_step: float = 0.001):
        super().__init__()
        if not (np.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step must be positive, got {time_step!r}")
        self._faults = list(faults)
        for fault in self._faults:
            if not isinstance(fault, SensorFault):
                raise ValueError(f"faults must hold SensorFault values, got {fault!r}")
        self._h = time_step
        delays = [round(f.magnitude / time_step) for f in self._faults if f.kind == "delay"]
        self._history = max([1, *delays]) + 1
        # State: [held reading (6), held sequence, then the last readings, newest first (history x 6)].
        self._state = self.DeclareDiscreteState(np.zeros(7 + 6 * self._history))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self._input = self.DeclareVectorInputPort("wrench_in", 6)
        self.DeclareVectorOutputPort("wrench_out", 6, self._calc_wrench)
        self.DeclareVectorOutputPort("sequence", 1, self._calc_sequence)

    @property
    def faults(self) -> list[SensorFault]:
        return list(self._faults)

    def _active(self, t: float, kind: str) -> SensorFault | None:
        for fault in self._faults:
            if fault.kind == kind and fault.active(t):
                return fault
        return None

    def _tick(self, t: float) -> int:
        return round(t / self._h)

    def _update(self, context, discrete_state) -> None:
        t, x = context.get_time(), context.get_discrete_state(self._state).value().copy()
        reading = self._input.Eval(context)
        history = x[7:].reshape(self._history, 6)
        history[1:] = history[:-1].copy()
        history[0] = reading
        if self._active(t, "dropout") is None:
            x[6] = self._tick(t) + 1
            if self._active(t, "freeze") is None:
                x[:6] = reading
        discrete_state.set_value(self._state, x)

    def _calc_sequence(self, context, output) -> None:
        t = context.get_time()
        held = context.get_discrete_state(self._state).value()[6]
        output.SetFromVector([held if self._active(t, "dropout") is not None else self._tick(t) + 1])

    def _calc_wrench(self, context, output) -> None:
        t = context.get_time()
        x = context.get_discrete_state(self._state).value()
        F = self._input.Eval(context).copy()
        if (fault := self._active(t, "delay")) is not None:
            steps = min(round(fault.magnitude / self._h), self._history - 1)
            if steps >= 1:  # the update at t has not run yet: history[k] is the reading k + 1 steps ago
                F = x[7:].reshape(self._history, 6)[steps - 1].copy()
        if self._active(t, "dropout") is not None:
            F = x[:6].copy()
        if (fault := self._active(t, "freeze")) is not None:
            F = x[:6].copy()
            F[3:] += fault.magnitude
        if (fault := self._active(t, "spike")) is not None:
            F[3:] += fault.magnitude
        if (fault := self._active(t, "bias_drift")) is not None:
            F[3:] += fault.magnitude * (t - fault.start_s)
        if (fault := self._active(t, "saturation")) is not None:
            F = np.clip(F, -fault.magnitude, fault.magnitude)
        if self._active(t, "nan") is not None:
            F[:] = np.nan
        output.SetFromVector(F)
