"""Compiles the kernels of the 1 kHz path into numba's on-disk cache: ``python -m vg_drake.warm_up``.

``scripts/bootstrap`` runs it, so that the first ``vg-drake buzzwire`` on a fresh machine loads the kernels
instead of compiling them. It runs what those commands run, briefly: the Buzz-Wire scenario in each guide
mode long enough to pass zones A and B and blend into C (2 s), and the push at both admittance levels,
with and without the force filter. It prints the time it took (the cold compile time on a fresh machine;
a second run only loads the cache).

A cold compile is numba's work, one core per process, and most of it is one kernel: the virtual robot's
step (:func:`vg_drake.guides.unified_law.virtual_robot_step`, which inlines the whole unified law). So the
warm-up runs in ``--jobs`` processes (default: two, or one on a one-core machine), each compiling its own
part:

- ``robot``: the virtual robot, at both admittance levels, with and without the force filter;
- ``task``: every other system of the Buzz-Wire and push diagrams (the station, the operator, the selector
  with its policy, the proxy, the recorder).

Each evaluates its systems once, at the start of a run. The parent then runs the commands themselves,
which load what the parts compiled and compile what only a later state reaches (zones B and C). With one
job the parts run one after the other in this process. The parts' processes are spawned, so a script that
calls :func:`warm_up` with more than one job needs the ``if __name__ == "__main__":`` guard around it (each
spawned process imports the script's module).
"""

import argparse
import multiprocessing
import os
import time
from collections.abc import Callable

from vg_drake.diagrams.push import make_push_loop, run_push
from vg_drake.diagrams.warm import evaluate_leaves
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot
from vg_drake.tasks.buzzwire.diagram import make_buzzwire, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

BUZZWIRE_S = 2.0  # zones A and B, and into C with its blend (at 1.33 s)
PUSH_S = 0.05
GUIDE_MODES = ("proxy", "admittance", "none")
PUSH_VARIANTS = (("velocity", False), ("velocity", True), ("acceleration", False))


def _is_robot(leaf) -> bool:
    return isinstance(leaf, AdmittanceVirtualRobot)


def compile_robot() -> None:
    """The ``robot`` part: the virtual robot of the push diagrams, at both levels, with and without the
    force filter (the Buzz-Wire controller's is the velocity level with the filter)."""
    for level, force_filter in PUSH_VARIANTS:
        diagram = make_push_loop("lwr4", level, force_filter)
        evaluate_leaves(diagram, diagram.CreateDefaultContext(), _is_robot)


def compile_task() -> None:
    """The ``task`` part: every system of the Buzz-Wire and push diagrams but the virtual robot."""
    diagrams = [make_buzzwire(load_scenario(duration_s=BUZZWIRE_S, guides=mode))[0] for mode in GUIDE_MODES]
    for diagram in diagrams + [make_push_loop("lwr4", *variant) for variant in PUSH_VARIANTS]:
        evaluate_leaves(diagram, diagram.CreateDefaultContext(), lambda leaf: not _is_robot(leaf))


def run_commands() -> None:
    """The commands' own runs, briefly (the module doc)."""
    for mode in GUIDE_MODES:
        run_buzzwire(load_scenario(duration_s=BUZZWIRE_S, guides=mode))
    for level, force_filter in PUSH_VARIANTS:
        run_push("lwr4", level, PUSH_S, force_filter)


PARTS: dict[str, Callable[[], None]] = {"robot": compile_robot, "task": compile_task}


def _run_part(name: str) -> float:
    use_single_threaded_blas()
    start = time.perf_counter()
    PARTS[name]()
    return time.perf_counter() - start


def default_jobs() -> int:
    """Two processes (one per part), or one on a one-core machine."""
    return min(len(PARTS), os.cpu_count() or 1)


def warm_up(jobs: int | None = None) -> dict[str, float]:
    """Compiles the kernels in ``jobs`` processes (default :func:`default_jobs`) and runs the commands once
    more in this one (see the module doc); returns the wall time [s] of each part, of the last pass
    (``"commands"``) and of all (``"total"``)."""
    jobs = default_jobs() if jobs is None else jobs
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    start = time.perf_counter()
    if jobs == 1:
        times = [_run_part(name) for name in PARTS]
    else:
        # (spawned, not forked: a fresh interpreter per part, as numba and Drake expect)
        with multiprocessing.get_context("spawn").Pool(min(jobs, len(PARTS))) as pool:
            times = pool.map(_run_part, list(PARTS))
    last = time.perf_counter()
    run_commands()
    end = time.perf_counter()
    return {**dict(zip(PARTS, times, strict=True)), "commands": end - last, "total": end - start}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--jobs", type=int, default=None, help=f"processes to compile in (default {default_jobs()})"
    )
    args = parser.parse_args(argv)
    use_single_threaded_blas()
    print(
        "vg_drake.warm_up: compiling the 1 kHz kernels into numba's cache (the first time on a fresh "
        "machine: under a minute on 2 cores; seconds once cached)",
        flush=True,
    )
    times = warm_up(args.jobs)
    parts = ", ".join(f"{name} {seconds:.1f} s" for name, seconds in times.items() if name != "total")
    print(f"vg_drake.warm_up: compiled kernels ready in {times['total']:.1f} s ({parts})", flush=True)


if __name__ == "__main__":
    main()
