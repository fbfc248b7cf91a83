"""The commanded acceleration at the zone switches over wires, guide modes, operator speeds and seeds: the
README's switch table.

Each run is the default Buzz-Wire scenario with the wire, the on-wire guide, the operator's preferred speed
and seed changed, until the task is complete (at most ``--duration`` s). Per run: the largest commanded
linear acceleration of the virtual tool in each of the four zone switches' windows
(:func:`vg_drake.tasks.buzzwire.diagram.switch_accelerations`), the ring's largest path speed over the local
Eq. 42 bound (``max_path_speed_ratio``), whether the task was completed with the zone sequence A, B, C, B,
A, and the contacts. Runs on ``--workers`` processes. Prints a markdown table per wire, mode and speed over
the seeds (the largest peak, how many seeds exceed the 8 m/s^2 bound or a path-speed ratio of 1, and
which); writes JSON (default benchmarks/results/switch_survey.json).

``python benchmarks/switch_survey.py`` is the small survey of docs/buzzwire.md (two wires, three speeds,
seeds 0 and 1); ``python benchmarks/switch_survey.py --wires default --speeds 0.4 --seeds 20`` the survey of
unseen seeds (issue #25, item 6), and with ``--first-seed 20`` the seeds no setting was chosen on.
"""

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from vg_drake.realtime import use_single_threaded_blas
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.metrics import switch_accelerations
from vg_drake.tasks.buzzwire.scenario import load_scenario

WIRES = {"default": None, "s_bend": "package://vg_drake/buzzwire/wire_s_bend.csv"}
MODES = ("admittance", "proxy")
SPEEDS = (0.08, 0.2, 0.4)
SEEDS = (0, 1)
BOUND = 8.0  # m/s^2, the bound the tests hold the switches to


def survey_run(case: tuple[str, str, float, int, float]) -> dict:
    wire, guides, speed, seed, duration = case
    use_single_threaded_blas()
    scenario = load_scenario(guides=guides, duration_s=duration)
    scenario.operator.preferred_speed_m_per_s, scenario.operator.seed = speed, seed
    if WIRES[wire] is not None:
        scenario.wire.csv = WIRES[wire]
    metrics, record, _ = run_buzzwire(scenario)
    return {
        "wire": wire,
        "guides": guides,
        "speed_m_per_s": speed,
        "seed": seed,
        "switch_accelerations_mps2": switch_accelerations(record),
        "max_path_speed_ratio": float(metrics["max_path_speed_ratio"]),
        "completed": bool(metrics["completed"]),
        "zone_sequence": metrics["zone_sequence"],
        "contacts": int(metrics["contacts"]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=25.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--wires", nargs="+", choices=sorted(WIRES), default=list(WIRES))
    parser.add_argument("--speeds", nargs="+", type=float, default=list(SPEEDS))
    parser.add_argument("--seeds", type=int, default=len(SEEDS), help="N seeds from --first-seed")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--json", default="benchmarks/results/switch_survey.json")
    args = parser.parse_args()
    cases = [
        (wire, guides, speed, seed, args.duration)
        for wire in args.wires
        for guides in MODES
        for speed in args.speeds
        for seed in range(args.first_seed, args.first_seed + args.seeds)
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(survey_run, cases))
    print(
        "| wire | guides | operator speed [m/s] | seeds | largest switch acceleration [m/s^2] | "
        f"seeds above {BOUND:g} m/s^2 | largest path-speed ratio | seeds above 1 | done |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for wire in args.wires:
        for guides in MODES:
            for speed in args.speeds:
                group = [
                    r for r in rows if (r["wire"], r["guides"], r["speed_m_per_s"]) == (wire, guides, speed)
                ]
                peaks = [max(r["switch_accelerations_mps2"]) for r in group]
                ratios = [r["max_path_speed_ratio"] for r in group]
                fast = [r["seed"] for r, peak in zip(group, peaks, strict=True) if peak > BOUND]
                over = [r["seed"] for r, ratio in zip(group, ratios, strict=True) if ratio > 1.0]
                done = sum(r["completed"] and r["zone_sequence"] == list("ABCBA") for r in group)
                print(
                    f"| {wire} | {guides} | {speed} | {len(group)} | {max(peaks):.2f} | {len(fast)} {fast} | "
                    f"{max(ratios):.3f} | {len(over)} {over} | {done}/{len(group)} |"
                )
    largest = max(max(r["switch_accelerations_mps2"]) for r in rows)
    print(f"\n{len(rows)} runs; largest switch acceleration {largest:.2f} m/s^2 (bound {BOUND})")
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(
        json.dumps({"bound_mps2": BOUND, "largest_mps2": largest, "runs": rows}, indent=1)
    )


if __name__ == "__main__":
    main()
