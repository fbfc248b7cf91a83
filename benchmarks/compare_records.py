"""Checks that a change leaves the Buzz-Wire runs as they were: records every signal of the three guide
modes for seed 0 and of the two guided modes for ``--seeds`` (default 1 2 3), each ``--duration`` s (default
25, the default scenario's whole run), and compares them with a saved reference.

Run ``python benchmarks/compare_records.py --save ref.npz`` on the code before the change (a worktree of
the old commit, with that tree first on PYTHONPATH), then ``python benchmarks/compare_records.py --against
ref.npz`` on the new code: it prints each signal that differs by more than ``--tolerance`` (default 1e-12)
and the largest difference.
"""

import argparse

import numpy as np

from vg_drake.realtime import use_single_threaded_blas
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

MODES = ("none", "admittance", "proxy")


def records(duration_s: float, seeds: list[int]) -> dict:
    runs = [(mode, 0) for mode in MODES] + [(mode, seed) for mode in MODES[1:] for seed in seeds if seed != 0]
    signals = {}
    for mode, seed in runs:
        scenario = load_scenario(duration_s=duration_s, guides=mode)
        scenario.operator.seed = seed
        _, record, _ = run_buzzwire(scenario)
        signals.update(
            {f"{mode}/seed{seed}/{name}": np.asarray(value, dtype=float) for name, value in record.items()}
        )
    return signals


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", metavar="NPZ")
    group.add_argument("--against", metavar="NPZ")
    parser.add_argument("--duration", type=float, default=25.0)
    parser.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3])
    parser.add_argument("--tolerance", type=float, default=1e-12)
    args = parser.parse_args()
    use_single_threaded_blas()
    signals = records(args.duration, args.seeds)
    if args.save:
        np.savez(args.save, **signals)
        print(f"saved {len(signals)} signals to {args.save}")
        return
    reference = np.load(args.against)
    worst = 0.0
    for name in sorted(set(reference.files) | set(signals)):
        if name not in signals or name not in reference.files:
            print(f"{name}: only in {'the reference' if name in reference.files else 'this run'}")
            continue
        old, new = reference[name], signals[name]
        if old.shape != new.shape:
            print(f"{name}: shape {old.shape} -> {new.shape}")
            continue
        difference = float(np.max(np.abs(new - old))) if old.size else 0.0
        worst = max(worst, difference)
        if difference > args.tolerance:
            print(f"{name}: differs by up to {difference:.3g}")
    print(f"largest difference over {len(signals)} signals: {worst:.3g}")


if __name__ == "__main__":
    main()
