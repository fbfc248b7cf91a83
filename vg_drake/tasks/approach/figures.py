"""The approach task's figure (matplotlib, imported on demand): the tool's path seen from above and from the
side with the planned path and the three walls' traces, and each wall's distance over the run."""

import matplotlib.pyplot as plt
import numpy as np

from vg_drake.tasks.approach.run import wall_distances
from vg_drake.tasks.approach.scenario import ApproachScenario, unit

WALL_COLORS = ("tab:red", "tab:orange", "tab:purple")


def approach_figure(logs: dict, scenario: ApproachScenario, path, title: str = "approach, then the path"):
    """A figure of one run's logs (:func:`~vg_drake.tasks.approach.run.run_approach`)."""
    figure, (top, side, walls) = plt.subplots(1, 3, figsize=(14, 4.2))
    p, planned = logs["p_T"] * 1e3, path.positions(np.linspace(0.0, path.length, 200)) * 1e3
    for axis, (i, j), name in ((top, (0, 1), "from above"), (side, (0, 2), "from the side")):
        axis.plot(planned[:, i], planned[:, j], color="magenta", lw=3, alpha=0.5, label="path")
        axis.plot(p[:, i], p[:, j], color="tab:blue", label="tool")
        axis.plot(*p[0, [i, j]], "o", color="tab:blue", label="start")
        for k, (wall, color) in enumerate(zip(scenario.walls, WALL_COLORS, strict=True)):
            n = unit(wall.normal_W, "normal_W")
            along = np.array([-n[j], n[i]])  # the wall's trace in this view, if it is not parallel to it
            if np.linalg.norm(along) > 1e-6:
                centre = np.asarray(wall.point_W)[[i, j]] * 1e3
                ends = centre + np.outer([-150.0, 150.0], along / np.linalg.norm(along))
                axis.plot(ends[:, 0], ends[:, 1], "--", color=color, label=f"wall {'ABC'[k]}")
        axis.set(xlabel=f"{'xyz'[i]} [mm]", ylabel=f"{'xyz'[j]} [mm]", title=f"tool position, {name}")
        axis.set_aspect("equal", adjustable="datalim")
    top.legend(loc="best", fontsize=8)
    side.legend(loc="best", fontsize=8)
    distances = wall_distances(logs["p_T"], scenario) * 1e3
    for k, color in enumerate(WALL_COLORS):
        walls.plot(logs["t"], distances[:, k], color=color, label=f"wall {'ABC'[k]}")
    walls.axhline(0.0, color="black", lw=0.8)
    walls.set(xlabel="time [s]", ylabel="distance past the plane [mm] (< 0: inside)", title="the walls")
    walls.legend(loc="best", fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    return figure
