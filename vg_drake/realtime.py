"""Process settings for running controllers in real time."""

from threadpoolctl import threadpool_limits


def use_single_threaded_blas() -> None:
    """Runs BLAS on one thread for the rest of the process.

    The controllers multiply 6 x 7 matrices at 1 kHz; a multi-threaded OpenBLAS spends longer waking its
    threads than computing (measured: a virtual-robot tick takes about 1.7x as long with two BLAS
    threads as with one on the 2-core reference machine). The command line and the benchmarks call this;
    a program that embeds the controllers may call it too, or set ``OPENBLAS_NUM_THREADS=1``.
    """
    threadpool_limits(limits=1, user_api="blas")
