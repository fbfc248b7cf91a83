"""The real-time factor of the default Buzz-Wire run (``vg-drake buzzwire``: the built-in scenario,
proxy guides, seed 0, 25 s): simulated time over wall time, the median of ``--repeats`` runs (default 3),
with BLAS on one thread as the CLI runs it. The target (issue #14) is a median of 5, never below 3.

Since the VM's speed drifts by 2x, each run is timed alongside the bare arm (the LWR's MultibodyPlant alone,
discrete at 1 ms, welded tool, no controller: :class:`report.BarePlantAlongside`): after every 0.1 s
chunk of the run, 200 steps of the bare plant, so each chunk has its yardstick of the same moment. The
ratio of a Buzz-Wire step to a bare-plant step (the median over the chunks) is the machine-independent
figure (issue #28's target: at most 12); the real-time factor is the run's own, its chunks' wall time
without the slices.

Run as ``python benchmarks/buzzwire_realtime.py`` (``--repeats N``, ``--duration S``, ``--json FILE``).
Prints one line per run and the median; writes JSON (default benchmarks/results/buzzwire_realtime.json).

``--baseline TREE`` compares with another checkout of the project (a ``git worktree`` of an older commit,
its kernels compiled there with ``PYTHONPATH=TREE python -m vg_drake.warm_up``): before each run of this
tree, one run of TREE's own copy of this benchmark in a subprocess with TREE first on ``PYTHONPATH``, so the
two alternate through the VM's drifts; prints each pair and the ratio of the medians.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from report import BarePlantAlongside, write_report

from vg_drake.realtime import use_single_threaded_blas
from vg_drake.tasks.buzzwire.diagram import CHUNK_S, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

TARGET = 5.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default 25)")
    parser.add_argument("--json", default="benchmarks/results/buzzwire_realtime.json")
    parser.add_argument("--baseline", metavar="TREE", help="alternate with the runs of this checkout")
    args = parser.parse_args()
    use_single_threaded_blas()
    overrides = {} if args.duration is None else {"duration_s": args.duration}
    runs, baseline = [], []
    for k in range(args.repeats):
        if args.baseline:
            baseline.append(baseline_run(Path(args.baseline), args.duration))
            print(f"baseline run {k}: real-time factor {baseline[-1]:.2f}", flush=True)
        alongside = BarePlantAlongside(CHUNK_S)
        metrics, _, _ = run_buzzwire(load_scenario(**overrides), on_chunk=alongside)
        run = {"sim_time_s": metrics["sim_time_s"], "timed_chunks": len(alongside.run_us)}
        run["us_per_step"] = alongside.us_per_step()
        run["realtime_factor"] = alongside.realtime_factor()
        run["bare_plant_us_per_step"] = float(np.median(alongside.bare_us))
        run["steps_per_bare_plant_step"] = alongside.ratio()
        runs.append(run)
        print(
            f"run {k}: {metrics['sim_time_s']:.2f} s simulated: "
            f"real-time factor {run['realtime_factor']:.2f}; {run['us_per_step']:.0f} us a step, "
            f"{run['steps_per_bare_plant_step']:.1f} bare-plant steps "
            f"({run['bare_plant_us_per_step']:.1f} us)",
            flush=True,
        )
    median = float(np.median([run["realtime_factor"] for run in runs]))
    ratio = float(np.median([run["steps_per_bare_plant_step"] for run in runs]))
    verdict = "met" if median >= TARGET else "not met"
    print(
        f"median real-time factor {median:.2f} (target {TARGET:g}: {verdict}); "
        f"{ratio:.1f} bare-plant steps a step"
    )
    report = {
        "runs": runs,
        "median_realtime_factor": median,
        "median_steps_per_bare_plant_step": ratio,
        "target": TARGET,
    }
    if baseline:
        ratios = [run["realtime_factor"] / before for run, before in zip(runs, baseline, strict=True)]
        before = float(np.median(baseline))
        print(
            f"baseline median {before:.2f}; this tree is {median / before:.2f} times as fast (pairs: "
            f"{', '.join(f'{r:.2f}' for r in ratios)})"
        )
        report["baseline"] = {"tree": args.baseline, "realtime_factors": baseline, "ratios": ratios}
    write_report(args.json, report)


def baseline_run(tree: Path, duration_s: float | None) -> float:
    """One run of ``tree``'s own copy of this benchmark, in a subprocess that imports ``tree``'s package:
    its real-time factor."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "baseline.json"
        command = [sys.executable, str(tree / "benchmarks" / "buzzwire_realtime.py"), "--repeats", "1"]
        command += ["--json", str(out)] + ([] if duration_s is None else ["--duration", str(duration_s)])
        path = os.pathsep.join([str(tree), str(tree / "benchmarks"), os.environ.get("PYTHONPATH", "")])
        subprocess.run(command, check=True, capture_output=True, env={**os.environ, "PYTHONPATH": path})
        return float(json.loads(out.read_text())["median_realtime_factor"])


if __name__ == "__main__":
    main()
