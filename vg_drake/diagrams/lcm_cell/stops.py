"""How a run at real time stops (:mod:`vg_drake.diagrams.lcm_cell`): a Ctrl-C (SIGINT) or SIGTERM asks
for a clean stop (:class:`vg_drake.realtime.Stop`) that :func:`advance` and the wait loops check between
chunks."""

from pydrake.systems.analysis import Simulator

from vg_drake.realtime import Stop

CHUNK_S = 0.05  # how often a real-time run checks for a stop [s]


def advance(simulator: Simulator, duration_s: float, stop: Stop) -> None:
    """Simulates at real time until ``duration_s`` or a stop, checking every CHUNK_S."""
    simulator.set_target_realtime_rate(1.0)
    simulator.ResetStatistics()  # real time is paced from now, not from Initialize()
    t = simulator.get_context().get_time()
    while t < duration_s - 1e-9 and not stop.requested:
        t = min(t + CHUNK_S, duration_s)
        simulator.AdvanceTo(t)
