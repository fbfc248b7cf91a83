"""Diagram factories, for any task: the arm station, the guided controller (a task gives it a
:class:`ControlTask`), the task simulation that wires both to a hand, the cell over LCM (a
:class:`CellTask`), and the Meshcat scene's parts."""

from vg_drake.diagrams.admittance_loop import make_admittance_loop, make_scripted_wrench
from vg_drake.diagrams.controller import (
    AdmittanceSettings,
    ControllerConfig,
    ControlTask,
    check_gains,
    make_controller,
)
from vg_drake.diagrams.lcm_cell import (
    CellTask,
    DriverConfig,
    run_cell_in_process,
    run_controller,
    run_robot_sim,
)
from vg_drake.diagrams.simulation import (
    END_TOLERANCE_M,
    TaskSimulation,
    make_task_simulation,
    run_task_simulation,
    task_metrics,
)
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.task_scenario import TaskScenario
from vg_drake.diagrams.visualization import add_arm_visuals, draw_path, frame_the_task
from vg_drake.diagrams.wiring import connect_operator, connect_station

__all__ = [
    "END_TOLERANCE_M",
    "AdmittanceSettings",
    "CellTask",
    "ControlTask",
    "ControllerConfig",
    "DriverConfig",
    "StationConfig",
    "TaskScenario",
    "TaskSimulation",
    "add_arm_visuals",
    "check_gains",
    "connect_operator",
    "connect_station",
    "draw_path",
    "frame_the_task",
    "make_admittance_loop",
    "make_arm_station",
    "make_controller",
    "make_scripted_wrench",
    "make_task_simulation",
    "run_cell_in_process",
    "run_controller",
    "run_robot_sim",
    "run_task_simulation",
    "task_metrics",
]
