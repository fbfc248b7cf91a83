"""The Buzz-Wire task (the paper's Section 4): the scenario files, the zone policy A/B/C and the simulated
operator's model; its figures are in :mod:`vg_drake.buzzwire.figures` (imported on demand: matplotlib)."""

from vg_drake.buzzwire.operator import ImperfectionSettings, TaskRoute
from vg_drake.buzzwire.scenario import (
    DEFAULT_SCENARIO,
    AdmittanceSettings,
    BuzzWireScenario,
    OperatorConfig,
    WireConfig,
    ZoneConfig,
    load_scenario,
)
from vg_drake.buzzwire.zones import BuzzWirePolicy, ProxyState, Zone

__all__ = [
    "DEFAULT_SCENARIO",
    "AdmittanceSettings",
    "BuzzWirePolicy",
    "BuzzWireScenario",
    "ImperfectionSettings",
    "OperatorConfig",
    "ProxyState",
    "TaskRoute",
    "WireConfig",
    "Zone",
    "ZoneConfig",
    "load_scenario",
]
