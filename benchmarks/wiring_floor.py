"""The floor of a Buzz-Wire step for a given wiring: the real arm station (plant, position controller, its
sensing systems) with the four other Fig. 1 blocks as Python LeafSystems that do no math at all, each with
one periodic update and the outputs the wiring gives it, connected as in the Buzz-Wire diagram.

Two wirings are timed, interleaved (``--rounds``):

- ``separate``: the ports the Buzz-Wire diagram connected before the compiled core (the virtual robot's
  X_WV, V_WV, wrench_W and J_pinv; the proxy's X_WP, V_WP, A_WP, s and its ``active`` input from the
  selector's ``on_path``; the operator on the station's X_WT and V_WT);
- ``packed``: one packed vector output per block (the virtual robot's tool state, the proxy's state, the
  selector's guide, the operator on the station's ``tool_motion``), the least a block-per-system diagram
  needs, and what the Buzz-Wire diagram connects now.

What a wiring costs per 1 ms step with free math bounds what the real diagram can reach: 5x real time is
200 us a step for everything. Run as ``python benchmarks/wiring_floor.py``; writes JSON (default
benchmarks/results/wiring_floor.json).
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from vg_drake.diagrams.station import DEFAULT_Q0, StationConfig, make_arm_station
from vg_drake.realtime import use_single_threaded_blas

PERIOD_S = 0.001


class Block(LeafSystem):
    """A block with free math: a periodic update that reads its inputs and writes its state unchanged, and
    outputs that read nothing and write fixed values (vector outputs; pose outputs as RigidTransform)."""

    def __init__(self, inputs: dict, vector_outputs: dict, pose_outputs: tuple = (), state_output: int = 0):
        super().__init__()
        self._inputs = []
        for name, size in inputs.items():
            port = (
                self.DeclareAbstractInputPort(name, AbstractValue.Make(RigidTransform()))
                if size == "pose"
                else self.DeclareVectorInputPort(name, size)
            )
            self._inputs.append(port)
        self._state = self.DeclareDiscreteState(np.r_[DEFAULT_Q0, np.zeros(7)][: state_output or 1])
        self.DeclarePeriodicDiscreteUpdateEvent(PERIOD_S, 0.0, self._update)
        if state_output:
            self.DeclareStateOutputPort("state", self._state)
        for name, size in vector_outputs.items():
            value = np.zeros(size)
            self.DeclareVectorOutputPort(
                name,
                size,
                lambda context, output, value=value: output.SetFromVector(value),
                {self.xd_ticket()},
            )
        for name in pose_outputs:
            self.DeclareAbstractOutputPort(
                name,
                lambda: AbstractValue.Make(RigidTransform()),
                lambda context, output: output.set_value(RigidTransform()),
                {self.xd_ticket()},
            )

    def _update(self, context, discrete_state) -> None:
        for port in self._inputs:
            if port.HasValue(context):
                port.Eval(context)
        discrete_state.set_value(self._state, context.get_discrete_state(self._state).value())


def build(wiring: str):
    builder = DiagramBuilder()
    station = builder.AddSystem(make_arm_station(StationConfig()))
    if wiring == "separate":
        human = builder.AddSystem(Block({"X_WT": "pose", "V_WT": 6}, {"applied_wrench": 6}))
        builder.Connect(station.GetOutputPort("X_WT"), human.GetInputPort("X_WT"))
        builder.Connect(station.GetOutputPort("V_WT"), human.GetInputPort("V_WT"))
        robot = builder.AddSystem(
            Block(
                {"measured_wrench": 6, "guide": 1},
                {"V_WV": 6, "wrench_W": 6, "J_pinv": 42},
                pose_outputs=("X_WV",),
                state_output=14,
            )
        )
        selector = builder.AddSystem(
            Block(
                {
                    "X_WV": "pose",
                    "wrench": 6,
                    "V_WV": 6,
                    "proxy_X_WP": "pose",
                    "proxy_V_WP": 6,
                    "proxy_A_WP": 6,
                    "proxy_s": 1,
                },
                {"on_path": 1, "guide": 1},
            )
        )
        proxy = builder.AddSystem(
            Block({"wrench": 6, "J_pinv": 42, "active": 1}, {"V_WP": 6, "A_WP": 6, "s": 1}, ("X_WP",))
        )
        for source, target in (("X_WV", "X_WV"), ("wrench_W", "wrench"), ("V_WV", "V_WV")):
            builder.Connect(robot.GetOutputPort(source), selector.GetInputPort(target))
        builder.Connect(robot.GetOutputPort("wrench_W"), proxy.GetInputPort("wrench"))
        builder.Connect(robot.GetOutputPort("J_pinv"), proxy.GetInputPort("J_pinv"))
        builder.Connect(selector.GetOutputPort("on_path"), proxy.GetInputPort("active"))
        builder.Connect(selector.GetOutputPort("guide"), robot.GetInputPort("guide"))
        for name in ("X_WP", "V_WP", "A_WP", "s"):
            builder.Connect(proxy.GetOutputPort(name), selector.GetInputPort(f"proxy_{name}"))
    else:
        human = builder.AddSystem(Block({"tool_motion": 18}, {"applied_wrench": 6}))
        builder.Connect(station.GetOutputPort("tool_motion"), human.GetInputPort("tool_motion"))
        robot = builder.AddSystem(Block({"measured_wrench": 6, "guide": 1}, {"tool": 66}, state_output=14))
        selector = builder.AddSystem(Block({"tool": 66, "proxy": 25}, {"guide": 1}))
        proxy = builder.AddSystem(Block({"tool": 66, "guide": 1}, {"proxy": 25}))
        builder.Connect(robot.GetOutputPort("tool"), selector.GetInputPort("tool"))
        builder.Connect(robot.GetOutputPort("tool"), proxy.GetInputPort("tool"))
        builder.Connect(proxy.GetOutputPort("proxy"), selector.GetInputPort("proxy"))
        builder.Connect(selector.GetOutputPort("guide"), robot.GetInputPort("guide"))
        builder.Connect(selector.GetOutputPort("guide"), proxy.GetInputPort("guide"))
    builder.Connect(human.GetOutputPort("applied_wrench"), station.GetInputPort("applied_wrench"))
    builder.Connect(station.GetOutputPort("measured_wrench"), robot.GetInputPort("measured_wrench"))
    builder.Connect(robot.GetOutputPort("state"), station.GetInputPort("desired_state"))
    return builder.Build()


def us_per_step(wiring: str, duration_s: float) -> float:
    simulator = Simulator(build(wiring))
    simulator.Initialize()
    simulator.AdvanceTo(0.05)
    start = time.perf_counter()
    simulator.AdvanceTo(0.05 + duration_s)
    return 1e6 * (time.perf_counter() - start) / (duration_s / PERIOD_S)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", default="benchmarks/results/wiring_floor.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    samples = {"separate": [], "packed": []}
    for _ in range(args.rounds):
        for wiring in samples:
            samples[wiring].append(us_per_step(wiring, args.duration))
    results = {
        wiring: {"us_per_step": values, "median_us": float(np.median(values))}
        for wiring, values in samples.items()
    }
    for wiring, value in results.items():
        median = value["median_us"]
        print(
            f"{wiring:>8} wiring, free math: {median:6.1f} us per step (rounds: "
            f"{', '.join(f'{v:.1f}' for v in value['us_per_step'])}), at best {1000 / median:.2f}x real time"
        )
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
