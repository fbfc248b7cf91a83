"""The paper's Fig. 1 without guides as an experiment (what ``vg-drake push`` runs): a scripted hand pushes
the ring tool towards the base, sideways, twists it and lets go, and the arm follows through the admittance
virtual robot (:func:`make_push_loop`); :func:`run_push` simulates it and measures the tracking between the
real and the virtual tool."""

import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram

from vg_drake.diagrams.admittance_loop import make_admittance_loop, make_scripted_wrench
from vg_drake.diagrams.station import StationConfig
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import VirtualRobotConfig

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


def make_push_loop(arm: str = "lwr4", level: str = "velocity", force_filter: bool = False) -> Diagram:
    """The diagram of `vg-drake push`: the Fig. 1 loop without guides (no stiffness, the start pose held
    as the command's pose), pushed by the default hand script (PUSH_TIMES, PUSH_WRENCHES)."""
    station_config = StationConfig(arm=arm)
    return make_admittance_loop(
        make_scripted_wrench(PUSH_TIMES, PUSH_WRENCHES),
        command=GuideCommand(X_WD=tool_pose(arm, station_config.q0), stiffness=AxisGains(0.0, 0.0)),
        station_config=station_config,
        robot_config=VirtualRobotConfig(arm=arm, level=level, force_filter=force_filter),
    )


def run_push(arm: str, level: str, duration_s: float, force_filter: bool, progress=None) -> dict:
    """Fig. 1 without guides: the scripted push moves the arm through the virtual robot; returns metrics.
    ``progress(t, duration_s)`` is called every 10 ms of simulated time."""
    diagram = make_push_loop(arm, level, force_filter)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    load_compiled_kernels(diagram, context)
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
        if progress is not None:
            progress(k * duration_s / steps, duration_s)
    wall = time.perf_counter() - wall_start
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
