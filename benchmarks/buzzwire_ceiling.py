"""The fastest the Buzz-Wire diagram can run as it is built: the real-time factor of the default run when
every Python callback's own work is free, against the real one.

Method (record and replay). Every calc and update callback that the project's LeafSystems declare (output
ports, cache entries, discrete updates, lambdas included) is wrapped before the diagram is built. A first
run records, for each call, the value it produced and the ports (input, output, cache) it evaluated
itself, in order. A second run of the same scenario replays: each callback evaluates the same ports in
the same order (so the plant, its C++ sensor outputs and the framework do all the work they did), then
writes the recorded value instead of computing it. What the replay costs is the floor the diagram's
design sets (Drake's step, the framework's Python callbacks, the port traffic); the rest of the real run
is the Python math. The replay must be the same run: on every 50th call of each callback, the values it
reads (the plant's state, accelerations and reaction forces among them, computed live by the plant) are
compared with the recorded ones, bitwise, and the benchmark fails if one differs. The recorder's 100 Hz
sampling is not wrapped (the run's metrics need it). The replay's own bookkeeping (a list look-up per
call) is counted in the floor, so the ceiling it gives is a little low.

The real run and the replay are timed alongside the bare plant (``report.BarePlantAlongside``: 200 of its
steps after every 0.1 s chunk, left out of the run's time), so both are also given in bare-plant steps,
the measure of issue #28's target (a step of at most 12): what the target leaves over the replay's figure
is what all the Python math may take.

Run as ``python benchmarks/buzzwire_ceiling.py`` (``--duration S``, default the default run's 25 s;
``--json FILE``); it takes about three times the default run. Prints the per-step times and real-time
factors; writes JSON (default benchmarks/results/buzzwire_ceiling.json).
"""

import argparse
import sys
from collections import Counter, defaultdict

import numpy as np
from pydrake.systems.framework import CacheEntry, CacheIndex, InputPort, LeafSystem, OutputPort, ValueProducer
from report import BarePlantAlongside, write_report

from vg_drake.diagrams.station import StationConfig
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.tasks.buzzwire.diagram import CHUNK_S, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

TARGET = 3.0
TARGET_BARE_PLANT_STEPS = 12.0  # issue #28: 5x real time on the reference machine
CHECK_EVERY = 50  # the values a callback read are compared in the replay on every this-many-th call
_PORT_KINDS = (InputPort, OutputPort, CacheEntry)
_EVALUATIONS = [(InputPort, "Eval"), (InputPort, "HasValue"), (OutputPort, "Eval"), (CacheEntry, "Eval")]


class RecordReplay:
    """Wraps the callbacks of the LeafSystems built after :meth:`install` so that each call records its
    value and the ports it evaluated, or replays them (see the module doc)."""

    def __init__(self):
        self.replaying = False
        self._recorded: dict[int, list] = {}  # callback number -> its calls (time, value, evaluations)
        self._next: Counter = Counter()  # callback number -> its next call to replay
        self._ports: dict[int, dict] = defaultdict(dict)  # callback number -> the replayed ports
        self._active: list[tuple] = []  # per callback being recorded: (its evaluations, whether checked)
        self._originals = {(owner, name): getattr(owner, name) for owner, name in _EVALUATIONS}
        self._owners: dict[int, LeafSystem] = {}  # callback number -> the system that declared it
        self._unowned: list[int] = []  # cache-entry callbacks made, their DeclareCacheEntry to come
        self.callbacks = 0
        self.checked = 0  # replayed evaluations whose value was compared with the recorded one

    def start(self, replaying: bool) -> None:
        """Call before building the diagram: the callbacks of each build are numbered in their order of
        declaration, so those of the replayed build meet the recorded values of their twins."""
        self.replaying = replaying
        if not replaying:
            self._recorded.clear()
        self._next.clear()
        self._ports.clear()
        self.callbacks = 0

    # -- wrapping ---------------------------------------------------------------------------------

    def install(self) -> None:
        """Patches the evaluation methods, LeafSystem's declarations and ValueProducer where the project
        imported it (call before any system is built)."""
        for (owner, name), original in self._originals.items():
            setattr(owner, name, self._evaluation(original))
        for name, index, kind in (
            ("DeclareVectorOutputPort", 2, "vector"),
            ("DeclareAbstractOutputPort", 2, "abstract"),
            ("DeclarePeriodicDiscreteUpdateEvent", 2, "discrete"),
        ):
            setattr(LeafSystem, name, self._declaration(getattr(LeafSystem, name), index, kind))
        declare_cache_entry = LeafSystem.DeclareCacheEntry

        def cache_entry_declaration(system, *args, **kwargs):
            self._owners.update((key, system) for key in self._unowned)
            self._unowned.clear()
            return declare_cache_entry(system, *args, **kwargs)

        LeafSystem.DeclareCacheEntry = cache_entry_declaration
        for module in [m for n, m in sys.modules.items() if n.startswith("vg_drake")]:
            if getattr(module, "ValueProducer", None) is ValueProducer:
                module.ValueProducer = self._value_producer

    def _value_producer(self, *, allocate, calc):
        self._unowned.append(self.callbacks)
        return ValueProducer(allocate=allocate, calc=self._callback(calc, "abstract"))

    def _declaration(self, declare, index, kind):
        def declaration(system, *args, **kwargs):
            self._owners[self.callbacks] = system
            args = list(args)
            if len(args) > index:
                args[index] = self._callback(args[index], kind)
            elif "calc" in kwargs:
                kwargs["calc"] = self._callback(kwargs["calc"], kind)
            return declare(system, *args, **kwargs)

        return declaration

    def _evaluation(self, original):
        def evaluation(port, context):
            value = original(port, context)
            if self._active:
                made, checked = self._active[-1]
                kind_of_port = next(kind for kind in _PORT_KINDS if isinstance(port, kind))
                index = port.cache_index() if kind_of_port is CacheEntry else port.get_index()
                made.append((original, kind_of_port, int(index), _fingerprint(value) if checked else None))
            return value

        return evaluation

    def _callback(self, calc, kind):
        key = self.callbacks
        self.callbacks += 1
        snapshot, restore = _SNAPSHOT[kind], _RESTORE[kind]

        def callback(context, out):
            calls = self._recorded.setdefault(key, [])
            if self.replaying:
                # The calls come in the recorded order; each checks its time stamp.
                t, values, evaluations = calls[self._next[key]]
                self._next[key] += 1
                if t != context.get_time():
                    raise RuntimeError(f"callback {key} replayed at t={context.get_time()}, recorded at {t}")
                ports = self._ports[key]
                for evaluate, kind_of_port, index, recorded in evaluations:
                    port = ports.get((kind_of_port, index))
                    if port is None:
                        port = ports[kind_of_port, index] = _port(self._owners[key], kind_of_port, index)
                    value = evaluate(port, context)
                    if recorded is not None:
                        self._check(key, t, recorded, _fingerprint(value))
                restore(out, values)
                return
            self._active.append(([], len(calls) % CHECK_EVERY == 0))
            try:
                calc(context, out)
            finally:
                made, _ = self._active.pop()
            calls.append((context.get_time(), snapshot(out), made))

        return callback

    def _check(self, key: int, t: float, recorded, live) -> None:
        if live is None or not np.array_equal(recorded, live):
            raise SystemExit(f"callback {key} read another value at t={t} in the replay: the method failed")
        self.checked += 1


def _fingerprint(value) -> np.ndarray | None:
    """What a port's value is made of, as an array to compare (None for the project's own Python values,
    which only replayed callbacks produce)."""
    if isinstance(value, np.ndarray | bool):
        return np.array(value)
    if isinstance(value, list) and all(hasattr(item, "get_coeffs") for item in value):
        return np.array([item.get_coeffs() for item in value])  # the plant's reaction forces
    if hasattr(value, "GetAsMatrix34"):
        return value.GetAsMatrix34()
    return None


def _port(system: LeafSystem, kind_of_port: type, index: int):
    """The port or cache entry of ``system`` that a callback of its twin evaluated."""
    if kind_of_port is InputPort:
        return system.get_input_port(index)
    if kind_of_port is OutputPort:
        return system.get_output_port(index)
    return system.get_cache_entry(CacheIndex(index))


def _snapshot_abstract(out):
    value = out.get_value()
    return value.__copy__() if hasattr(value, "__copy__") else value


def _restore_discrete(out, values) -> None:
    for i, value in enumerate(values):
        out.set_value(i, value)


_SNAPSHOT = {
    "vector": lambda out: out.get_value().copy(),
    "abstract": _snapshot_abstract,
    "discrete": lambda out: [out.get_vector(i).CopyToVector() for i in range(out.num_groups())],
}
_RESTORE = {
    "vector": lambda out, values: out.SetFromVector(values),
    "abstract": lambda out, value: out.set_value(value),
    "discrete": _restore_discrete,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default 25)")
    parser.add_argument("--json", default="benchmarks/results/buzzwire_ceiling.json")
    args = parser.parse_args()
    use_single_threaded_blas()
    overrides = {} if args.duration is None else {"duration_s": args.duration}
    real = BarePlantAlongside(CHUNK_S)
    real_metrics, _, _ = run_buzzwire(load_scenario(**overrides), on_chunk=real)
    steps = real_metrics["sim_time_s"] / StationConfig.time_step
    real_us = real.us_per_step()

    replay = RecordReplay()
    replay.install()
    replay.start(replaying=False)
    recorded_metrics, _, _ = run_buzzwire(load_scenario(**overrides))
    replay.start(replaying=True)
    replayed = BarePlantAlongside(CHUNK_S)
    run_buzzwire(load_scenario(**overrides), on_chunk=replayed)
    floor_us = replayed.us_per_step()
    budget_us = 1e6 * StationConfig.time_step / TARGET - floor_us
    math_us = real_us - floor_us
    report = {
        "duration_s": real_metrics["sim_time_s"],
        "wrapped_callbacks": replay.callbacks,
        "values_compared": replay.checked,
        "real_us_per_step": real_us,
        "real_realtime_factor": real.realtime_factor(),
        "real_bare_plant_steps": real.ratio(),
        "recording_us_per_step": 1e6 * recorded_metrics["wall_time_s"] / steps,
        "floor_us_per_step": floor_us,
        "ceiling_realtime_factor": replayed.realtime_factor(),
        "floor_bare_plant_steps": replayed.ratio(),
        "target_bare_plant_steps": TARGET_BARE_PLANT_STEPS,
        "python_math_us_per_step": math_us,
        "math_budget_for_target_us_per_step": budget_us,
        "target": TARGET,
    }
    print(
        f"{replay.callbacks} callbacks wrapped; the replay read the recorded values ({replay.checked} "
        f"compared bitwise, the plant's state, accelerations and reaction forces among them)"
    )
    for label, us, factor, ratio in (
        ("real run", real_us, report["real_realtime_factor"], report["real_bare_plant_steps"]),
        ("replay (free math)", floor_us, report["ceiling_realtime_factor"], report["floor_bare_plant_steps"]),
    ):
        print(
            f"{label:20s} {us:6.0f} us per step, real-time factor {factor:.2f}, {ratio:.1f} bare-plant steps"
        )
    left = TARGET_BARE_PLANT_STEPS - report["floor_bare_plant_steps"]
    print(f"a step of {TARGET_BARE_PLANT_STEPS:g} bare-plant steps leaves {left:.1f} for all the Python math")
    print(f"{'the Python math':20s} {math_us:6.0f} us per step")
    if budget_us > 0:
        cut = math_us / budget_us
        print(f"for {TARGET:g}x real time the math may take {budget_us:.0f} us a step, {cut:.1f} times less")
    else:
        print(f"{TARGET:g}x real time is out of reach even with free math")
    write_report(args.json, report)


if __name__ == "__main__":
    main()
