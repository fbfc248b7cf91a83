"""Fit quality of RbfPath against the number of kernels m on known curves (circle, helix, planar wiggle):
largest position error, orientation error and arc-length error |dp/ds| - 1, and the fit time.

Run as ``python benchmarks/path_fit_quality.py``; prints the table of README.md and writes JSON (default
``benchmarks/results/path_fit_quality.json``).
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from vg_drake.paths.quality import REFERENCE_CURVES, fit_deviation, reference_samples
from vg_drake.paths.rbf_path import RbfPath


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--kernels", type=int, nargs="+", default=[10, 20, 40, 80])
    parser.add_argument("--json", default="benchmarks/results/path_fit_quality.json")
    args = parser.parse_args()
    rows = []
    print(
        "| curve | m | position error [mm] | orientation error [deg] | max abs(abs(dp/ds) - 1) | fit [ms] |"
    )
    print("|---|---|---|---|---|---|")
    for name, curve in REFERENCE_CURVES.items():
        points, quaternions = reference_samples(curve)
        for m in args.kernels:
            start = time.perf_counter()
            path = RbfPath.fit(points, quaternions, num_kernels=m)
            fit_ms = (time.perf_counter() - start) * 1e3
            position, orientation = fit_deviation(path, curve)
            row = {
                "curve": name,
                "kernels": m,
                "position_error_mm": position * 1e3,
                "orientation_error_deg": float(np.degrees(orientation)),
                "speed_error": path.speed_error(),
                "fit_ms": fit_ms,
            }
            rows.append(row)
            print(
                f"| {name} | {m} | {row['position_error_mm']:.4f} | {row['orientation_error_deg']:.2f} | "
                f"{row['speed_error']:.1e} | {fit_ms:.0f} |"
            )
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"samples_per_curve": 400, "rows": rows}, indent=2))
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
