"""Study throughput on Dask: runs per minute with 1 and with 2 LocalCluster workers on the same short runs
(six operators x 8 s, proxy guides, each run its whole duration), their ratio (target >= 1.7 on 2 cores),
and the projected wall time of a 100-operator x 3-mode study of 25 s runs on N cores.

Run as ``python benchmarks/study_throughput.py`` (``--seconds``, ``--operators``); prints and writes
``benchmarks/results/study_throughput.json``. The projection scales the measured time per simulated second
of one worker by the study's simulated time and divides by N times the measured 2-worker efficiency.
"""

import argparse
import tempfile
import time
from pathlib import Path

from report import write_report

from vg_drake.study import load_study, run_study


def throughput(workers: int, operators: int, seconds: float) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        study_file = Path(folder) / "study.yaml"
        study_file.write_text(
            f"until_complete: false\nbase: {{guides: proxy, duration_s: {seconds}}}\n"
            f"grid: {{operator.seed: {{range: [0, {operators}]}}}}\n"
        )
        study = load_study(study_file)
        start = time.perf_counter()
        table = run_study(study, Path(folder) / "out", workers=workers)
        wall = time.perf_counter() - start
    assert set(table["error"]) == {""}, table["error"]
    return {
        "workers": workers,
        "runs": len(table),
        "wall_time_s": wall,
        "runs_per_minute": 60.0 * len(table) / wall,
        "worker_seconds_per_simulated_second": float(table["worker_wall_time_s"].sum())
        / (len(table) * seconds),
        "metrics_by_seed": {
            int(r.seed): (int(r.contacts), float(r.max_path_error_m)) for r in table.itertuples()
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--operators", type=int, default=6)
    parser.add_argument("--seconds", type=float, default=8.0)
    args = parser.parse_args()
    one, two = throughput(1, args.operators, args.seconds), throughput(2, args.operators, args.seconds)
    assert one["metrics_by_seed"] == two["metrics_by_seed"], "the metrics differ between 1 and 2 workers"
    ratio = two["runs_per_minute"] / one["runs_per_minute"]
    per_second = one["worker_seconds_per_simulated_second"]
    simulated = 100 * 3 * 25.0
    projection = {
        f"{cores}_cores_h": simulated * per_second / (cores * min(1.0, ratio / 2)) / 3600
        for cores in (2, 8, 32)
    }
    report = {
        "one_worker": one,
        "two_workers": two,
        "speedup_2_over_1": ratio,
        "projected_100x3x25s": projection,
    }
    for entry in (one, two):
        print(
            f"{entry['workers']} worker(s): {entry['runs']} runs in {entry['wall_time_s']:.1f} s = "
            f"{entry['runs_per_minute']:.2f} runs/min"
        )
    print(f"speed-up 2 over 1 workers: {ratio:.2f} (target >= 1.7); the metrics are identical")
    print(
        "100 operators x 3 modes x 25 s: "
        + ", ".join(f"{k.split('_')[0]} cores {v:.2f} h" for k, v in projection.items())
    )
    for entry in (one, two):
        entry.pop("metrics_by_seed")
    write_report("benchmarks/results/study_throughput.json", report)


if __name__ == "__main__":
    main()
