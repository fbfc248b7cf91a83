"""Where a Buzz-Wire run's time goes: the exclusive wall time per control step of each Python callback of
the default scenario's systems (and of the path evaluations they call), for ``--duration`` seconds
(default 6: zones A, B and C).

Each listed function is wrapped with a timer that subtracts the time of the listed functions it calls, so
a row is that function's own time, including the C++ work of the ports it evaluates that are not listed
(the plant's sampled outputs, the framework). The rest (the plant's step, the position controller, the
framework between callbacks) is printed last, and the station alone with constant inputs (the floor of a
step) before the run. The wrappers add about 1 us per call.

Run as ``python benchmarks/profile_buzzwire.py`` (``--duration S``, ``--guides MODE``, ``--json FILE``);
writes JSON (default benchmarks/results/profile_buzzwire.json).
"""

import argparse
import time
from collections import Counter, defaultdict

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from report import write_report

from vg_drake.diagrams.station import DEFAULT_Q0, StationConfig, make_arm_station
from vg_drake.paths import rbf_path as path
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.systems import (
    guide_selector,
    human,
    path_proxy,
    tool_interface,
    virtual_robot,
)
from vg_drake.tasks.buzzwire import diagram as buzzwire
from vg_drake.tasks.buzzwire import recorder
from vg_drake.tasks.buzzwire import zones as policy
from vg_drake.tasks.buzzwire.scenario import load_scenario

TIMED = [
    (
        virtual_robot.AdmittanceVirtualRobot,
        (
            "_discrete_update",
            "_watch_arm",
            "_calc_kinematics",
            "_calc_spatial_velocity",
            "_calc_pose",
            "_wrench_W",
            "_guide",
            "_calc_virtual_tool",
        ),
    ),
    (guide_selector.GuideSelector, ("_update", "_calc_command", "_tool", "_proxy")),
    (policy.BuzzWirePolicy, ("command_into", "next_zone")),
    (path_proxy.PathProxy, ("_discrete_update", "_calc_control", "_calc_point", "_calc_proxy_state")),
    (human.HumanOperator, ("_update",)),
    (
        tool_interface.ToolInterface,
        ("_calc_spatial_forces", "_calc_reading", "_calc_motion", "_calc_pose", "_calc_velocity"),
    ),
    (recorder.BuzzWireRecorder, ("_sample",)),
    (path.RbfPath, ("point", "project", "packed_point")),
]


class ExclusiveTimer:
    """Wraps methods so that each accumulates its own time, less that of the wrapped methods it calls."""

    def __init__(self):
        self.seconds = defaultdict(float)
        self.calls = Counter()
        self._children = []  # per active call: the time spent in wrapped callees

    def wrap(self, owner, name: str) -> None:
        function = getattr(owner, name)
        key = f"{owner.__name__}.{name}"

        def timed(*args, **kwargs):
            self._children.append(0.0)
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                self.seconds[key] += elapsed - self._children.pop()
                self.calls[key] += 1
                if self._children:
                    self._children[-1] += elapsed

        setattr(owner, name, timed)


def station_alone_us_per_step(duration_s: float = 2.0) -> float:
    """The arm station (plant, position controller, the hand wrench's applicator) driven by constant
    inputs, no sensor output read: the floor of a Buzz-Wire step [us]."""
    builder = DiagramBuilder()
    station = builder.AddSystem(make_arm_station(StationConfig()))
    desired = builder.AddSystem(ConstantVectorSource(np.r_[DEFAULT_Q0, np.zeros(7)]))
    wrench = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(desired.get_output_port(), station.GetInputPort("desired_state"))
    builder.Connect(wrench.get_output_port(), station.GetInputPort("applied_wrench"))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    return 1e6 * (time.perf_counter() - start) / (duration_s / StationConfig.time_step)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--guides", default="proxy", choices=("none", "admittance", "proxy"))
    parser.add_argument("--json", default="benchmarks/results/profile_buzzwire.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    station_us = min(station_alone_us_per_step() for _ in range(3))  # the best of 3 (the first is cold)
    # A short run first, so that loading the compiled kernels from numba's cache is not counted.
    buzzwire.run_buzzwire(load_scenario(duration_s=0.2, guides=args.guides))
    timer = ExclusiveTimer()
    for owner, names in TIMED:
        for name in names:
            timer.wrap(owner, name)
    metrics, _, _ = buzzwire.run_buzzwire(load_scenario(duration_s=args.duration, guides=args.guides))
    steps = args.duration / StationConfig.time_step
    per_step = 1e6 * metrics["wall_time_s"] / steps
    rows = sorted(timer.seconds, key=timer.seconds.get, reverse=True)
    print(f"{args.guides}, {args.duration:g} s: {per_step:.0f} us per step in all (instrumented)")
    results = {}
    for key in rows:
        us, calls = 1e6 * timer.seconds[key] / steps, timer.calls[key] / steps
        results[key] = {"us_per_step": us, "calls_per_step": calls}
        print(f"  {key:46s} {us:7.1f} us per step ({calls:.2f} calls)")
    rest = per_step - sum(entry["us_per_step"] for entry in results.values())
    print(f"  {'the rest (plant, controller, framework)':46s} {rest:7.1f} us per step")
    print(f"the station alone (constant inputs, no sensor read): {station_us:.1f} us per step")
    report = {
        "guides": args.guides,
        "duration_s": args.duration,
        "us_per_step": per_step,
        "callbacks": results,
        "rest_us_per_step": rest,
        "station_alone_us_per_step": station_us,
    }
    write_report(args.json, report)


if __name__ == "__main__":
    main()
