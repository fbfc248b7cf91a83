"""Matplotlib figures of a Buzz-Wire run: the paper's Fig. 9 (path speed within the band allowed by Eq. 42,
and the virtual robot's joint speeds), path error against the clearance, the zone timeline, and the hand
force."""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from vg_drake.tasks.buzzwire.zones import Zone


def save_buzzwire_figures(record: dict, setup, directory, suffix: str = "") -> list[Path]:
    """Writes fig9, path_error, zones and hand_force PNGs to ``directory``; returns their paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    t, zone = record["t"], record["zone"]
    on_wire = zone == int(Zone.C)
    paths = []

    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    bound = np.where(on_wire, record["local_path_speed_bound"], np.nan)
    top.fill_between(t, -bound, bound, color="tab:green", alpha=0.2, label="allowed by Eq. 42 at the ring")
    top.plot(t, np.where(on_wire, record["path_rate"], np.nan), color="tab:blue", label="path rate ds/dt")
    top.set_ylabel("path rate [m/s]")
    top.legend(loc="upper right")
    top.set_title(f"Buzz-Wire ({setup.scenario.guides}): path speed and joint speeds (paper Fig. 9)")
    bottom.plot(t, record["joint_speed"], linewidth=0.8)
    limit = setup.scenario.admittance.joint_speed_max_rad_per_s
    bottom.axhline(limit, color="k", linestyle="--", linewidth=0.8)
    bottom.axhline(-limit, color="k", linestyle="--", linewidth=0.8)
    bottom.set_ylabel("virtual robot joint speed [rad/s]")
    bottom.set_xlabel("time [s]")
    paths.append(_save(figure, out / f"fig9{suffix}.png"))

    figure, axis = plt.subplots(figsize=(8, 3.5))
    axis.plot(t, np.where(on_wire, record["distance"] * 1e3, np.nan), label="ring centre to wire")
    axis.axhline(setup.scenario.wire.clearance_m() * 1e3, color="tab:red", linestyle="--", label="clearance")
    axis.set_ylabel("path error [mm]")
    axis.set_xlabel("time [s]")
    axis.legend(loc="upper right")
    paths.append(_save(figure, out / f"path_error{suffix}.png"))

    figure, axis = plt.subplots(figsize=(8, 2.5))
    axis.step(t, zone, where="post")
    axis.set_yticks([0, 1, 2], ["A", "B", "C"])
    axis.set_xlabel("time [s]")
    axis.set_ylabel("zone")
    paths.append(_save(figure, out / f"zones{suffix}.png"))

    figure, axis = plt.subplots(figsize=(8, 3.5))
    axis.plot(t, record["force"], linewidth=0.8)
    axis.plot(t, np.linalg.norm(record["force"], axis=1), color="k", label="|F_h|")
    axis.set_ylabel("hand force [N]")
    axis.set_xlabel("time [s]")
    axis.legend(loc="upper right")
    paths.append(_save(figure, out / f"hand_force{suffix}.png"))
    return paths


def _save(figure, path: Path) -> Path:
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
