"""Process settings for running controllers in real time, and clean stops of a run (:class:`Stop`)."""

import contextlib
import gc
import signal
import threading
import time

from threadpoolctl import threadpool_limits


def use_single_threaded_blas() -> None:
    """Runs BLAS on one thread for the rest of the process.

    The controllers multiply 6 x 7 matrices at 1 kHz; a multi-threaded OpenBLAS spends longer waking its
    threads than computing (measured: a virtual-robot tick takes about 1.7x as long with two BLAS
    threads as with one on the 2-core reference machine). The command line and the benchmarks call this;
    a program that embeds the controllers may call it too, or set ``OPENBLAS_NUM_THREADS=1``.
    """
    threadpool_limits(limits=1, user_api="blas")


class Stop:
    """While it is installed, SIGINT (Ctrl-C) and SIGTERM only set ``requested``, so a run that checks it
    between its chunks ends cleanly (its results kept) instead of being cut inside a simulator step. Use it
    as a context manager (or call :meth:`restore`): the previous handlers come back on exit. Only the main
    thread can install it."""

    def __init__(self):
        self.requested = False
        self._previous = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum, frame) -> None:
        self.requested = True

    def restore(self) -> None:
        """Puts the previous signal handlers back."""
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}

    def __enter__(self) -> "Stop":
        return self

    def __exit__(self, *exc) -> None:
        self.restore()


@contextlib.contextmanager
def ignoring_interrupts():
    """Ignores SIGINT while the block runs: child processes started in it (a Dask cluster's workers) inherit
    the ignored Ctrl-C (a Python started with SIGINT ignored keeps it so), so a Ctrl-C at the terminal reaches
    only this process, which ends them itself, instead of every worker printing its own traceback."""
    if threading.current_thread() is not threading.main_thread():  # (only the main thread sets handlers)
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class GcPauses:
    """While it is installed, the duration [s] and generation of every collection of Python's cyclic
    garbage collector, as a real-time loop wants to know them: a collection stops every Python thread, and
    a full one in a large process can take longer than a control period. Use it as a context manager (or
    call :meth:`remove`)."""

    def __init__(self):
        self.pauses: list[tuple[int, float]] = []  # (generation, duration [s])
        self._start = 0.0
        gc.callbacks.append(self._on_collection)

    def _on_collection(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._start = time.perf_counter()
        else:
            self.pauses.append((info["generation"], time.perf_counter() - self._start))

    def remove(self) -> None:
        """Stops recording (idempotent)."""
        if self._on_collection in gc.callbacks:
            gc.callbacks.remove(self._on_collection)

    def figures(self) -> dict:
        """:func:`gc_pause_figures` of what it recorded."""
        return gc_pause_figures(self.pauses)

    def __enter__(self) -> "GcPauses":
        return self

    def __exit__(self, *exc) -> None:
        self.remove()


def gc_pause_figures(pauses: list[tuple[int, float]]) -> dict:
    """How many collections ``pauses`` ((generation, duration [s]) each, as :class:`GcPauses` records them)
    holds, and the longest [ms] with its generation (0 and None when there is none)."""
    if not pauses:
        return {"collections": 0, "longest_ms": 0.0, "longest_generation": None}
    generation, longest = max(pauses, key=lambda pause: pause[1])
    return {"collections": len(pauses), "longest_ms": 1e3 * longest, "longest_generation": generation}
