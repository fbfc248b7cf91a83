"""A task's simulation, for any task: the simulated station, the controller (:func:`make_controller`) and a
hand, wired as the paper's Fig. 1, with C++ loggers of what a task's metrics read
(:func:`make_task_simulation`), and a runner that simulates it in chunks and returns the logs
(:func:`run_task_simulation`).

The logs, sampled every ``record_period_s``, are rows of: ``t`` [s]; ``p_T`` [m], ``R_WT`` (row-major, 9)
and ``V_WT`` ``[w; v]`` of the tool (the station's ``tool_motion``); ``wrench`` the hand's F_T_W ``[tau; f]``
[N m; N]; ``zone`` the guide selector's zone; ``s`` and ``s_dot`` the path proxy's position [m] and speed
[m/s]; ``q_v`` and ``v_v`` the commanded joint positions [rad] and velocities [rad/s].

:func:`task_metrics` computes what any path task's run has from them: ``completed`` (the tool reached the
path's end, within ``END_TOLERANCE_M`` of it along the path, in a zone where the proxy runs),
``completion_time_s``, ``capture_time_s`` (when the tool first entered such a zone), ``max_path_error_m``
and ``rms_path_error_m`` (the tool's distance from the path, in those zones from ``settle_s`` after the
capture on), ``operator_effort_Ns`` (the time
integral of the hand force's norm), ``zone_sequence`` (the policy's zone names in the order visited),
``sim_time_s``, ``wall_time_s`` and ``realtime_factor``.
"""

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from vg_drake.diagrams.controller import ControllerConfig, ControlTask, make_controller
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.diagrams.wiring import connect_operator, connect_station
from vg_drake.systems.sensor_faults import SensorFault
from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_R, MOTION_V

RECORD_PERIOD_S = 0.01
# The tool has reached the path's end within this [m] along it (a hand that pushes the tool to the end stops
# a little short of it: its force fades as it arrives).
END_TOLERANCE_M = 0.005


@dataclass
class TaskSimulation:
    """A built task simulation: the Diagram (named "task"; subsystems "station", "controller", "hand") and
    the names of its loggers by the signal they log."""

    diagram: Diagram
    loggers: dict[str, str]


def make_task_simulation(
    task: ControlTask,
    hand: LeafSystem,
    *,
    controller_config: ControllerConfig | None = None,
    sensor_faults: list[SensorFault] | None = None,
    record_period_s: float = RECORD_PERIOD_S,
) -> TaskSimulation:
    """The station (the task's arm at its start posture), the controller and ``hand`` (a system with a
    ``tool_motion`` input and an ``applied_wrench`` output: :class:`~vg_drake.systems.human.HumanOperator`,
    an interactive hand), with their loggers."""
    if not (np.isfinite(record_period_s) and record_period_s > 0):
        raise ValueError(f"record_period_s must be positive, got {record_period_s!r}")
    config = controller_config if controller_config is not None else ControllerConfig()
    builder = DiagramBuilder()
    station = builder.AddNamedSystem(
        "station", make_arm_station(StationConfig(arm=task.arm, q0=list(task.q0)))
    )
    controller = builder.AddNamedSystem("controller", make_controller(task, config))
    hand = builder.AddNamedSystem("hand", hand)
    connect_operator(builder, station, hand)
    connect_station(builder, station, controller, config.control_period_s, sensor_faults)
    sources = {
        "tool_motion": station.GetOutputPort("tool_motion"),
        "wrench": hand.GetOutputPort("applied_wrench"),
        "zone": controller.GetOutputPort("zone"),
        "s": controller.GetOutputPort("proxy_s"),
        "s_dot": controller.GetOutputPort("s_dot"),
        "desired_state": controller.GetOutputPort("desired_state"),
    }
    loggers = {}
    for name, port in sources.items():
        logger = LogVectorOutput(port, builder, record_period_s)
        logger.set_name(f"{name}_log")
        loggers[name] = logger.get_name()
    diagram = builder.Build()
    diagram.set_name("task")
    return TaskSimulation(diagram, loggers)


def run_task_simulation(
    simulation: TaskSimulation,
    duration_s: float,
    *,
    done: Callable[[dict], bool] | None = None,
    chunk_s: float = 0.1,
    realtime_rate: float | None = None,
) -> dict[str, np.ndarray]:
    """Simulates up to ``duration_s`` [s] and returns the logs (the module doc), with ``wall_time_s``.
    ``done(logs)``, called every ``chunk_s`` with the logs so far, ends the run early when it returns True.
    ``realtime_rate`` paces the simulation (1.0: real time)."""
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s must be positive, got {duration_s!r}")
    simulator = Simulator(simulation.diagram)
    if realtime_rate is not None:
        simulator.set_target_realtime_rate(realtime_rate)
    simulator.Initialize()
    load_compiled_kernels(simulation.diagram, simulator.get_context())
    start = time.perf_counter()
    t = 0.0
    while t < duration_s - 1e-9:
        t = min(t + chunk_s, duration_s)
        simulator.AdvanceTo(t)
        if done is not None and done(task_logs(simulation, simulator)):
            break
    logs = task_logs(simulation, simulator)
    logs["wall_time_s"] = np.array(time.perf_counter() - start)
    return logs


def task_logs(simulation: TaskSimulation, simulator: Simulator) -> dict[str, np.ndarray]:
    """The logs so far (the module doc)."""
    context = simulator.get_context()
    data = {
        name: simulation.diagram.GetSubsystemByName(logger).FindLog(context)
        for name, logger in simulation.loggers.items()
    }
    motion = data["tool_motion"].data().T
    desired = data["desired_state"].data().T
    n = desired.shape[1] // 2
    return {
        "t": data["tool_motion"].sample_times().copy(),
        "p_T": motion[:, MOTION_P].copy(),
        "R_WT": motion[:, MOTION_R].copy(),
        "V_WT": motion[:, MOTION_V].copy(),
        "wrench": data["wrench"].data().T.copy(),
        "zone": data["zone"].data()[0].astype(int),
        "s": data["s"].data()[0].copy(),
        "s_dot": data["s_dot"].data()[0].copy(),
        "q_v": desired[:, :n].copy(),
        "v_v": desired[:, n:].copy(),
    }


def path_progress(p_T: np.ndarray, path, s_guess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the tool's projection s on the path [m] and its distance from it [m] (the search warm
    started at ``s_guess``, the proxy's s of the same sample)."""
    projections = [path.project(p, s) for p, s in zip(p_T, s_guess, strict=True)]
    return np.array([q.s for q in projections]), np.array([q.distance_m for q in projections])


def task_metrics(logs: dict, policy, path, settle_s: float = 0.5) -> dict:
    """The metrics of the module doc from a run's logs, for its guide ``policy`` and ``path``."""
    t, zone, p_T = logs["t"], logs["zone"], logs["p_T"]
    on_path = np.array([policy.on_path(int(z)) for z in zone], dtype=bool)
    capture = float(t[np.argmax(on_path)]) if on_path.any() else None
    s_tool, distance = path_progress(p_T, path, logs["s"])
    done = np.flatnonzero(on_path & (s_tool >= path.length - END_TOLERANCE_M))
    errors = distance[on_path & (t >= (capture or 0.0) + settle_s)]
    sim_time, wall = (float(t[-1]) if len(t) else 0.0), float(logs["wall_time_s"])
    dt = float(np.mean(np.diff(t))) if len(t) > 1 else 0.0
    return {
        "completed": bool(done.size),
        "completion_time_s": float(t[done[0]]) if done.size else None,
        "capture_time_s": capture,
        "max_path_error_m": float(errors.max()) if errors.size else None,
        "rms_path_error_m": float(np.sqrt(np.mean(errors**2))) if errors.size else None,
        "operator_effort_Ns": float(np.sum(np.linalg.norm(logs["wrench"][:, 3:], axis=1)) * dt),
        "zone_sequence": [policy.zone_names[z] for k, z in enumerate(zone) if k == 0 or z != zone[k - 1]],
        "sim_time_s": sim_time,
        "wall_time_s": wall,
        "realtime_factor": sim_time / wall if wall > 0 else None,
    }
