"""The floor of a Buzz-Wire step for a given wiring: the real arm station (plant, position controller, its
sensing systems) with the four other Fig. 1 blocks as Python LeafSystems that do no math at all, each with
one periodic update and the outputs the wiring gives it, connected as in the Buzz-Wire diagram.

Three wirings are timed in interleaved rounds (``--rounds``, ``--duration`` per round), with the issue's
yardstick, the bare plant (``report.bare_plant_simulator``), in the same rounds:

- ``separate``: the ports the Buzz-Wire diagram connected before the compiled core (the virtual robot's
  X_WV, V_WV, wrench_W and J_pinv; the proxy's X_WP, V_WP, A_WP, s and its ``active`` input from the
  selector's ``on_path``; the operator on the station's X_WT and V_WT);
- ``packed``: one packed vector output per block (the virtual robot's tool state, the proxy's state, the
  selector's guide, the operator on the station's ``tool_motion``), the least a block-per-system diagram
  needs with computed outputs, and what the Buzz-Wire diagram connects now;
- ``state_outputs``: the same ports, each a state output port of its block (Drake copies the state: no
  Python call to read it), so a step runs one Python update per block and the station's Python helper
  alone: the least Python a block-per-system diagram can run (a tick's delay on every port, which the
  issue does not allow everywhere, so a floor no real wiring goes below).

What a wiring costs per 1 ms step with free math bounds what the real diagram can reach: 5x real time is
200 us a step for everything, or 12 bare-plant steps (issue #28); each wiring is also given as the median
of its rounds' ratios to the bare plant. Run as ``python benchmarks/wiring_floor.py``; writes JSON
(default benchmarks/results/wiring_floor.json).
"""

import argparse

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from report import add_round_arguments, timed_against_bare_plant, write_report

from vg_drake.diagrams.station import DEFAULT_Q0, StationConfig, make_arm_station
from vg_drake.realtime import use_single_threaded_blas

PERIOD_S = 0.001
WIRINGS = ("separate", "packed", "state_outputs")
TARGET_BARE_PLANT_STEPS = 12.0  # issue #28: 5x real time on the reference machine


class Block(LeafSystem):
    """A block with free math: a periodic update that reads its inputs and writes its state unchanged, and
    outputs that read nothing and write fixed values (vector outputs; pose outputs as RigidTransform). With
    ``state_outputs`` the vector outputs are state output ports of state groups of their size (zeros)."""

    def __init__(
        self,
        inputs: dict,
        vector_outputs: dict,
        pose_outputs: tuple = (),
        state_output: int = 0,
        state_outputs: bool = False,
    ):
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
            if state_outputs:
                self.DeclareStateOutputPort(name, self.DeclareDiscreteState(size))
                continue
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
    elif wiring in ("packed", "state_outputs"):
        held = wiring == "state_outputs"
        human = builder.AddSystem(Block({"tool_motion": 18}, {"applied_wrench": 6}, state_outputs=held))
        builder.Connect(station.GetOutputPort("tool_motion"), human.GetInputPort("tool_motion"))
        robot = builder.AddSystem(
            Block({"measured_wrench": 6, "guide": 1}, {"tool": 66}, state_output=14, state_outputs=held)
        )
        selector = builder.AddSystem(Block({"tool": 66, "proxy": 25}, {"guide": 1}, state_outputs=held))
        proxy = builder.AddSystem(Block({"tool": 66, "guide": 1}, {"proxy": 25}, state_outputs=held))
        builder.Connect(robot.GetOutputPort("tool"), selector.GetInputPort("tool"))
        builder.Connect(robot.GetOutputPort("tool"), proxy.GetInputPort("tool"))
        builder.Connect(proxy.GetOutputPort("proxy"), selector.GetInputPort("proxy"))
        builder.Connect(selector.GetOutputPort("guide"), robot.GetInputPort("guide"))
        builder.Connect(selector.GetOutputPort("guide"), proxy.GetInputPort("guide"))
    else:
        raise ValueError(f"wiring must be one of {WIRINGS}, got {wiring!r}")
    builder.Connect(human.GetOutputPort("applied_wrench"), station.GetInputPort("applied_wrench"))
    builder.Connect(station.GetOutputPort("measured_wrench"), robot.GetInputPort("measured_wrench"))
    builder.Connect(robot.GetOutputPort("state"), station.GetInputPort("desired_state"))
    return builder.Build()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    add_round_arguments(parser, "wiring_floor")
    args = parser.parse_args()
    use_single_threaded_blas()
    simulators = {}
    for wiring in WIRINGS:
        simulators[wiring] = Simulator(build(wiring))
        simulators[wiring].Initialize()
        simulators[wiring].AdvanceTo(0.05)
    results = timed_against_bare_plant(simulators, args.rounds, args.duration, PERIOD_S)
    for name, row in results.items():
        print(
            f"{name:>14}: {row['median_us_per_step']:6.1f} us a step median "
            f"(best {row['best_us_per_step']:.1f}), {row['bare_plant_steps']:.1f} bare-plant steps"
        )
    least = results["state_outputs"]["bare_plant_steps"]
    print(
        f"a step of {TARGET_BARE_PLANT_STEPS:g} bare-plant steps leaves "
        f"{TARGET_BARE_PLANT_STEPS - least:.1f} for all the math over the least Python wiring"
    )
    write_report(
        args.json,
        {
            "rounds": args.rounds,
            "duration_s_per_round": args.duration,
            "target_bare_plant_steps": TARGET_BARE_PLANT_STEPS,
            "wirings": results,
        },
    )


if __name__ == "__main__":
    main()
