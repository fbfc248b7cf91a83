"""Where a Buzz-Wire run's time goes: cProfile of the default scenario for ``--duration`` seconds (default 4),
printed as the cumulative time per control step of each system's callbacks, and the top functions.

Run as ``python benchmarks/profile_buzzwire.py``. cProfile roughly doubles the cost of Python code, so read
the shares, not the absolute times.
"""

import argparse
import cProfile
import pstats

from vg_drake.diagrams.buzzwire import CONTROL_PERIOD_S, run_buzzwire
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.scenario import load_scenario

CALLBACKS = [
    ("virtual robot update (pulls the selector's command)", "virtual_robot.py", "_discrete_update"),
    ("selector command (pulls the proxy's law)", "guide_selector.py", "_calc_command"),
    ("proxy law", "path_proxy.py", "_calc_control"),
    ("selector update", "guide_selector.py", "_update"),
    ("operator wrench", "human.py", "_calc_wrench"),
    ("operator update", "human.py", "_update"),
    ("F/T sensor", "ft_sensor.py", "_calc"),
    ("passivity observer", "passivity_observer.py", "_update"),
    ("recorder (100 Hz)", "buzzwire.py", "_sample"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=4.0)
    args = parser.parse_args()
    use_single_threaded_blas()
    scenario = load_scenario(duration_s=args.duration)
    profiler = cProfile.Profile()
    profiler.enable()
    metrics, _, _ = run_buzzwire(scenario)
    profiler.disable()
    stats = pstats.Stats(profiler)
    steps = args.duration / CONTROL_PERIOD_S
    total = max(entry[3] for entry in stats.stats.values())
    print(f"profiled: {1e6 * total / steps:.0f} us per step ({metrics['realtime_factor']:.2f} x real time)")
    for label, file, function in CALLBACKS:
        times = [v for (f, _, name), v in stats.stats.items() if f.endswith(file) and name == function]
        if times:
            calls, cumulative = times[0][1], times[0][3]
            print(f"  {label:55s} {1e6 * cumulative / steps:7.0f} us per step ({calls / steps:.2f} calls)")
    stats.sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
