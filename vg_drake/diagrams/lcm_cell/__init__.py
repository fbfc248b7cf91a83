"""A task's controller on an iiwa cell over LCM, and a simulated cell behind the same protocol.

The protocol is drake-iiwa-driver's: the arm publishes ``lcmt_iiwa_status`` on ``IIWA_STATUS`` at its status
period (5 ms by default) and takes ``lcmt_iiwa_command`` (joint positions) on ``IIWA_COMMAND``; an F/T
sensor's driver publishes ``lcmt_force_torque`` (raw, in the sensor frame S) on ``FT_SENSOR``. Channel
names, rates and the URL are a :class:`DriverConfig` (a scenario's ``driver`` section). A task gives the
cell a :class:`CellTask`: its controller's :class:`~vg_drake.diagrams.controller.ControlTask`, the driver's
settings, the run's length and its simulated operator (Buzz-Wire: :func:`vg_drake.tasks.buzzwire.cell.
buzzwire_cell`).

- :class:`CellController` runs the controller (:func:`vg_drake.diagrams.controller.make_controller`, the
  same Diagram the in-process simulation runs) in its own Simulator on the statuses' clock (each status
  advances it by the control periods its utime moved on; a period without one ticks it anyway), its inputs
  from the latest status and F/T messages, and answers each status with the position command, stamped
  with the status's utime. A status whose utime went back (a restarted robot) is a new session: the start
  checks run again (:class:`ArmRestartedError`). It
  removes the tool's weight from the raw reading at the measured posture and holds (its watchdogs) on a
  stale status or F/T reading or an arm that does not follow.
- :func:`add_cell_robot_sim` is the simulated cell: the iiwa14 station (MultibodyPlant) with the simulated
  operator; it publishes the status at the status period and the F/T reading, computed from the simulated
  physics, and tracks the commanded positions (differentiated at the status period, as the driver's
  interpolation does).
- :func:`run_controller` and :func:`run_robot_sim` run either end at real time in its own process;
  :func:`run_cell_in_process` runs both in one process over ``memq://``, the cell's Simulator stepped and
  the controller ticked on each status, as fast as it goes (for tests and comparisons).

Start-up, either order: the simulated cell publishes its status at rest until the first command arrives
and only then starts its clock (and the operator); the controller waits for the first status
(``start_timeout_s``), refuses a measured posture farther than ``start_tolerance_rad`` from the task's
start on any joint (:class:`StartPostureError`), and starts its virtual robot at the measured posture, so
its first command is where the arm is.

The modules: :mod:`.config` (the settings, the task's view), :mod:`.controller_end`, :mod:`.robot_sim`,
:mod:`.in_process`, :mod:`.stops` (clean stops at real time) and :mod:`.figures` (the link's figures).
"""

from vg_drake.diagrams.lcm_cell.config import (
    CELL_ARM,
    DEFAULT_LCM_URL,
    ArmRestartedError,
    CellTask,
    DriverConfig,
    NoStatusError,
    StartPostureError,
    cell_controller_config,
    require_cell_arm,
)
from vg_drake.diagrams.lcm_cell.controller_end import (
    SILENT_TICK_PERIODS,
    CellController,
    ControllerRun,
    check_start_posture,
    run_controller,
    wait_for_status,
    wait_for_wrench,
)
from vg_drake.diagrams.lcm_cell.figures import (
    command_peaks,
    link_stats,
    wall_clock_speed,
)
from vg_drake.diagrams.lcm_cell.in_process import (
    run_cell_in_process,
)
from vg_drake.diagrams.lcm_cell.robot_sim import (
    CELL_LOG_PERIOD_S,
    CELL_STATE_LOG,
    RECEIVED_LOG,
    CellRun,
    LinkMonitor,
    RobotSim,
    add_cell_robot_sim,
    cell_run,
    robot_sim_simulator,
    run_robot_sim,
    status_at_rest,
    wrench_at_rest,
)
from vg_drake.diagrams.lcm_cell.stops import (
    CHUNK_S,
    Stop,
    advance,
)

__all__ = [
    "CELL_ARM",
    "CELL_LOG_PERIOD_S",
    "CELL_STATE_LOG",
    "CHUNK_S",
    "DEFAULT_LCM_URL",
    "RECEIVED_LOG",
    "SILENT_TICK_PERIODS",
    "ArmRestartedError",
    "CellController",
    "CellRun",
    "CellTask",
    "ControllerRun",
    "DriverConfig",
    "LinkMonitor",
    "NoStatusError",
    "RobotSim",
    "StartPostureError",
    "Stop",
    "add_cell_robot_sim",
    "advance",
    "cell_controller_config",
    "cell_run",
    "check_start_posture",
    "command_peaks",
    "link_stats",
    "require_cell_arm",
    "robot_sim_simulator",
    "run_cell_in_process",
    "run_controller",
    "run_robot_sim",
    "status_at_rest",
    "wait_for_status",
    "wait_for_wrench",
    "wall_clock_speed",
    "wrench_at_rest",
]
