"""The LCM link's figures: `vg-drake robot-sim` and `vg-drake controller` as two processes on a loopback
udpm URL for ``--duration`` s (default 10, the cell scenario), ``--runs`` times (default 3).

Per run: the controller's tick period (wall clock), the command period and the status-to-command delay as
the cell sees them (a command answers the status whose utime it carries), the joint tracking error
between the position the cell received and the one it measured, the largest commanded joint speed and
acceleration, and the holds. Prints a markdown table of the ranges over the runs; writes JSON (default
benchmarks/results/lcm_link.json). Run as ``python benchmarks/lcm_link.py``.
"""

import argparse
import json
import socket
import subprocess
import sys
import tempfile
from pathlib import Path


def free_url() -> str:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("", 0))
        port = probe.getsockname()[1]
    return f"udpm://239.255.76.67:{port}?ttl=0"


def one_run(duration: float) -> dict:
    url = free_url()
    command = [sys.executable, "-m", "vg_drake.cli"]
    with tempfile.TemporaryDirectory() as folder:
        robot_json, controller_json = Path(folder) / "robot.json", Path(folder) / "controller.json"
        robot = subprocess.Popen(
            [
                *command,
                "robot-sim",
                "--lcm",
                url,
                "--duration",
                str(duration),
                "--quiet",
                "--json",
                str(robot_json),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            subprocess.run(
                [
                    *command,
                    "controller",
                    "--lcm",
                    url,
                    "--duration",
                    str(duration + 0.5),
                    "--quiet",
                    "--json",
                    str(controller_json),
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                timeout=duration + 120,
                check=True,
            )
            robot.wait(timeout=60)
        finally:
            robot.kill()
        return {
            "cell": json.loads(robot_json.read_text()),
            "controller": json.loads(controller_json.read_text()),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--json", default="benchmarks/results/lcm_link.json")
    args = parser.parse_args()
    runs = [one_run(args.duration) for _ in range(args.runs)]

    def span(values) -> str:
        return f"{min(values):.3g}–{max(values):.3g}"

    rows = [
        ("controller tick period, median [ms]", [r["controller"]["tick_period_ms"]["median"] for r in runs]),
        ("controller tick period, std [ms]", [r["controller"]["tick_period_ms"]["std"] for r in runs]),
        (
            "controller tick period, 99th percentile [ms]",
            [r["controller"]["tick_period_ms"]["p99"] for r in runs],
        ),
        (
            "statuses the controller answered [%]",
            [100.0 * r["cell"]["statuses_answered"] / r["cell"]["statuses"] for r in runs],
        ),
        ("command period at the cell, median [ms]", [r["cell"]["command_period_ms"]["median"] for r in runs]),
        (
            "command period at the cell, 99th percentile [ms]",
            [r["cell"]["command_period_ms"]["p99"] for r in runs],
        ),
        ("command period at the cell, largest [ms]", [r["cell"]["command_period_ms"]["max"] for r in runs]),
        ("status-to-command delay, median [ms]", [r["cell"]["delay_ms"]["median"] for r in runs]),
        ("status-to-command delay, 99th percentile [ms]", [r["cell"]["delay_ms"]["p99"] for r in runs]),
        (
            "joint tracking error, largest [mrad]",
            [1e3 * r["cell"]["tracking_error_rad"]["max"] for r in runs],
        ),
        ("joint tracking error, RMS [mrad]", [1e3 * r["cell"]["tracking_error_rad"]["rms"] for r in runs]),
        ("commanded joint speed, largest [rad/s]", [r["controller"]["max_joint_speed_rad_s"] for r in runs]),
        (
            "commanded joint acceleration, largest [rad/s^2]",
            [r["controller"]["max_joint_acceleration_rad_s2"] for r in runs],
        ),
    ]
    print(f"{args.runs} runs of {args.duration:g} s (two processes, loopback udpm)\n")
    print("| quantity | range over the runs |")
    print("|---|---|")
    for name, values in rows:
        print(f"| {name} | {span(values)} |")
    holds = [len(r["controller"]["holds"]) for r in runs]
    print(
        f"\nholds per run: {holds} (the cell stops {0.5} s before the controller: one stale-status hold each)"
    )
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"duration_s": args.duration, "runs": runs}, indent=1))


if __name__ == "__main__":
    main()
