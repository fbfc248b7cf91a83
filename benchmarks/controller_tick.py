"""Controller cost: one virtual-robot tick through Drake's System API at 1 kHz, the closed-loop real-time
factor of station + virtual robot, and Drake's DoDifferentialInverseKinematics on the same arm as the peer.

Prints a table and writes JSON (default ``benchmarks/results/controller_tick.json``). Run it as
``python benchmarks/controller_tick.py``; it pins BLAS to one thread, as the command line does.
Targets on the 2-core reference machine (issue #14): the velocity-level tick <= 25 us median and at most
half of one DoDifferentialInverseKinematics call measured in the same run; the closed loop (the
``vg-drake push`` diagram) >= 10x real time.
"""

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsParameters,
    DoDifferentialInverseKinematics,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.push import make_push_loop
from vg_drake.diagrams.station import StationConfig
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.guides.command import GuideCommand
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.models import add_arm_with_tool, tool_pose
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig


def timed_us(function, repeats: int) -> np.ndarray:
    samples = np.empty(repeats)
    for k in range(repeats):
        start = time.perf_counter()
        function(k)
        samples[k] = time.perf_counter() - start
    return samples * 1e6


def interleaved_medians(functions: dict, repeats: int, rounds: int) -> dict:
    """Times each function in ``rounds`` interleaved rounds (so a noisy spell of a shared machine hits all
    alike); returns per function the median of all samples and the best round's median [us]."""
    samples = {name: [] for name in functions}
    for _ in range(rounds):
        for name, function in functions.items():
            samples[name].append(timed_us(function, repeats // rounds))
    return {
        name: {
            "median_us": float(np.median(np.concatenate(rounds_))),
            "best_round_median_us": float(min(np.median(r) for r in rounds_)),
        }
        for name, rounds_ in samples.items()
    }


def virtual_robot_tick(level: str, force_filter: bool):
    """One periodic discrete update (the full law) of the virtual robot, state fed back each tick."""
    q0 = np.asarray(StationConfig().q0)
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(level=level, time_step=0.001, force_filter=force_filter),
        q0=q0,
        command=GuideCommand(X_WD=tool_pose("lwr4", q0)),
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, [0.05, 0.0, 0.0, 2.0, -1.0, 0.5])

    def tick(_):
        context.SetDiscreteState(robot.EvalUniquePeriodicDiscreteUpdate(context))

    for k in range(200):
        tick(k)
    return tick


def drake_diff_ik():
    """Drake's DoDifferentialInverseKinematics (a QP per call) for the same tool twist."""
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    context = plant.CreateDefaultContext()
    q0 = np.asarray(StationConfig().q0)
    plant.SetPositions(context, q0)
    parameters = DifferentialInverseKinematicsParameters(plant.num_positions(), plant.num_velocities())
    parameters.set_time_step(0.001)
    parameters.set_nominal_joint_position(q0)
    parameters.set_joint_velocity_limits((plant.GetVelocityLowerLimits(), plant.GetVelocityUpperLimits()))
    V = np.array([0.0, 0.0, 0.05, 0.1, -0.05, 0.02])

    def call(_):
        DoDifferentialInverseKinematics(plant, context, V, model.tool_frame, parameters)

    for k in range(50):
        call(k)
    return call


def closed_loop_realtime_factor(level: str, duration_s: float) -> float:
    """Station + virtual robot + scripted hand (the `vg-drake push` diagram) for ``duration_s``."""
    diagram = make_push_loop(level=level)
    simulator = Simulator(diagram)
    simulator.Initialize()
    load_compiled_kernels(diagram, simulator.get_context())
    start = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    return duration_s / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=10000, help="ticks timed per system")
    parser.add_argument("--rounds", type=int, default=10, help="interleaved rounds")
    parser.add_argument("--duration", type=float, default=10.0, help="closed-loop simulated time [s]")
    parser.add_argument("--json", default="benchmarks/results/controller_tick.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    ticks = interleaved_medians(
        {
            "velocity": virtual_robot_tick("velocity", False),
            "velocity_force_filter": virtual_robot_tick("velocity", True),
            "acceleration": virtual_robot_tick("acceleration", False),
            "drake_differential_ik": drake_diff_ik(),
        },
        args.repeats,
        args.rounds,
    )
    results = {
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": platform.python_version(),
        },
        "tick_us": ticks,
        "closed_loop_realtime_factor": {
            "velocity": closed_loop_realtime_factor("velocity", args.duration),
            "acceleration": closed_loop_realtime_factor("acceleration", args.duration),
        },
        "targets": {
            "tick_us_median_max": 25.0,
            "tick_over_differential_ik_max": 0.5,
            "closed_loop_realtime_factor_min": 10.0,
        },
        "tick_over_differential_ik": ticks["velocity"]["median_us"]
        / ticks["drake_differential_ik"]["median_us"],
    }
    for key, value in ticks.items():
        print(
            f"tick {key:>22}: {value['median_us']:7.1f} us median "
            f"(best round {value['best_round_median_us']:.1f} us)"
        )
    print(f"velocity tick / DiffIK: {results['tick_over_differential_ik']:.2f}")
    for key, value in results["closed_loop_realtime_factor"].items():
        print(f"closed loop real-time factor ({key:>12}): {value:6.2f} x")
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
