"""The Buzz-Wire task (the paper's Section 4), on top of the framework: the scenario files, the zone policy
A/B/C, the operator's route, the diagram with its recorder and metrics, the cell entry points; its figures
are in :mod:`vg_drake.tasks.buzzwire.figures` (imported on demand: matplotlib)."""

from vg_drake.tasks.buzzwire.route import PHASES, buzzwire_route
from vg_drake.tasks.buzzwire.scenario import (
    CELL_SCENARIO,
    BuzzWireOperatorConfig,
    BuzzWireScenario,
    WireConfig,
    ZoneConfig,
    load_scenario,
)
from vg_drake.tasks.buzzwire.zones import BuzzWirePolicy, Zone

__all__ = [
    "CELL_SCENARIO",
    "PHASES",
    "BuzzWireOperatorConfig",
    "BuzzWirePolicy",
    "BuzzWireScenario",
    "WireConfig",
    "Zone",
    "ZoneConfig",
    "buzzwire_route",
    "load_scenario",
]
