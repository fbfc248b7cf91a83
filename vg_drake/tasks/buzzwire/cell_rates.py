"""Stability and passivity at a cell's control rates: what decides the gains of ``vg-drake controller``.

On a cell the controller runs at the arm status's period (drake-iiwa-driver: 5 ms; 1 ms with FRI at 1 ms),
its command reaches the arm one tick later (the driver takes it at its next status), and the F/T reading
is raw: the controller removes the tool's weight at the measured posture but not its inertia, so the
sensor reads the hand's force minus the tool's mass times its acceleration (the hand, in the coupled
model, carries the tool's mass). :func:`margin_rows` evaluates the coupled loop of
:mod:`vg_drake.analysis.coupled` for every zone guide of a scenario at each rate, link delay and tool mass
(the check :func:`vg_drake.diagrams.controller.check_gains` makes at construction);
:func:`cell_passivity_rows` the virtual robot's passivity (velocity level with the force filter, the
translational port) at each rate and filter cutoff; :func:`cell_stability_maps` the stability maps over the
hand's stiffness and damping at 5 ms.

``python -m vg_drake.tasks.buzzwire.cell_rates [--markdown] [--figure FILE]`` prints both tables
(docs/real_cell.md shows them) and draws the maps.
"""

import argparse
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vg_drake.analysis.coupled import CoupledAxis, HandImpedance, hand_grid, stability_map, stability_margin
from vg_drake.analysis.figures import StabilityPanel, stability_maps_figure
from vg_drake.analysis.passivity import passivity_report
from vg_drake.analysis.subsystems import virtual_robot_model
from vg_drake.diagrams.controller import operator_hand
from vg_drake.files import save_figure
from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.guides.stability import worst_cases
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import VirtualRobotConfig
from vg_drake.tasks.buzzwire.passivity_report import ANALYSIS_Q, PORTS
from vg_drake.tasks.buzzwire.scenario import CELL_SCENARIO, BuzzWireScenario, load_scenario

# (period [s], link delay [ticks]): in-process at 1 ms; a cell at 1 ms and at 5 ms, one tick late.
RATES = ((0.001, 0), (0.001, 1), (0.005, 1))
TOOL_MASS_KG = 0.30  # the ring tool's (models/tools/ring_tool.urdf)


@dataclass(frozen=True)
class MarginRow:
    """One zone guide's loop at one rate: its worst-case gains and the margin (max |eig| - 1, < 0 stable)
    with the tool's inertia compensated (massless hand) and not (the hand carries the tool's mass)."""

    scenario: str
    guide: str
    stiffness: float
    damping: float
    cutoff: float
    time_step: float
    delay_ticks: int
    compensated: float
    uncompensated: float


def margin_rows(scenarios: dict[str, BuzzWireScenario]) -> list[MarginRow]:
    """Every zone guide of every scenario at every rate of RATES (the buzzwire policy's templates)."""
    from vg_drake.tasks.buzzwire.setup import buzzwire_setup

    rows = []
    for label, scenario in scenarios.items():
        setup = buzzwire_setup(scenario)
        hand = operator_hand(scenario.operator)
        for name, command in setup.policy.templates().items():
            case = worst_cases(command)[0]
            for time_step, delay in RATES:
                axis = CoupledAxis(
                    mass=case.mass,
                    damping=case.damping,
                    stiffness=case.stiffness,
                    time_step=time_step,
                    command_delay_ticks=delay,
                )
                margins = [
                    stability_margin(axis, HandImpedance(mass, hand.damping, hand.stiffness))
                    for mass in (0.0, TOOL_MASS_KG)
                ]
                rows.append(
                    MarginRow(
                        label,
                        name,
                        case.stiffness,
                        case.damping,
                        case.damping / case.mass,
                        time_step,
                        delay,
                        *margins,
                    )
                )
    return rows


@dataclass(frozen=True)
class PassivityAtRate:
    """The virtual robot's passivity at one rate and filter cutoff (translational port)."""

    time_step: float
    cutoff: float
    verdict: str
    onset_hz: float | None


def cell_passivity_rows(cutoffs=(400.0, 100.0), time_steps=(0.001, 0.005)) -> list[PassivityAtRate]:
    """The velocity-level virtual robot with the force filter (D = 20 N s/m, M = D / cutoff) at each rate:
    the verdict and the frequency where He G first turns negative (None: passive at every frequency)."""
    rows = []
    for time_step in time_steps:
        for cutoff in cutoffs:
            command = GuideCommand(
                X_WD=tool_pose("lwr4", ANALYSIS_Q),
                mass=AxisGains(translational=20.0 / cutoff, rotational=2.0 / cutoff),
            )
            config = VirtualRobotConfig(time_step=time_step, force_filter=True)
            model = virtual_robot_model(config, ANALYSIS_Q, command).port(PORTS["translation"])
            report = passivity_report(model)
            onset = report.frequency.onset_rad_per_s
            rows.append(
                PassivityAtRate(
                    time_step, cutoff, report.verdict, None if onset is None else onset / (2 * np.pi)
                )
            )
    return rows


def cell_stability_maps(points: int = 25) -> list[StabilityPanel]:
    """Stability maps over the hand's stiffness and damping at 5 ms with one tick of link delay, the paper's
    D = 20 N s/m with the 400 1/s and the 100 1/s filter, the tool's inertia compensated (massless hand) or
    not (the hand carries the tool's 0.3 kg)."""
    stiffness, damping = hand_grid(points)
    panels = []
    for mass in (0.0, TOOL_MASS_KG):
        for cutoff in (400.0, 100.0):
            axis = CoupledAxis(mass=20.0 / cutoff, damping=20.0, time_step=0.005, command_delay_ticks=1)
            for K, label in ((0.0, "free"), (2000.0, "K=2000")):
                margins = stability_map(replace(axis, stiffness=K), stiffness, damping, mass)
                title = f"5 ms + 1 tick, D/M={cutoff:g}, {label}\nhand mass {mass:g} kg"
                panels.append(StabilityPanel(title, stiffness, damping, margins))
    return panels


def _markdown(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def margins_table(rows: list[MarginRow]) -> str:
    header = ["scenario", "guide", "K [N/m]", "D [N s/m]", "D/M [1/s]", "rate", "margin, inertia removed"]
    header += ["margin, raw (tool 0.3 kg)"]

    def verdict(margin: float) -> str:
        return f"{margin:+.3f} ({'stable' if margin < 0 else 'UNSTABLE'})"

    body = [
        [
            row.scenario,
            row.guide,
            f"{row.stiffness:g}",
            f"{row.damping:g}",
            f"{row.cutoff:g}",
            f"{1e3 * row.time_step:g} ms" + (f" + {row.delay_ticks} tick" if row.delay_ticks else ""),
            verdict(row.compensated),
            verdict(row.uncompensated),
        ]
        for row in rows
    ]
    return _markdown(header, body)


def passivity_table(rows: list[PassivityAtRate]) -> str:
    body = [
        [
            f"{1e3 * row.time_step:g} ms",
            f"{row.cutoff:g}",
            row.verdict,
            "none" if row.onset_hz is None else f"{row.onset_hz:.1f} Hz",
        ]
        for row in rows
    ]
    return _markdown(["rate", "D/M [1/s]", "verdict (translation)", "He G < 0 from"], body)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--figure", metavar="FILE", help="also draw the 5 ms stability maps to FILE")
    args = parser.parse_args(argv)
    scenarios = {"default": load_scenario(arm="iiwa14"), "cell.yaml": load_scenario(CELL_SCENARIO)}
    print(margins_table(margin_rows(scenarios)))
    print()
    print(passivity_table(cell_passivity_rows()))
    if args.figure:
        figure = stability_maps_figure(cell_stability_maps(), columns=4)
        save_figure(figure, Path(args.figure))


if __name__ == "__main__":
    main()
