"""Where a `vg-drake push` step goes: the push diagram (station, virtual robot, scripted hand) against
the same diagram built up part by part, timed in interleaved rounds (``--rounds``, the VM's speed drifts
by a quarter within minutes), per 1 ms step:

- ``plant_and_controller``: the station's MultibodyPlant and its position controller, Drake's C++
  systems only, holding the start posture;
- ``station``: the whole station (its Python hand-wrench applicator runs every step) with the scripted
  hand and a constant desired state; nothing reads the F/T sensor;
- ``station_and_ft``: the same with the F/T reading logged every step (Drake's C++ logger), as the
  virtual robot reads it;
- ``push_free_math``: the push wiring with a virtual robot that does no math (one periodic update that
  reads the F/T reading and keeps its state; ``wiring_floor.Block``): the floor of this diagram;
- ``push``: the push diagram itself (``vg_drake.diagrams.push.make_push_loop``, what ``vg-drake push`` runs);
- ``bare_plant``: the issue's yardstick, the LWR's plant alone (``report.bare_plant_simulator``), timed in
  the same rounds: every other part is also given as the median of its rounds' ratios to it.

10x real time, the issue's target for the push, is 100 us a step, or a step of at most 4 bare-plant steps
(issue #28). ``push_free_math`` is the floor of that target: the station as the issue allows it (its one
Python helper, which applies the hand's wrench and reads the F/T sensor) and a virtual robot with one
update and no math; the benchmark says whether the floor is above the target. Run as ``python
benchmarks/push_floor.py`` (``--rounds N``, ``--duration S`` per round, ``--json FILE``); writes JSON
(default benchmarks/results/push_floor.json).
"""

import argparse

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
from report import add_round_arguments, timed_against_bare_plant, write_report
from wiring_floor import PERIOD_S, Block

from vg_drake.diagrams.admittance_loop import make_scripted_wrench
from vg_drake.diagrams.push import PUSH_TIMES, PUSH_WRENCHES, make_push_loop
from vg_drake.diagrams.station import StationConfig, add_arm_plant, add_position_controller, make_arm_station
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.realtime import use_single_threaded_blas

TARGET_US = 100.0  # 10x real time
PARTS = ("plant_and_controller", "station", "station_and_ft", "push_free_math", "push")
TARGET_BARE_PLANT_STEPS = 4.0  # issue #28: 10x real time on the reference machine
FLOOR = "push_free_math"


def _holding(builder: DiagramBuilder, desired_state_input) -> None:
    config = StationConfig()
    source = builder.AddSystem(ConstantVectorSource(np.r_[config.q0, np.zeros(7)]))
    builder.Connect(source.get_output_port(), desired_state_input)


def _station(builder: DiagramBuilder):
    station = builder.AddSystem(make_arm_station(StationConfig()))
    hand = builder.AddSystem(make_scripted_wrench(PUSH_TIMES, PUSH_WRENCHES))
    builder.Connect(hand.get_output_port(), station.GetInputPort("applied_wrench"))
    return station


def build(part: str):
    """The diagram of ``part`` (the module doc's list)."""
    if part == "push":
        return make_push_loop()
    builder = DiagramBuilder()
    if part == "plant_and_controller":
        config = StationConfig()
        plant, _, _ = add_arm_plant(builder, config)
        torque, desired_state = add_position_controller(builder, plant, config)
        builder.Connect(torque, plant.get_actuation_input_port())
        _holding(builder, desired_state)
    elif part in ("station", "station_and_ft"):
        station = _station(builder)
        _holding(builder, station.GetInputPort("desired_state"))
        if part == "station_and_ft":
            LogVectorOutput(station.GetOutputPort("measured_wrench"), builder, PERIOD_S)
    elif part == "push_free_math":
        station = _station(builder)
        robot = builder.AddSystem(Block({"measured_wrench": 6}, {}, state_output=14))
        builder.Connect(station.GetOutputPort("measured_wrench"), robot.GetInputPort("measured_wrench"))
        builder.Connect(robot.GetOutputPort("state"), station.GetInputPort("desired_state"))
    else:
        raise ValueError(f"part must be one of {PARTS}, got {part!r}")
    return builder.Build()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    add_round_arguments(parser, "push_floor")
    args = parser.parse_args()
    use_single_threaded_blas()
    simulators = {}
    for part in PARTS:
        simulator = Simulator(build(part))
        simulator.Initialize()
        load_compiled_kernels(simulator.get_system(), simulator.get_context())
        simulator.AdvanceTo(0.05)
        simulators[part] = simulator
    # Every part runs its rounds back to back within the push script.
    duration_s = min(args.duration, (PUSH_TIMES[-1] - 0.05) / args.rounds)
    results = timed_against_bare_plant(simulators, args.rounds, duration_s, PERIOD_S)
    for row in results.values():
        row["median_realtime_factor"] = 1e3 / row["median_us_per_step"]
    for part, row in results.items():
        print(
            f"{part:>22}: {row['median_us_per_step']:6.1f} us a step median, "
            f"best {row['best_us_per_step']:6.1f} ({row['median_realtime_factor']:.2f}x real time), "
            f"{row['bare_plant_steps']:.1f} bare-plant steps"
        )
    floor = results[FLOOR]["bare_plant_steps"]
    verdict = "above" if floor > TARGET_BARE_PLANT_STEPS else "within"
    print(
        f"10x real time is {TARGET_US:.0f} us a step, or {TARGET_BARE_PLANT_STEPS:g} bare-plant steps; "
        f"the floor ({FLOOR}) is {floor:.1f}: {verdict} the target"
    )
    write_report(
        args.json,
        {
            "rounds": args.rounds,
            "duration_s_per_round": duration_s,
            "target_us_per_step": TARGET_US,
            "target_bare_plant_steps": TARGET_BARE_PLANT_STEPS,
            "floor_part": FLOOR,
            "parts": results,
        },
    )


if __name__ == "__main__":
    main()
