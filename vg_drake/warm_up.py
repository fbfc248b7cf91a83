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

- ``robot``: the virtual robot's step (its periodic update), at both admittance levels, with and without
  the force filter: one kernel, nine tenths of this part;
- ``task``: every other system of the Buzz-Wire and push diagrams (the station, the operator, the selector
  with its policy, the proxy, the recorder) and the virtual robot's outputs (its kinematics) but
  ``virtual_force``, which runs the step.

Each evaluates its systems once, at the start of a run. The same processes then run the commands
themselves side by side (:data:`COMMANDS`: the three Buzz-Wire runs and the pushes), which load what the
parts compiled and compile what only a later state reaches (zones B and C). With one job the parts and
then the commands run one after the other in this process. The parts' processes are spawned, so a script that
calls :func:`warm_up` with more than one job needs the ``if __name__ == "__main__":`` guard around it (each
spawned process imports the script's module).
"""

import argparse
import multiprocessing
import os
import time
from collections.abc import Callable

import numpy as np

from vg_drake.diagrams.push import make_push_loop, run_push
from vg_drake.diagrams.warm import evaluate_leaves
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot
from vg_drake.tasks.buzzwire.diagram import make_buzzwire, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.warming import warming_up

BUZZWIRE_S = 2.0  # zones A and B, and into C with its blend (at 1.33 s)
PUSH_S = 0.05
GUIDE_MODES = ("proxy", "admittance", "none")
PUSH_VARIANTS = (("velocity", False), ("velocity", True), ("acceleration", False))


def _is_robot(leaf) -> bool:
    return isinstance(leaf, AdmittanceVirtualRobot)


def _not_the_robot(leaf) -> bool:
    return not _is_robot(leaf)


def _not_the_law_output(leaf, name: str) -> bool:
    """The virtual robot's ``virtual_force`` output runs the whole law (the robot part's kernel)."""
    return not (_is_robot(leaf) and name == "virtual_force")


def compile_robot() -> None:
    """The ``robot`` part: the virtual robot's step (its periodic update: the whole law) of the push
    diagrams, at both levels, with and without the force filter (the Buzz-Wire controller's is the velocity
    level with the filter). Each robot is stepped in a context of its own with a fixed wrench, so that this
    part compiles no kernel of the station's (the task part does)."""
    for level, force_filter in PUSH_VARIANTS:
        diagram = make_push_loop("lwr4", level, force_filter)
        robot = next(system for system in diagram.GetSystems() if _is_robot(system))
        context = robot.CreateDefaultContext()
        robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
        with warming_up():
            robot.EvalUniquePeriodicDiscreteUpdate(context)


def compile_task() -> None:
    """The ``task`` part: every system of the Buzz-Wire and push diagrams, and the virtual robot's outputs
    but the one that runs its law."""
    diagrams = [make_buzzwire(load_scenario(duration_s=BUZZWIRE_S, guides=mode))[0] for mode in GUIDE_MODES]
    for diagram in diagrams + [make_push_loop("lwr4", *variant) for variant in PUSH_VARIANTS]:
        evaluate_leaves(diagram, diagram.CreateDefaultContext(), _not_the_law_output, _not_the_robot)


def _run_buzzwire(mode: str) -> None:
    run_buzzwire(load_scenario(duration_s=BUZZWIRE_S, guides=mode))


def _run_pushes() -> None:
    for level, force_filter in PUSH_VARIANTS:
        run_push("lwr4", level, PUSH_S, force_filter)


# The commands' own runs, briefly (the module doc), in pieces that can run side by side.
COMMANDS: dict[str, Callable[[], None]] = {
    **{f"buzzwire {mode}": (lambda mode=mode: _run_buzzwire(mode)) for mode in GUIDE_MODES},
    "push": _run_pushes,
}


def run_commands() -> None:
    """The commands' own runs, briefly (the module doc), one after the other in this process."""
    for command in COMMANDS.values():
        command()


PARTS: dict[str, Callable[[], None]] = {"robot": compile_robot, "task": compile_task}


def _run(name: str) -> float:
    """Runs the part or the command ``name`` (in a worker: by name, as the pool sends it); its time [s]."""
    use_single_threaded_blas()
    start = time.perf_counter()
    (PARTS | COMMANDS)[name]()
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
        times = [_run(name) for name in PARTS]
        last = time.perf_counter()
        run_commands()
    else:
        # (spawned, not forked: a fresh interpreter per part, as numba and Drake expect) The same workers
        # then run the commands side by side: each has its part's kernels in memory and loads the other's
        # from the cache, which the part wrote before the pool hands out a command.
        with multiprocessing.get_context("spawn").Pool(min(jobs, len(PARTS))) as pool:
            times = pool.map(_run, list(PARTS))
            last = time.perf_counter()
            pool.map(_run, list(COMMANDS), chunksize=1)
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
