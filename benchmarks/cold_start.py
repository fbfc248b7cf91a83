"""The cold start: compiling every kernel into an empty numba cache, as on a fresh clone
(``NUMBA_CACHE_DIR=$(mktemp -d) python -m vg_drake.warm_up``), then the first ``vg-drake buzzwire`` on that
cache, timed to its first progress line (what a user waits for after ``scripts/bootstrap``).

Each warm-up runs in a fresh process with an empty cache directory of its own: with the default jobs (the
parallel warm-up) and, with ``--serial``, also with ``--jobs 1`` (the same work in one process, what the
parts cost one after the other). The warm-up's own line gives the time of each part. After the parallel
warm-up, the warm-up's commands run once more in a fresh process on its cache, and the kernels they still
compile are listed (numba's compile events): the warm-up is complete when there are none.

Run as ``python benchmarks/cold_start.py`` (``--serial``, ``--json FILE``); prints the figures and writes
JSON (default benchmarks/results/cold_start.json). Target (issue #28): the warm-up under 40 s on the 2-core
reference machine, the first progress line within 60 s of the bootstrap's end.
"""

import argparse
import ast
import os
import re
import subprocess
import sys
import tempfile
import time

from report import write_report

READY = re.compile(r"compiled kernels ready in ([0-9.]+) s \((.*)\)")


def cold_warm_up(cache_dir: str, jobs: int | None) -> dict:
    """``python -m vg_drake.warm_up`` in a fresh process on the empty ``cache_dir``: the wall time [s] seen
    from outside (interpreter start included) and the warm-up's own total and parts."""
    command = [sys.executable, "-m", "vg_drake.warm_up", *([] if jobs is None else ["--jobs", str(jobs)])]
    start = time.perf_counter()
    result = subprocess.run(
        command, env={**os.environ, "NUMBA_CACHE_DIR": cache_dir}, capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - start
    found = READY.search(result.stdout)
    if found is None:
        raise RuntimeError(f"vg_drake.warm_up printed no time: {result.stdout!r} {result.stderr!r}")
    parts = {}
    for item in found.group(2).split(", "):
        name, seconds, _ = item.rsplit(" ", 2)
        parts[name] = float(seconds)
    return {"wall_s": wall, "total_s": float(found.group(1)), "parts_s": parts}


LEFT_TO_COMPILE = """
from numba.core import event
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.warm_up import run_commands
use_single_threaded_blas()
with event.install_recorder("numba:compile") as recorder:
    run_commands()
print(sorted({e.data["dispatcher"].py_func.__qualname__ for _, e in recorder.buffer if e.is_start
              and e.data.get("dispatcher") is not None}))
"""


def left_to_compile(cache_dir: str) -> list[str]:
    """The kernels that the warm-up's commands still compile in a fresh process on ``cache_dir`` (numba's
    compile events): none, if the warm-up compiled all that the commands run."""
    result = subprocess.run(
        [sys.executable, "-c", LEFT_TO_COMPILE],
        env={**os.environ, "NUMBA_CACHE_DIR": cache_dir},
        capture_output=True,
        text=True,
        check=True,
    )
    return ast.literal_eval(result.stdout.strip().splitlines()[-1])


def first_progress_line(cache_dir: str) -> float:
    """Seconds from starting ``vg-drake buzzwire`` (the default scenario) on ``cache_dir`` to its first
    progress line ("simulated ..."), after which the run is stopped."""
    command = [sys.executable, "-m", "vg_drake.cli", "buzzwire"]
    start = time.perf_counter()
    process = subprocess.Popen(
        command,
        env={**os.environ, "NUMBA_CACHE_DIR": cache_dir},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        for line in process.stderr:
            if "simulated" in line:
                return time.perf_counter() - start
        raise RuntimeError("vg-drake buzzwire ended without a progress line")
    finally:
        process.kill()
        process.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--serial", action="store_true", help="also time the warm-up with --jobs 1")
    parser.add_argument("--json", default="benchmarks/results/cold_start.json")
    args = parser.parse_args()
    report = {"cpu_count": os.cpu_count()}
    with tempfile.TemporaryDirectory() as cache:
        report["parallel"] = cold_warm_up(cache, None)
        report["first_progress_line_s"] = first_progress_line(cache)
        report["left_to_compile"] = left_to_compile(cache)
    print(f"warm-up (default jobs): {report['parallel']}")
    print(f"kernels the commands still compiled after it: {report['left_to_compile'] or 'none'}")
    print(f"first progress line of vg-drake buzzwire after it: {report['first_progress_line_s']:.1f} s")
    if args.serial:
        with tempfile.TemporaryDirectory() as cache:
            report["serial"] = cold_warm_up(cache, 1)
        print(f"warm-up (--jobs 1): {report['serial']}")
    write_report(args.json, report)


if __name__ == "__main__":
    main()
