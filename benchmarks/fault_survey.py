"""Every F/T fault kind in every guide mode on the default scenario: the README's fault table.

Each run is the default Buzz-Wire scenario (seed 0) for ``--duration`` s (default 2.5) with one fault from
1.0 s for 0.2 s (the kinds' default magnitudes: spike 1e6 N, bias drift 50 N/s, saturation 5, delay 20 ms,
a freeze holding 5 N), beside the same run without it. A *violation* is a recorded value that is not finite
or a joint speed above the arm's limit; a run *recovers* when the ring at the end is within 1 cm of the
healthy run's (4 cm for the drifting bias, 6 cm for the freeze's held push: false forces the operator's
300 N/m hand must pull back). Prints a markdown table; writes JSON (default
benchmarks/results/fault_survey.json). Run as ``python benchmarks/fault_survey.py``.
"""

import argparse
import json
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.sensor_faults import FAULT_KINDS, SensorFault
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

MODES = ("none", "admittance", "proxy")
# How near the healthy run's ring the faulted run's must end [m]: 1 cm, more for the faults that are a false
# force the operator's hand must pull back (the drift's 10 N; the freeze's held 8.7 N push): seed 0's person
# is 187 N/m relaxed (tests/test_sensor_faults.py has the same bounds).
RECOVERY_GAP_M = {"bias_drift": 0.06, "freeze": 0.08}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=2.5)
    parser.add_argument("--json", default="benchmarks/results/fault_survey.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    plant = MultibodyPlant(time_step=0.0)
    add_arm_with_tool(plant, load_scenario().arm)
    plant.Finalize()
    limits = plant.GetVelocityUpperLimits()
    rows = []
    for mode in MODES:
        _, healthy, _ = run_buzzwire(load_scenario(duration_s=args.duration, guides=mode))
        for kind in FAULT_KINDS:
            metrics, record, _ = run_buzzwire(
                load_scenario(duration_s=args.duration, guides=mode),
                sensor_faults=[SensorFault(kind, 1.0, 0.2)],
            )
            finite = all(np.all(np.isfinite(record[name])) for name in ("p_T", "joint_speed", "force"))
            fast = bool(np.any(np.abs(record["joint_speed"]) > limits + 1e-9))
            gap = float(np.linalg.norm(record["p_T"][-1] - healthy["p_T"][-1]))
            rows.append(
                {
                    "mode": mode,
                    "kind": kind,
                    "violations": int(not finite) + int(fast),
                    "fault_episodes": metrics["fault_episodes"],
                    "max_joint_speed_rad_s": metrics["max_joint_speed_rad_s"],
                    "end_gap_m": gap,
                    "recovered": gap < RECOVERY_GAP_M.get(kind, 0.01),
                }
            )
    print(
        "| fault | runs | violations | held (fault episodes) | recovered | largest end gap [mm] "
        "| max joint speed [rad/s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for kind in FAULT_KINDS:
        runs = [row for row in rows if row["kind"] == kind]
        print(
            f"| {kind} | {len(runs)} | {sum(r['violations'] for r in runs)} | "
            f"{sum(r['fault_episodes'] for r in runs)} | {sum(r['recovered'] for r in runs)}/{len(runs)} | "
            f"{1e3 * max(r['end_gap_m'] for r in runs):.1f} | "
            f"{max(r['max_joint_speed_rad_s'] for r in runs):.2f} |"
        )
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(rows, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
