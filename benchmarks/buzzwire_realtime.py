"""The real-time factor of the default Buzz-Wire run (``vg-drake buzzwire``: models/buzzwire/default.yaml,
proxy guides, seed 0, 25 s): simulated time over wall time, the median of ``--repeats`` runs (default 3),
with BLAS on one thread as the CLI runs it. The target (issue #14) is a median of 5, never below 3.

Run as ``python benchmarks/buzzwire_realtime.py`` (``--repeats N``, ``--duration S``, ``--json FILE``).
Prints one line per run and the median; writes JSON (default benchmarks/results/buzzwire_realtime.json).
"""

import argparse

import numpy as np
from report import write_report

from vg_drake.buzzwire.scenario import load_scenario
from vg_drake.diagrams.buzzwire import run_buzzwire
from vg_drake.realtime import use_single_threaded_blas

TARGET = 5.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default 25)")
    parser.add_argument("--json", default="benchmarks/results/buzzwire_realtime.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    overrides = {} if args.duration is None else {"duration_s": args.duration}
    runs = []
    for k in range(args.repeats):
        metrics, _, _ = run_buzzwire(load_scenario(**overrides))
        runs.append({key: metrics[key] for key in ("sim_time_s", "wall_time_s", "realtime_factor")})
        print(
            f"run {k}: {metrics['sim_time_s']:.2f} s simulated in {metrics['wall_time_s']:.2f} s: "
            f"real-time factor {metrics['realtime_factor']:.2f}",
            flush=True,
        )
    median = float(np.median([run["realtime_factor"] for run in runs]))
    verdict = "met" if median >= TARGET else "not met"
    print(f"median real-time factor {median:.2f} (target {TARGET:g}: {verdict})")
    write_report(args.json, {"runs": runs, "median_realtime_factor": median, "target": TARGET})


if __name__ == "__main__":
    main()
