"""How a run at real time stops (:mod:`vg_drake.diagrams.lcm_cell`): a Ctrl-C (SIGINT) or SIGTERM asks
for a clean stop (:class:`Stop`) that :func:`advance` and the wait loops check between chunks."""

import signal

from pydrake.systems.analysis import Simulator

# -- the two processes --------------------------------------------------------------------------------


class Stop:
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


def advance(simulator: Simulator, duration_s: float, stop: Stop) -> None:
    simulator.set_target_realtime_rate(1.0)
    simulator.ResetStatistics()  # real time is paced from now, not from Initialize()
    t = simulator.get_context().get_time()
    while t < duration_s - 1e-9 and not stop.requested:
        t = min(t + CHUNK_S, duration_s)
        simulator.AdvanceTo(t)
