"""The passivity table of the README, computed: every standard sub-system model at the hand port, for the
translational port (force in, linear velocity out) and for the whole 6-port (wrench in, spatial velocity
out), with the joint verdict of both tests, the onset (lowest frequency where ``He G < 0``) and every band
where it is negative. ``vg-drake passivity`` prints it (``--markdown`` as docs/analysis.md's table)."""

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vg_drake.analysis.linearize import LinearModel
from vg_drake.analysis.passivity import PassivityReport, passivity_report
from vg_drake.analysis.subsystems import closed_loop_model, virtual_robot_model
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides.command import GuideCommand
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import VirtualRobotConfig
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.zone_models import buzzwire_zone_models

# A posture of the LWR 4+ away from singularities and joint limits (the tests' too).
ANALYSIS_Q = np.array([0.1, 0.6, 0.2, -1.4, 0.3, -0.6, 0.1])
TRANSLATION = range(3, 6)
PORTS = {"translation": TRANSLATION, "6-port": range(6)}


@dataclass(frozen=True)
class PassivityRow:
    """One model at one port: its name, the port ("translation" or "6-port") and both tests' report."""

    model: str
    port: str
    report: PassivityReport

    def as_dict(self) -> dict:
        frequency = self.report.frequency
        onset = frequency.onset_rad_per_s
        return {
            "model": self.model,
            "port": self.port,
            "verdict": self.report.verdict,
            "onset_hz": None if onset is None else onset / (2 * math.pi),
            "bands_hz": [[low / (2 * math.pi), high / (2 * math.pi)] for low, high in frequency.bands],
            "min_eigenvalue": frequency.min_eigenvalue,
            "min_eigenvalue_hz": frequency.omega_rad_per_s / (2 * math.pi),
            "relative_min_eigenvalue": frequency.relative_min_eigenvalue,
            "stable": frequency.stable,
            "storage_matrix": self.report.kyp.passive,
            "certificate_residual": self.report.kyp.residual,
        }

    def cells(self) -> list[str]:
        frequency = self.report.frequency
        onset = frequency.onset_rad_per_s
        onset_text = "-" if onset is None else f"{onset / (2 * math.pi):.4g} Hz"
        where = frequency.omega_rad_per_s
        at = "∞" if math.isinf(where) else f"{where / (2 * math.pi):.3g} Hz"
        return [
            self.model,
            self.port,
            self.report.verdict,
            onset_text,
            frequency.bands_text(),
            f"{frequency.relative_min_eigenvalue:.2g} at {at}",
            "verified" if self.report.kyp.passive else "none",
        ]


def model_groups(include_arm: bool = True) -> list[Callable[[], dict[str, LinearModel]]]:
    """The table's models in the groups they are built in, each built when called (building is the slow
    part): the virtual robot (continuous and at 1 kHz, each level, with and without the force filter), the
    1 kHz loop with the stiff arm (with and without the filter; left out without ``include_arm``), and
    each Buzz-Wire zone's command (continuous, velocity level with the filter) in both on-wire modes."""
    command = GuideCommand(X_WD=tool_pose("lwr4", ANALYSIS_Q))
    robots = {
        "velocity level": VirtualRobotConfig(time_step=0.0),
        "velocity level + filter": VirtualRobotConfig(time_step=0.0, force_filter=True),
        "acceleration level": VirtualRobotConfig(time_step=0.0, level="acceleration"),
        "1 kHz velocity level": VirtualRobotConfig(time_step=0.001),
        "1 kHz velocity level + filter": VirtualRobotConfig(time_step=0.001, force_filter=True),
        "1 kHz acceleration level": VirtualRobotConfig(time_step=0.001, level="acceleration"),
    }
    groups = [functools.partial(_robot_model, name, config, command) for name, config in robots.items()]
    if include_arm:
        groups += [
            functools.partial(_arm_loop_model, name, f) for name, f in (("with", True), ("without", False))
        ]
    groups += [functools.partial(_zone_models, mode) for mode in ("admittance", "proxy")]
    return groups


def _robot_model(name: str, config: VirtualRobotConfig, command: GuideCommand) -> dict[str, LinearModel]:
    return {f"virtual robot, {name}": virtual_robot_model(config, ANALYSIS_Q, command)}


def _arm_loop_model(name: str, force_filter: bool) -> dict[str, LinearModel]:
    model = closed_loop_model(VirtualRobotConfig(force_filter=force_filter), StationConfig())
    return {f"1 kHz loop with the stiff arm, {name} the filter": model}


def _zone_models(mode: str) -> dict[str, LinearModel]:
    """The Buzz-Wire zones' models of a guide mode (every zone with the admittance guides, the on-wire zone
    C of the proxy)."""
    models = {}
    for zone, model in buzzwire_zone_models(load_scenario(guides=mode)).items():
        if zone == "C" or mode == "admittance":
            models["Buzz-Wire zone " + zone + (f" ({mode})" if zone == "C" else "")] = model
    return models


def standard_models(include_arm: bool = True) -> dict[str, LinearModel]:
    """The 6-port models of the table (:func:`model_groups`), built."""
    return {name: model for build in model_groups(include_arm) for name, model in build().items()}


def model_rows(name: str, model: LinearModel) -> list[PassivityRow]:
    """One model at the translational port and as a whole 6-port."""
    return [
        PassivityRow(name, port, passivity_report(model.port(indices))) for port, indices in PORTS.items()
    ]


def passivity_rows(models: dict[str, LinearModel]) -> list[PassivityRow]:
    """Each model at the translational port and as a whole 6-port."""
    return [row for name, model in models.items() for row in model_rows(name, model)]


def table_rows(include_arm: bool = True, progress=None) -> list[PassivityRow]:
    """The table's rows, each group of models built as it comes; ``progress(name, rows)`` is called after
    each model's tests (``vg-drake passivity`` prints a line)."""
    rows = []
    for build in model_groups(include_arm):
        for name, model in build().items():
            rows += model_rows(name, model)
            if progress is not None:
                progress(name, rows[-len(PORTS) :])
    return rows


HEADER = [
    "model",
    "port",
    "verdict",
    "onset",
    "bands where He G < 0",
    "min eig He G / max |G|",
    "storage matrix",
]


def markdown_table(rows: list[PassivityRow]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(row.cells()) + " |" for row in rows]
    return "\n".join(lines)


def plain_table(rows: list[PassivityRow]) -> str:
    cells = [HEADER] + [row.cells() for row in rows]
    widths = [max(len(line[k]) for line in cells) for k in range(len(HEADER))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)) for line in cells)
