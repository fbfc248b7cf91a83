"""The ``vg-drake`` command line."""

import argparse
import json
import sys
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.admittance_loop import make_admittance_loop, make_scripted_wrench
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.models import ARM_URLS, tool_pose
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


METRIC_ORDER = (
    "guides",
    "seed",
    "completed",
    "completion_time_s",
    "contacts",
    "max_path_error_m",
    "rms_path_error_m",
    "operator_effort_Ns",
    "operator_work_J",
    "min_port_energy_J",
    "switch_energy_J",
    "max_switch_energy_J",
    "max_path_speed_mps",
    "path_speed_bound_mps",
    "max_joint_speed_rad_s",
    "zone_sequence",
    "max_commanded_acceleration_mps2",
    "max_switch_acceleration_mps2",
    "sim_time_s",
    "wall_time_s",
    "realtime_factor",
)


def _shown(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return ",".join(str(v) for v in value)
    return str(value)


def _progress(duration_s: float):
    def report(t: float) -> None:
        if sys.stderr.isatty():
            done = int(30 * t / duration_s)
            print(
                f"\r  [{'#' * done}{'.' * (30 - done)}] {t:5.1f} / {duration_s:.1f} s",
                end="",
                file=sys.stderr,
            )
        else:
            print(f"  simulated {t:.0f} / {duration_s:.0f} s", file=sys.stderr, flush=True)

    return report


def run_buzzwire_command(args) -> int:
    """`vg-drake buzzwire`: one run (or --compare: all three guide modes, same operator and seed)."""
    from vg_drake.buzzwire.scenario import DEFAULT_SCENARIO, load_scenario
    from vg_drake.diagrams.buzzwire import run_buzzwire

    overrides = {}
    if args.duration is not None:
        overrides["duration_s"] = args.duration
    scenario = load_scenario(args.scenario or DEFAULT_SCENARIO, **overrides)
    if args.seed is not None:
        scenario.operator.seed = args.seed
    if args.wire is not None:
        scenario.wire.csv = args.wire
    scenario.validate()
    modes = ["none", "admittance", "proxy"] if args.compare else [args.guides or scenario.guides]
    meshcat = None
    if args.meshcat or args.html or args.interactive:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
    results = []
    for mode in modes:
        scenario.guides = mode
        print(
            f"vg-drake buzzwire: guides={mode}, seed={scenario.operator.seed}, {scenario.duration_s:g} s",
            file=sys.stderr,
        )
        if meshcat is not None:
            meshcat.Delete()
        metrics, record, setup = run_buzzwire(
            scenario, meshcat=meshcat, progress=_progress(scenario.duration_s)
        )
        if sys.stderr.isatty():
            print(file=sys.stderr)
        results.append(metrics)
        if args.html:
            html = args.html if len(modes) == 1 else args.html.replace(".html", f"_{mode}.html")
            with open(html, "w") as stream:
                stream.write(meshcat.StaticHtml())
            print(f"wrote {html}", file=sys.stderr)
        if args.plot:
            from vg_drake.buzzwire.figures import save_buzzwire_figures

            for path in save_buzzwire_figures(
                record, setup, args.plot, suffix=f"_{mode}" if len(modes) > 1 else ""
            ):
                print(f"wrote {path}", file=sys.stderr)
    width = max(len(key) for key in METRIC_ORDER)
    if len(results) == 1:
        for key in METRIC_ORDER:
            print(f"{key:<{width}}  {_shown(results[0][key])}")
    else:
        print(f"{'metric':<{width}}  " + "  ".join(f"{r['guides']:>12}" for r in results))
        for key in METRIC_ORDER[1:]:
            print(f"{key:<{width}}  " + "  ".join(f"{_shown(r[key]):>12}" for r in results))
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(results[0] if len(results) == 1 else results, stream, indent=2)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="vg-drake", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    buzzwire = commands.add_parser(
        "buzzwire",
        help="the paper's Buzz-Wire experiment (Sec. 4) with a simulated operator; prints its metrics",
    )
    buzzwire.add_argument("--guides", choices=["none", "admittance", "proxy"], help="default: the scenario's")
    buzzwire.add_argument("--compare", action="store_true", help="run none, admittance and proxy; one table")
    buzzwire.add_argument("--seed", type=int, help="the operator's seed (default: the scenario's)")
    buzzwire.add_argument("--scenario", metavar="FILE", help="scenario YAML (default: the built-in one)")
    buzzwire.add_argument("--wire", metavar="FILE", help="wire CSV (x,y,z in the wire's plane frame)")
    buzzwire.add_argument("--duration", type=float, help="simulated time [s]")
    buzzwire.add_argument("--json", metavar="FILE", help="also write the metrics to FILE")
    buzzwire.add_argument("--html", metavar="FILE", help="write a self-contained Meshcat replay")
    buzzwire.add_argument("--plot", metavar="DIR", help="write the figures (PNG) to DIR")
    buzzwire.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    buzzwire.add_argument(
        "--interactive",
        action="store_true",
        help="you are the operator: move the hand with Meshcat's sliders",
    )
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
    if args.duration is not None and args.duration <= 0:
        parser.error(f"--duration must be positive, got {args.duration!r}")
    if args.command == "buzzwire":
        try:
            return run_buzzwire_command(args)
        except ValueError as error:
            parser.exit(2, f"vg-drake buzzwire: {error}\n")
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
