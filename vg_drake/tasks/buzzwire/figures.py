"""Matplotlib figures of a Buzz-Wire run: the paper's Fig. 9 (path speed within the band allowed by Eq. 42,
and the virtual robot's joint speeds), path error against the clearance, the zone timeline, and the hand
force. A run whose ring never reached the wire has no Fig. 9 and no path error (nothing to draw): only the
zones and the hand force are written."""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from vg_drake.files import save_figure
from vg_drake.tasks.buzzwire.zones import Zone


def save_buzzwire_figures(record: dict, setup, directory, suffix: str = "") -> list[Path]:
    """Writes fig9, path_error (when the ring was on the wire), zones and hand_force PNGs to ``directory``,
    each whole or not at all; returns their paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    on_wire = record["zone"] == int(Zone.C)
    title = f"Buzz-Wire ({setup.scenario.guides} guides)"
    paths = []
    if on_wire.any():
        paths.append(save_figure(_fig9(record, setup, on_wire, title), out / f"fig9{suffix}.png"))
        paths.append(save_figure(_path_error(record, setup, on_wire, title), out / f"path_error{suffix}.png"))
    paths.append(save_figure(_zones(record, title), out / f"zones{suffix}.png"))
    paths.append(save_figure(_hand_force(record, title), out / f"hand_force{suffix}.png"))
    return paths


def _fig9(record: dict, setup, on_wire, title: str):
    t = record["t"]
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    bound = np.where(on_wire, record["local_path_speed_bound"], np.nan)
    top.fill_between(t, -bound, bound, color="tab:green", alpha=0.2, label="allowed by Eq. 42 at the ring")
    top.plot(t, np.where(on_wire, record["path_rate"], np.nan), color="tab:blue", label="path rate ds/dt")
    top.set_ylabel("path rate [m/s]")
    top.legend(loc="upper right")
    top.set_title(f"{title}: path speed on the wire and joint speeds (paper Fig. 9)")
    lines = bottom.plot(t, record["joint_speed"], linewidth=0.8)
    limit = setup.scenario.admittance.joint_speed_max_rad_per_s
    bottom.axhline(limit, color="k", linestyle="--", linewidth=0.8, label="joint speed bound")
    bottom.axhline(-limit, color="k", linestyle="--", linewidth=0.8)
    bottom.legend(
        [*lines, bottom.lines[-2]],
        [f"joint {k + 1}" for k in range(len(lines))] + ["bound"],
        loc="upper right",
        ncol=4,
        fontsize=7,
    )
    bottom.set_ylabel("virtual robot joint speed [rad/s]")
    bottom.set_xlabel("time [s]")
    return figure


def _path_error(record: dict, setup, on_wire, title: str):
    figure, axis = plt.subplots(figsize=(8, 3.5))
    axis.plot(record["t"], np.where(on_wire, record["distance"] * 1e3, np.nan), label="ring centre to wire")
    axis.axhline(setup.scenario.wire.clearance_m() * 1e3, color="tab:red", linestyle="--", label="clearance")
    axis.set_title(f"{title}: path error on the wire (zone C; above the clearance the ring touches)")
    axis.set_ylabel("path error [mm]")
    axis.set_xlabel("time [s]")
    axis.legend(loc="upper right")
    return figure


def _zones(record: dict, title: str):
    figure, axis = plt.subplots(figsize=(8, 2.5))
    axis.step(record["t"], record["zone"], where="post")
    axis.set_yticks([0, 1, 2], ["A (free)", "B (approach)", "C (on the wire)"])
    axis.set_title(f"{title}: the guide's zone")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("zone")
    return figure


def _hand_force(record: dict, title: str):
    figure, axis = plt.subplots(figsize=(8, 3.5))
    t, force = record["t"], record["force"]
    for k, (name, color) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"), strict=True)):
        axis.plot(t, force[:, k], linewidth=0.8, color=color, label=f"F_{name} (W)")
    axis.plot(t, np.linalg.norm(force, axis=1), color="k", label="|F_h|")
    axis.set_title(f"{title}: the operator's force on the tool")
    axis.set_ylabel("hand force [N]")
    axis.set_xlabel("time [s]")
    axis.legend(loc="upper right", ncol=4, fontsize=8)
    return figure
