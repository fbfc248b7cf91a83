"""What the benchmarks share, and the generated performance page.

Every benchmark writes its JSON report with :func:`write_report` (the machine and the date added), by
default into ``benchmarks/results/``. ``python benchmarks/report.py`` writes ``docs/benchmarks.md`` from
those reports: for the default Buzz-Wire run the Python systems a step runs, the microseconds a step by
system, the bare plant, the free-math ceiling and the ratio; the floors under issue #28's targets in
bare-plant steps (the least wiring, the push built up part by part); a callback's cost; the controller's
tick; the cold start. Each figure comes with the command that gave it and the day it was measured.
``--run`` runs the benchmarks first (about 15 minutes on the 2-core VM); without it the reports already in
``benchmarks/results/`` are used.

What the benchmarks share: the yardstick (:func:`bare_plant_simulator`, timed alongside a run by
:class:`BarePlantAlongside` or in the same rounds by :func:`timed_against_bare_plant`) and the round
options.
"""

import argparse
import datetime
import json
import math
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

RESULTS = Path("benchmarks/results")
BARE_PLANT_STEP_S = 0.001
PAGE = Path("docs/benchmarks.md")
# The benchmarks the page is made of, in its order, with the arguments --run gives them.
BENCHMARKS = {
    "buzzwire_realtime": [],
    "profile_buzzwire": [],
    "buzzwire_ceiling": [],
    "wiring_floor": [],
    "push_floor": [],
    "callback_cost": [],
    "python_floor": [],
    "controller_tick": ["--repeats", "3000"],
    "cold_start": ["--serial"],
}


def write_report(file: str, report: dict) -> None:
    """Writes ``report``, the machine's platform string and the time as JSON to ``file`` (making its
    folder)."""
    out = Path(file)
    out.parent.mkdir(parents=True, exist_ok=True)
    stamp = datetime.datetime.now().isoformat(timespec="seconds")
    out.write_text(json.dumps({**report, "machine": platform.platform(), "measured": stamp}, indent=2) + "\n")
    print(f"wrote {out}")


def add_round_arguments(parser, name: str) -> None:
    """The options of a benchmark timed in interleaved rounds: ``--rounds``, ``--duration`` (simulated time
    per round) and ``--json`` (default ``benchmarks/results/<name>.json``)."""
    parser.add_argument("--rounds", type=int, default=8, help="interleaved rounds")
    parser.add_argument("--duration", type=float, default=0.5, help="simulated time per round [s]")
    parser.add_argument("--json", default=str(RESULTS / f"{name}.json"))


def interleaved_rounds(simulators: dict, rounds: int, duration_s: float, period_s: float = 0.001) -> dict:
    """Advances each simulator (name -> initialized Simulator) by ``duration_s`` per round, all of them in
    each of ``rounds`` rounds (so the VM's drifts reach them alike); returns the wall time [us] per step
    of ``period_s`` of each round, by name."""
    samples = {name: [] for name in simulators}
    for _ in range(rounds):
        for name, simulator in simulators.items():
            t = simulator.get_context().get_time()
            start = time.perf_counter()
            simulator.AdvanceTo(t + duration_s)
            samples[name].append(1e6 * (time.perf_counter() - start) / (duration_s / period_s))
    return samples


def bare_plant_simulator():
    """The yardstick of the issue's ratio: the LWR's MultibodyPlant alone (its tool welded, discrete at
    1 ms, no controller, no inputs), initialized and run for 0.1 s."""
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.analysis import Simulator

    from vg_drake.robot.models import add_arm_with_tool

    plant = MultibodyPlant(time_step=BARE_PLANT_STEP_S)
    add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    simulator = Simulator(plant)
    simulator.Initialize()
    simulator.AdvanceTo(0.1)
    return simulator


class BarePlantAlongside:
    """A run's ``on_chunk`` hook (:func:`vg_drake.tasks.buzzwire.diagram.run_buzzwire`) that runs
    ``slice_steps`` steps of the bare plant (:func:`bare_plant_simulator`) after every chunk of
    ``chunk_s`` simulated seconds, so that the run and its yardstick share the VM's drifts. It keeps, for
    every chunk after the first, the run's wall time a step over the chunk (the slices excluded) and the
    bare plant's over the slice just before that chunk (a slice's first steps run on caches the run has
    filled: 200 steps keep that within a few percent). It never ends the run."""

    def __init__(self, chunk_s: float, slice_steps: int = 200):
        self._simulator = bare_plant_simulator()
        self._chunk_steps = chunk_s / BARE_PLANT_STEP_S
        self._slice_steps = slice_steps
        self._mark = None
        self._last_bare_us = math.nan
        self.run_us: list[float] = []
        self.bare_us: list[float] = []

    def __call__(self, t, record, ring) -> bool:
        now = time.perf_counter()
        if self._mark is not None:
            self.run_us.append(1e6 * (now - self._mark) / self._chunk_steps)
            self.bare_us.append(self._last_bare_us)
        context = self._simulator.get_context()
        start = time.perf_counter()
        self._simulator.AdvanceTo(context.get_time() + self._slice_steps * BARE_PLANT_STEP_S)
        self._last_bare_us = 1e6 * (time.perf_counter() - start) / self._slice_steps
        self._mark = time.perf_counter()
        return False

    def _timed(self) -> None:
        if not self.run_us:
            raise ValueError("no chunk was timed: the run needs at least two chunks")

    def ratio(self) -> float:
        """The median over the chunks of the run's step over the bare plant's step just before it."""
        self._timed()
        return median_ratio(self.run_us, self.bare_us)

    def us_per_step(self) -> float:
        """The run's mean wall time a step [us] over its timed chunks (the slices left out)."""
        self._timed()
        return statistics.fmean(self.run_us)

    def realtime_factor(self) -> float:
        """Simulated time over the run's wall time over its timed chunks (the slices left out)."""
        return 1e6 * BARE_PLANT_STEP_S / self.us_per_step()


def median_ratio(values, yardstick) -> float:
    """The median of ``values[k] / yardstick[k]`` (two sequences of one length)."""
    return statistics.median(v / y for v, y in zip(values, yardstick, strict=True))


def in_bare_plant_steps(samples: dict, bare: str) -> dict:
    """Each entry of ``samples`` (name -> us a step, one value a round, as :func:`interleaved_rounds` gives)
    over the same round's ``bare`` entry: the median of the rounds' ratios, by name (``bare`` itself
    excluded)."""
    if bare not in samples:
        raise ValueError(f"bare must name one of the samples {sorted(samples)}, got {bare!r}")
    ratios = {}
    for name, values in samples.items():
        if name == bare:
            continue
        if len(values) != len(samples[bare]):
            raise ValueError(f"{name!r} has {len(values)} rounds, {bare!r} {len(samples[bare])}")
        ratios[name] = median_ratio(values, samples[bare])
    return ratios


def timed_against_bare_plant(simulators: dict, rounds: int, duration_s: float, period_s: float) -> dict:
    """:func:`interleaved_rounds` of ``simulators`` (name -> initialized Simulator) with the bare plant
    (:func:`bare_plant_simulator`, as ``"bare_plant"``) in the same rounds: by name, the median and best
    wall time a step [us] and the median of the rounds' ratios to the bare plant (1 for itself)."""
    samples = interleaved_rounds(
        {**simulators, "bare_plant": bare_plant_simulator()}, rounds, duration_s, period_s
    )
    ratios = in_bare_plant_steps(samples, "bare_plant")
    return {
        name: {
            "median_us_per_step": statistics.median(values),
            "best_us_per_step": min(values),
            "bare_plant_steps": ratios.get(name, 1.0),
        }
        for name, values in samples.items()
    }


def python_systems() -> list[str]:
    """The names of the Python LeafSystems in the default Buzz-Wire diagram (every one runs each step)."""
    from pydrake.systems.framework import Diagram

    from vg_drake.tasks.buzzwire.diagram import make_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    diagram, _, _ = make_buzzwire(load_scenario())
    names = []

    def walk(system, prefix: str) -> None:
        for child in system.GetSystems():
            path = f"{prefix}/{child.get_name()}" if prefix else child.get_name()
            if isinstance(child, Diagram):
                walk(child, path)
            elif not type(child).__module__.startswith("pydrake"):
                names.append(f"{path} ({type(child).__name__})")

    walk(diagram, "")
    return names


def _table(header: list[str], rows) -> list[str]:
    """A markdown table's lines: the header's cells, then a line of each row's cells."""
    cells = [header, *rows]
    return [
        "| " + " | ".join(cells[0]) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(row) + " |" for row in cells[1:]),
    ]


def _timed_rows(entries: dict, *more) -> list[list[str]]:
    """Table rows of timed entries (name -> a row with ``median_us_per_step`` and ``best_us_per_step``):
    the name, the median, the best, then a cell of each function of ``more`` (of the row)."""
    return [
        [
            f"`{name}`",
            f"{row['median_us_per_step']:.1f}",
            f"{row['best_us_per_step']:.1f}",
            *(f(row) for f in more),
        ]
        for name, row in entries.items()
    ]


def _stamp(report: dict) -> str:
    return f"measured {report.get('measured', 'on an unknown day')} on `{report.get('machine', '?')}`"


def _realtime(report: dict) -> list[str]:
    runs = report["runs"]
    lines = [
        "| run | real-time factor | µs a step | bare-plant µs a step | Buzz-Wire step / bare-plant step |",
        "|---|---|---|---|---|",
    ]
    for k, run in enumerate(runs):
        lines.append(
            f"| {k} | {run['realtime_factor']:.2f}× | {run.get('us_per_step', float('nan')):.0f} | "
            f"{run.get('bare_plant_us_per_step', float('nan')):.1f} | "
            f"{run.get('steps_per_bare_plant_step', float('nan')):.1f} |"
        )
    ratio = report.get("median_steps_per_bare_plant_step", float("nan"))
    lines += [
        "",
        f"Median: **{report['median_realtime_factor']:.2f}×** real time, "
        f"{ratio:.1f} bare-plant steps a step.",
    ]
    return lines


def _profile(report: dict) -> list[str]:
    lines = [
        f"Instrumented run ({report['guides']}, {report['duration_s']:g} s): "
        f"{report['us_per_step']:.0f} µs a step in all (the timers add some).",
        "",
        "| callback | µs a step | calls a step |",
        "|---|---|---|",
    ]
    for name, row in report["callbacks"].items():
        lines.append(f"| `{name}` | {row['us_per_step']:.1f} | {row['calls_per_step']:.2f} |")
    lines.append(
        f"| the rest: plant, position controller, Drake's framework | {report['rest_us_per_step']:.1f} | |"
    )
    lines += [
        "",
        "The station alone (constant inputs, nobody reads the sensor): "
        f"{report['station_alone_us_per_step']:.1f} µs a step.",
    ]
    return lines


def _ceiling(report: dict) -> list[str]:
    nan = float("nan")
    real, floor = report.get("real_bare_plant_steps", nan), report.get("floor_bare_plant_steps", nan)
    lines = [
        "| run | µs a step | real-time factor | bare-plant steps |",
        "|---|---|---|---|",
        f"| the default run | {report['real_us_per_step']:.0f} | {report['real_realtime_factor']:.2f}× | "
        f"{real:.1f} |",
        f"| the same run replaying every Python output (free math) | {report['floor_us_per_step']:.0f} | "
        f"{report['ceiling_realtime_factor']:.2f}× | {floor:.1f} |",
        f"| the Python math (the difference) | {report['python_math_us_per_step']:.0f} | | "
        f"{real - floor:.1f} |",
    ]
    if "target_bare_plant_steps" in report:
        target = report["target_bare_plant_steps"]
        lines += [
            "",
            f"A step of {target:g} bare-plant steps (5× real time) leaves {target - floor:.1f} bare-plant "
            f"steps for all the Python math, which takes {real - floor:.1f} now.",
        ]
    return lines


def _push(report: dict) -> list[str]:
    lines = _table(
        ["part", "µs a step (median)", "best", "real-time factor", "bare-plant steps"],
        _timed_rows(
            report["parts"],
            lambda row: f"{row['median_realtime_factor']:.2f}×",
            lambda row: f"{row.get('bare_plant_steps', float('nan')):.1f}",
        ),
    )
    if "floor_part" in report:
        floor, target = (
            report["parts"][report["floor_part"]]["bare_plant_steps"],
            report["target_bare_plant_steps"],
        )
        lines += [
            "",
            f"The target (10× real time) is a step of {target:g} bare-plant steps; the floor of the push "
            f"diagram as issue #28 fixes it (`{report['floor_part']}`: the station with its one Python "
            f"helper and a virtual robot that does no math) is {floor:.1f}, "
            + ("above the target." if floor > target else "within the target."),
        ]
    return lines


def _wiring(report: dict) -> list[str]:
    lines = _table(
        ["wiring (every block's math free)", "µs a step (median)", "best", "bare-plant steps"],
        _timed_rows(report["wirings"], lambda row: f"{row['bare_plant_steps']:.1f}"),
    )
    least, target = report["wirings"]["state_outputs"]["bare_plant_steps"], report["target_bare_plant_steps"]
    lines += [
        "",
        f"A Buzz-Wire step of {target:g} bare-plant steps (5× real time) leaves {target - least:.1f} "
        "bare-plant steps for all the math of the four Python blocks and the station's sensor over the least "
        "Python wiring (`state_outputs`: one update a block, no Python call to read a port).",
    ]
    return lines


def _callbacks(report: dict) -> list[str]:
    return _table(
        ["the hand's wrench applied by", "µs a step (median)", "best", "over the plant alone"],
        _timed_rows(report["ways"], lambda row: f"{row['added_us_per_step']:+.1f}"),
    )


def _python_floor(report: dict) -> list[str]:
    framework = report["framework_us_per_system_step"]
    return [
        *_table(
            ["a trivial Python system (Drake's framework alone)", "µs a system a step"],
            ([name, f"{us:.1f}"] for name, us in framework.items()),
        ),
        "",
        f"Python callbacks a Buzz-Wire step (zone C): {report['callbacks_per_step']:.1f}.",
        "",
        *_table(
            ["the F/T sensor's compensation (its Python call and kernel)", "µs a call"],
            [
                ["alone, in a tight loop", f"{report['tool_load_us_alone']:.1f}"],
                [
                    "alone, the core's caches evicted between calls",
                    f"{report['tool_load_us_caches_evicted']:.1f}",
                ],
                ["inside a Buzz-Wire run", f"{report['tool_load_us_in_loop']:.1f}"],
            ],
        ),
    ]


def _tick(report: dict) -> list[str]:
    lines = ["| tick | µs (median) | best round |", "|---|---|---|"]
    for name, row in report["tick_us"].items():
        lines.append(f"| `{name}` | {row['median_us']:.1f} | {row['best_round_median_us']:.1f} |")
    lines += ["", f"Velocity-level tick / one DiffIK call: {report['tick_over_differential_ik']:.2f}."]
    for level, factor in report["closed_loop_realtime_factor"].items():
        lines.append(f"Closed loop (`vg-drake push`'s diagram), {level} level: {factor:.2f}× real time.")
    return lines


def _cold_start(report: dict) -> list[str]:
    lines = ["| warm-up on an empty cache | wall [s] | its parts [s] |", "|---|---|---|"]
    for key, label in (("parallel", "default jobs (parallel)"), ("serial", "`--jobs 1`")):
        if key in report:
            row = report[key]
            parts = ", ".join(f"{name} {seconds:.1f}" for name, seconds in row["parts_s"].items())
            lines.append(f"| {label} | {row['wall_s']:.1f} | {parts} |")
    lines += [
        "",
        f"On {report['cpu_count']} cores. The first `vg-drake buzzwire` on that cache printed its first "
        f"progress line after {report['first_progress_line_s']:.1f} s.",
    ]
    if "left_to_compile" in report:
        left = report["left_to_compile"]
        lines.append(
            "The warm-up's commands, run again in a fresh process on that cache, compiled "
            + (", ".join(f"`{name}`" for name in left) if left else "no kernel")
            + "."
        )
    return lines


SECTIONS = {
    "buzzwire_realtime": ("The default `vg-drake buzzwire` (25 s, proxy guides, seed 0)", _realtime),
    "profile_buzzwire": ("Where a Buzz-Wire step goes, by system", _profile),
    "buzzwire_ceiling": ("The free-math ceiling of the default run", _ceiling),
    "wiring_floor": (
        "The least a block-per-system Buzz-Wire diagram costs: its wiring with free math",
        _wiring,
    ),
    "push_floor": ("The push diagram built up part by part", _push),
    "callback_cost": ("What one Python callback costs in the loop, against Drake's C++", _callbacks),
    "python_floor": ("A Python system's cost, and the same math in the loop and alone", _python_floor),
    "controller_tick": ("One virtual-robot tick, and Drake's DiffIK as the peer", _tick),
    "cold_start": ("The cold start: compiling the kernels on a fresh clone", _cold_start),
}


def page(reports: dict, systems: list[str]) -> str:
    """docs/benchmarks.md from the benchmarks' reports (name -> JSON) and the default run's Python
    systems."""
    lines = [
        "# Benchmarks",
        "",
        "Generated by `python benchmarks/report.py` from the JSON the benchmarks wrote; do not edit by hand.",
        "The figures change with the machine and its load (the VM's speed drifts by 2x between spells):",
        "compare runs made in one process, alternating, and the ratios to the bare plant.",
        "`docs/performance.md` explains where the time goes and why the design is as it is.",
        "",
        f"## Python systems in the default Buzz-Wire diagram: {len(systems)}",
        "",
        *(f"- `{name}`" for name in systems),
    ]
    for name, (title, render) in SECTIONS.items():
        lines += ["", f"## {title}", "", f"`python benchmarks/{name}.py`, "]
        if name not in reports:
            lines[-1] += "not run yet."
            continue
        lines[-1] += _stamp(reports[name]) + "."
        lines += ["", *render(reports[name])]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--run", action="store_true", help="run the benchmarks first")
    parser.add_argument("--out", default=str(PAGE))
    args = parser.parse_args()
    if args.run:
        for name, extra in BENCHMARKS.items():
            print(f"running benchmarks/{name}.py", flush=True)
            subprocess.run([sys.executable, f"benchmarks/{name}.py", *extra], check=True)
    reports = {
        name: json.loads((RESULTS / f"{name}.json").read_text())
        for name in BENCHMARKS
        if (RESULTS / f"{name}.json").is_file()
    }
    Path(args.out).write_text(page(reports, python_systems()))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
