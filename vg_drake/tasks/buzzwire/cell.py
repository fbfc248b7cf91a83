"""The Buzz-Wire task on an iiwa cell over LCM (:mod:`vg_drake.diagrams.lcm_cell`): :func:`buzzwire_cell`
is what ``vg-drake controller`` and ``vg-drake robot-sim`` run."""

from vg_drake.diagrams.lcm_cell import CellTask, require_cell_arm
from vg_drake.systems.human import HumanOperator
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup


def buzzwire_cell(scenario: BuzzWireScenario) -> CellTask:
    """The cell's view of a Buzz-Wire scenario: its controller task, the scenario's driver section and
    duration, and its simulated operator (for ``vg-drake robot-sim``). The scenario's arm must be the
    iiwa14."""
    require_cell_arm(scenario.arm)
    setup = buzzwire_setup(scenario)
    return CellTask(
        control=setup.control_task(),
        driver=scenario.driver,
        control_period_s=scenario.control_period_s,
        duration_s=scenario.duration_s,
        make_operator=lambda: HumanOperator(setup.route, scenario.operator, duration_s=scenario.duration_s),
    )
