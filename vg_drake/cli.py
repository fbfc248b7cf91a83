"""The ``vg-drake`` command line."""

import argparse
import json
import sys
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.admittance_loop import make_admittance_loop, make_scripted_wrench
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides import AxisGains, GuideCommand
from vg_drake.models import ARM_URLS, tool_pose
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.systems.virtual_robot import LEVELS, VirtualRobotConfig

# The default hand script of `vg-drake push`: 4 N towards the base, 4 N sideways, a 0.2 N m twist about
# W z, then release [s; N m, N].
PUSH_TIMES = [0.0, 0.2, 1.0, 1.2, 2.0, 2.2, 2.6, 2.8, 3.5]
PUSH_WRENCHES = [
    [0, 0, 0, 0, 0, 0],
    [0, 0, 0, -4, 0, 0],
    [0, 0, 0, -4, 0, 0],
    [0, 0, 0, 0, 4, 0],
    [0, 0, 0, 0, 4, 0],
    [0, 0, 0.2, 0, 0, 0],
    [0, 0, 0.2, 0, 0, 0],
    [0, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 0],
]


def run_push(arm: str, level: str, duration_s: float, force_filter: bool) -> dict:
    """Fig. 1 without guides: the scripted push moves the arm through the virtual robot; returns metrics."""
    station_config = StationConfig(arm=arm)
    command = GuideCommand(X_WD=tool_pose(arm, station_config.q0), stiffness=AxisGains(0.0, 0.0))
    diagram = make_admittance_loop(
        make_scripted_wrench(PUSH_TIMES, PUSH_WRENCHES),
        command=command,
        station_config=station_config,
        robot_config=VirtualRobotConfig(arm=arm, level=level, force_filter=force_filter),
    )
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    start = diagram.GetOutputPort("X_WT").Eval(context).translation().copy()
    tracking, travelled, peak_speed = 0.0, 0.0, 0.0
    steps = max(1, round(duration_s / 0.01))
    wall_start = time.perf_counter()
    for k in range(1, steps + 1):
        simulator.AdvanceTo(k * duration_s / steps)
        p_T = diagram.GetOutputPort("X_WT").Eval(context).translation()
        p_V = diagram.GetOutputPort("X_WV").Eval(context).translation()
        tracking = max(tracking, float(np.linalg.norm(p_T - p_V)))
        travelled = max(travelled, float(np.linalg.norm(p_T - start)))
        v = diagram.GetOutputPort("desired_state").Eval(context)[7:]
        peak_speed = max(peak_speed, float(np.max(np.abs(v))))
        if sys.stderr.isatty():
            print(
                f"\r  simulated {k * duration_s / steps:5.2f} / {duration_s:.2f} s",
                end="",
                file=sys.stderr,
            )
    wall = time.perf_counter() - wall_start
    if sys.stderr.isatty():
        print(file=sys.stderr)
    return {
        "arm": arm,
        "level": level,
        "force_filter": force_filter,
        "max_tracking_error_m": tracking,
        "max_displacement_m": travelled,
        "max_joint_speed_rad_s": peak_speed,
        "sim_time_s": duration_s,
        "wall_time_s": wall,
        "realtime_factor": duration_s / wall,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="vg-drake", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    push = commands.add_parser(
        "push",
        help="Fig. 1 without guides: a scripted hand pushes the arm through the admittance virtual robot",
    )
    push.add_argument("--arm", choices=sorted(ARM_URLS), default="lwr4")
    push.add_argument("--level", choices=LEVELS, default="velocity")
    push.add_argument("--force-filter", action="store_true", help="Eq. 18 (velocity level)")
    push.add_argument("--duration", type=float, default=3.5, help="simulated time [s]")
    push.add_argument("--json", metavar="FILE", help="also write the metrics to FILE")
    args = parser.parse_args(argv)
    use_single_threaded_blas()
    if args.duration <= 0:
        parser.error(f"--duration must be positive, got {args.duration!r}")
    metrics = run_push(args.arm, args.level, args.duration, args.force_filter)
    width = max(len(key) for key in metrics)
    for key, value in metrics.items():
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"{key:<{width}}  {shown}")
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(metrics, stream, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
