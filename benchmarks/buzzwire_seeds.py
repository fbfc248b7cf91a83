"""The Buzz-Wire comparison of README.md: seeds 0-9 of the simulated operator with each guide mode (none,
admittance, proxy) on the default scenario; per mode, how many runs completed, touched the wire (and how
often), the tracking error on the wire after the entry and the entry error, the operator's effort, the
virtual robot's peak joint speed, the path rate against the local Eq. 42 bound, the peak commanded tool
acceleration around zone switches and the real-time factor (the README's metrics table defines each).

Run as ``python benchmarks/buzzwire_seeds.py`` (``--seeds 0 1 2`` for a subset, ``--json FILE``; several
processes can split the seeds and ``--merge`` their JSON files). Prints a Markdown table.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from vg_drake.buzzwire.scenario import load_scenario
from vg_drake.diagrams.buzzwire import run_buzzwire
from vg_drake.realtime import use_single_threaded_blas

MODES = ("none", "admittance", "proxy")


def table(runs: list[dict]) -> str:
    lines = [
        "| guides | completed | runs with contact | contacts (total) | max tracking error [mm] | "
        "mean rms tracking error [mm] | max entry error [mm] | mean effort [N s] | max joint speed [rad/s] | "
        "max path-speed ratio | max accel. at switches [m/s^2] | mean real-time factor |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for mode in MODES:
        rows = [r for r in runs if r["guides"] == mode]
        if not rows:
            continue
        touched = sum(r["contacts"] > 0 for r in rows)
        lines.append(
            f"| {mode} | {sum(r['completed'] for r in rows)}/{len(rows)} | {touched}/{len(rows)} | "
            f"{sum(r['contacts'] for r in rows)} | "
            f"{1e3 * max(r['max_path_error_m'] or 0 for r in rows):.2f} | "
            f"{1e3 * np.mean([r['rms_path_error_m'] or 0 for r in rows]):.2f} | "
            f"{1e3 * max(r['entry_path_error_m'] or 0 for r in rows):.2f} | "
            f"{np.mean([r['operator_effort_Ns'] for r in rows]):.1f} | "
            f"{max(r['max_joint_speed_rad_s'] for r in rows):.2f} | "
            f"{max(r['max_path_speed_ratio'] or 0 for r in rows):.2f} | "
            f"{max(r['max_switch_acceleration_mps2'] for r in rows):.1f} | "
            f"{np.mean([r['realtime_factor'] for r in rows]):.2f} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--json", default="benchmarks/results/buzzwire_seeds.json")
    parser.add_argument("--merge", nargs="+", metavar="JSON", help="only merge these result files and print")
    args = parser.parse_args()
    if args.merge:
        runs = [run for file in args.merge for run in json.loads(Path(file).read_text())]
    else:
        use_single_threaded_blas()
        runs = []
        for seed in args.seeds:
            for mode in MODES:
                scenario = load_scenario(guides=mode)
                scenario.operator.seed = seed
                metrics, _, _ = run_buzzwire(scenario)
                runs.append(metrics)
                print(
                    f"seed {seed} {mode:>10}: completed={metrics['completed']} "
                    f"contacts={metrics['contacts']} "
                    f"max error={1e3 * (metrics['max_path_error_m'] or 0):.2f} mm "
                    f"rtf={metrics['realtime_factor']:.2f}",
                    flush=True,
                )
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(runs, indent=2))
    print(table(runs))


if __name__ == "__main__":
    main()
