"""Compiles the kernels of the 1 kHz path into numba's on-disk cache: ``python -m vg_drake.warm_up``.

``scripts/bootstrap`` runs it, so that the first ``vg-drake buzzwire`` on a fresh machine loads the kernels
instead of compiling them. It runs what those commands run, briefly: the Buzz-Wire scenario in each guide
mode long enough to pass zones A and B and blend into C, and the push at both admittance levels, with and
without the force filter. It prints the time it took (the cold compile time on a fresh machine; a second
run only loads the cache).
"""

import time

from vg_drake.diagrams.push import run_push
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

BUZZWIRE_S = 4.0
PUSH_S = 0.05


def warm_up() -> float:
    """Runs the commands' kernels once (see the module doc); returns the wall time [s]."""
    start = time.perf_counter()
    for mode in ("proxy", "admittance", "none"):
        run_buzzwire(load_scenario(duration_s=BUZZWIRE_S, guides=mode))
    for level, force_filter in (("velocity", False), ("velocity", True), ("acceleration", False)):
        run_push("lwr4", level, PUSH_S, force_filter)
    return time.perf_counter() - start


def main() -> None:
    use_single_threaded_blas()
    print(
        "vg_drake.warm_up: compiling the 1 kHz kernels into numba's cache (the first time on a fresh "
        "machine: one to three minutes on 2 cores; seconds once cached)",
        flush=True,
    )
    print(f"vg_drake.warm_up: compiled kernels ready in {warm_up():.1f} s", flush=True)


if __name__ == "__main__":
    main()
