"""The floor a Python LeafSystem design sets at 1 kHz: the framework's cost of a trivial Python callback,
the number of Python callbacks a Buzz-Wire step runs, and how much slower the same code runs inside the
loop than alone.

- Framework: chains of 1, 5 and 10 Python systems (an output that copies its 6-vector input, or a periodic
  update that stores it) between a constant source and a 1 kHz logger, 2 s; the cost per system per step
  beyond the bare chain.
- Callbacks: every call of a function that the framework calls back in the Buzz-Wire systems (calc and
  update methods, lambdas) during one second of zone C, per step.
- In the loop: the F/T sensor's tool-load compensation math, run once per step inside the sensor's
  callback during a run, against the same math in a tight loop, and in a loop that reads 4 MiB of other
  data between calls (evicting the core's L2 cache, as the rest of a step does).

Run as ``python benchmarks/python_floor.py`` (``--json FILE``); writes JSON (default
benchmarks/results/python_floor.json).
"""

import argparse
import sys
import time
import timeit
from collections import Counter
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
from report import write_report

from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.tool_load import ToolInertia, tool_load_wrench_S
from vg_drake.systems import tool_interface
from vg_drake.tasks.buzzwire.diagram import make_buzzwire, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario


class _Copy(LeafSystem):
    def __init__(self):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", 6)
        self.DeclareVectorOutputPort(
            "y", 6, lambda context, output: output.SetFromVector(self._u.Eval(context))
        )


class _Store(LeafSystem):
    def __init__(self):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", 6)
        state = self.DeclareDiscreteState(6)
        self.DeclarePeriodicDiscreteUpdateEvent(0.001, 0.0, lambda c, d: d.set_value(0, self._u.Eval(c)))
        self.DeclareStateOutputPort("y", state)


def _chain_us_per_step(kind, count: int) -> float:
    builder = DiagramBuilder()
    port = builder.AddSystem(ConstantVectorSource(np.ones(6))).get_output_port()
    for _ in range(count):
        system = builder.AddSystem(kind())
        builder.Connect(port, system.get_input_port())
        port = system.get_output_port()
    LogVectorOutput(port, builder, 0.001)
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(2.0)
    return 1e6 * (time.perf_counter() - start) / 2000


def framework_cost() -> dict:
    """us per Python system per step, for 1, 5 and 10 systems, each kind (best of 3)."""
    bare = min(_chain_us_per_step(_Copy, 0) for _ in range(3))
    result = {}
    for kind, name in ((_Copy, "output calc"), (_Store, "discrete update")):
        for count in (1, 5, 10):
            best = min(_chain_us_per_step(kind, count) for _ in range(3))
            result[f"{name}, {count} systems"] = (best - bare) / count
    return result


def callbacks_per_step() -> tuple[float, dict]:
    """The Python callbacks of the Buzz-Wire systems per step in one second of zone C (3.2-4.2 s)."""
    diagram, _, _ = make_buzzwire(load_scenario(duration_s=5.0))
    simulator = Simulator(diagram)
    simulator.Initialize()
    simulator.AdvanceTo(3.2)
    counts = Counter()

    def count(frame, event, _):
        code = frame.f_code
        if event == "call" and ("/systems/" in code.co_filename or "/diagrams/" in code.co_filename):
            if (
                code.co_name.startswith(("_calc", "_update", "_discrete", "_sample"))
                or code.co_name == "<lambda>"
            ):
                counts[f"{Path(code.co_filename).name}:{code.co_firstlineno} {code.co_name}"] += 1

    sys.setprofile(count)
    simulator.AdvanceTo(4.2)
    sys.setprofile(None)
    per_step = {name: calls / 1000 for name, calls in counts.most_common()}
    return sum(per_step.values()), per_step


def _with_caches_evicted(math, calls: int = 3000) -> float:
    """The mean cost [us] of ``math()`` when 4 MiB of other data (twice a core's L2 cache here) is read
    between calls, as the rest of a control step reads its contexts and objects between the callbacks."""
    other_data = np.ones(4 * 2**20 // 8)
    spent = 0.0
    for _ in range(calls):
        other_data.sum()
        start = time.perf_counter()
        math()
        spent += time.perf_counter() - start
    return 1e6 * spent / calls


def in_loop_slowdown() -> tuple[float, float, float]:
    """The tool-load compensation's cost [us] alone (tight loop), alone with the caches evicted between
    calls, and inside a 3 s Buzz-Wire run."""
    tool = ToolInertia(0.5, np.array([0.0, 0.0, 0.05]), 0.001 * np.eye(3))
    rng = np.random.default_rng(0)
    J, v, bias, gravity = rng.random((6, 7)), rng.random(7), rng.random(6), np.array([0.0, 0.0, -9.81])

    def math_of_the_sensor():
        A = J @ v + bias
        return tool_load_wrench_S(tool, np.eye(3), gravity, J[:3] @ v, A[:3], A[3:])

    alone = min(timeit.repeat(math_of_the_sensor, number=3000, repeat=3)) / 3000 * 1e6
    evicted = min(_with_caches_evicted(math_of_the_sensor) for _ in range(3))
    spent = [0.0, 0]
    original = tool_interface.ToolInterface._calc_reading

    def timed(self, context, output):
        start = time.perf_counter()
        math_of_the_sensor()
        spent[0] += time.perf_counter() - start
        spent[1] += 1
        original(self, context, output)

    tool_interface.ToolInterface._calc_reading = timed
    try:
        run_buzzwire(load_scenario(duration_s=3.0))
    finally:
        tool_interface.ToolInterface._calc_reading = original
    return alone, evicted, 1e6 * spent[0] / spent[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--json", default="benchmarks/results/python_floor.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    framework = framework_cost()
    print("framework cost of a trivial Python system, per step:")
    for name, us in framework.items():
        print(f"  {name:28s} {us:5.2f} us")
    total, callbacks = callbacks_per_step()
    print(f"Python callbacks per Buzz-Wire step (zone C): {total:.1f}")
    for name, calls in callbacks.items():
        print(f"  {calls:5.2f}  {name}")
    alone, evicted, in_loop = in_loop_slowdown()
    print(
        f"tool-load math: {alone:.1f} us alone, {evicted:.1f} us with the caches evicted between calls, "
        f"{in_loop:.1f} us inside the loop ({in_loop / alone:.1f}x)"
    )
    report = {
        "framework_us_per_system_step": framework,
        "callbacks_per_step": total,
        "callbacks": callbacks,
        "tool_load_us_alone": alone,
        "tool_load_us_caches_evicted": evicted,
        "tool_load_us_in_loop": in_loop,
    }
    write_report(args.json, report)


if __name__ == "__main__":
    main()
