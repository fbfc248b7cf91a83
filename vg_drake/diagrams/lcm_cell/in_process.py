"""Both ends of the link in one process (:mod:`vg_drake.diagrams.lcm_cell`): :func:`run_cell_in_process`,
deterministic and as fast as it goes, for tests and comparisons."""

from pydrake.lcm import DrakeLcm

from vg_drake.diagrams.lcm_cell.config import CellTask
from vg_drake.diagrams.lcm_cell.controller_end import CellController
from vg_drake.diagrams.lcm_cell.robot_sim import CellRun, cell_run, robot_sim_simulator
from vg_drake.systems.interactive_hand import SliderHand


def run_cell_in_process(
    cell: CellTask,
    duration_s: float,
    lcm_url: str = "memq://",
    *,
    status_stops_at: float | None = None,
    slider_hand: SliderHand | None = None,
) -> CellRun:
    """The simulated cell and the controller in one process over ``lcm_url`` (default memq://, in memory),
    as fast as it goes and deterministic: the cell's diagram steps at its 1 ms, and the controller ticks on
    each status it publishes (:meth:`CellController.serve` without the wall clock). ``status_stops_at``
    [s]: from then on the cell's statuses are dropped (a driver gone silent), the controller ticks once per
    period on the last one. ``slider_hand``: see :func:`run_controller`."""
    lcm, driver, task = DrakeLcm(lcm_url), cell.driver, cell.control
    diagram, simulator, robot = robot_sim_simulator(cell, lcm)
    simulator.Initialize()
    controller = CellController(task, driver, lcm, task.q0, cell.control_period_s, slider_hand)
    step = robot.station.GetSubsystemByName("plant").time_step()
    steps_per_tick = round(cell.control_period_s / step)
    for k in range(1, round(duration_s / step) + 1):
        simulator.AdvanceTo(k * step)
        lcm.HandleSubscriptions(0)
        silent = status_stops_at is not None and k * step >= status_stops_at
        if silent:
            controller.listening = False
            if k % steps_per_tick == 0:
                controller.tick()
        elif controller.new_status:
            controller.tick()
    return cell_run(diagram, simulator, controller, robot)
