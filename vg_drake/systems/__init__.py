"""The LeafSystems of the paper's Fig. 1 and the station's sensors, one per module: the human force source
(:class:`HumanOperator`, the interactive hands), the admittance virtual robot, the guide selector, the path
proxy, and the F/T sensor, frame kinematics, watchdog and fault injection around them."""

from vg_drake.systems.cell_watchdog import CellWatchdog, WatchdogConfig
from vg_drake.systems.ft_sensor import ForceTorqueSensor, ToolLoadCompensation
from vg_drake.systems.guide_selector import GuideSelector
from vg_drake.systems.human import HumanOperator
from vg_drake.systems.interactive_hand import InteractiveHand, SliderHand, TeleopHand
from vg_drake.systems.path_proxy import PathProxy, PathProxyConfig
from vg_drake.systems.sensor_faults import SensorFault, SensorFaults
from vg_drake.systems.tool_kinematics import FrameKinematics
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

__all__ = [
    "AdmittanceVirtualRobot",
    "CellWatchdog",
    "ForceTorqueSensor",
    "FrameKinematics",
    "GuideSelector",
    "HumanOperator",
    "InteractiveHand",
    "PathProxy",
    "PathProxyConfig",
    "SensorFault",
    "SensorFaults",
    "SliderHand",
    "TeleopHand",
    "ToolLoadCompensation",
    "VirtualRobotConfig",
    "WatchdogConfig",
]
