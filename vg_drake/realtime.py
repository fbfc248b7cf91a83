"""Process settings for running controllers in real time, and clean stops of a run (:class:`Stop`)."""

import contextlib
import signal
import threading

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
