"""The LeafSystems of the paper's Fig. 1 and the station's sensors, one per module: the human force source
(:class:`HumanOperator`, the interactive hands), the admittance virtual robot, the guide selector, the path
proxy, and around them the station's tool interface (the hand's wrench, the F/T sensor, the tool's motion),
and fault injection. (The arm watchdog is part of the virtual robot: :mod:`vg_drake.guides.arm_watchdog`.)"""

from vg_drake.systems.ft_sensor import ForceTorqueSensorModel, ToolLoadCompensation
from vg_drake.systems.guide_selector import GuideSelector
from vg_drake.systems.human import HumanOperator
from vg_drake.systems.interactive_hand import InteractiveHand, SliderHand, TeleopHand
from vg_drake.systems.path_proxy import PathProxy, PathProxyConfig
from vg_drake.systems.sensor_faults import SensorFault, SensorFaults
from vg_drake.systems.tool_interface import ToolInterface
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

__all__ = [
    "AdmittanceVirtualRobot",
    "ForceTorqueSensorModel",
    "GuideSelector",
    "HumanOperator",
    "InteractiveHand",
    "PathProxy",
    "PathProxyConfig",
    "SensorFault",
    "SensorFaults",
    "SliderHand",
    "TeleopHand",
    "ToolInterface",
    "ToolLoadCompensation",
    "VirtualRobotConfig",
]
