"""Process settings for running controllers in real time, and clean stops of a run (:class:`Stop`)."""

import signal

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
