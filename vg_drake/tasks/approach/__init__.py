"""The approach task (the paper's Section 3.2, Figs. 4-5), built only from the framework's public API: the
tool approaches a path's start through a workspace bounded by three planes, with the preferred directions of
Fig. 4, then tracks the path with the proxy."""

from vg_drake.tasks.approach.policy import ApproachPolicy
from vg_drake.tasks.approach.run import approach_setup, run_approach
from vg_drake.tasks.approach.scenario import ApproachScenario, ApproachZones, Wall, load_scenario

__all__ = [
    "ApproachPolicy",
    "ApproachScenario",
    "ApproachZones",
    "Wall",
    "approach_setup",
    "load_scenario",
    "run_approach",
]
