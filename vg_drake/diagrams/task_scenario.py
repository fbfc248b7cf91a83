"""The fields every task's scenario has (:class:`TaskScenario`): a task's scenario dataclass extends it with
its own (the path, the zones, ...), so the guide mode, the run's length, the arm, the control period, the
virtual robot's dynamics and the simulated operator are declared, defaulted and checked once for every task,
and the simulation and the cell read the control period alike (:meth:`TaskScenario.controller_config`)."""

from dataclasses import dataclass, field
from typing import ClassVar

from vg_drake.diagrams.controller import AdmittanceSettings, ControllerConfig
from vg_drake.human.config import OperatorConfig
from vg_drake.robot.models import check_arm
from vg_drake.validation import require_positive_numbers


@dataclass
class TaskScenario:
    """One run of a task: the fields all tasks share (a task's scenario extends this; ``GUIDE_MODES``, a
    class attribute, lists its guide modes, the first its default).

    Attributes:
        guides: the task's guide mode (one of its ``GUIDE_MODES``).
        duration_s: simulated time [s] (the longest a run lasts).
        arm: "lwr4" or "iiwa14".
        control_period_s: the controller's period [s], in the simulation and on a cell alike.
        admittance: the virtual robot's dynamics and speed bounds. operator: the simulated operator.
    """

    GUIDE_MODES: ClassVar[tuple[str, ...]] = ()

    guides: str = ""
    duration_s: float = 25.0
    arm: str = "lwr4"
    control_period_s: float = ControllerConfig.control_period_s
    admittance: AdmittanceSettings = field(default_factory=AdmittanceSettings)
    operator: OperatorConfig = field(default_factory=OperatorConfig)

    def validate(self) -> None:
        """Raises ValueError naming the first bad shared field and its value (a task's ``validate`` calls
        this, then checks its own fields)."""
        if self.guides not in self.GUIDE_MODES:
            raise ValueError(f"guides must be one of {self.GUIDE_MODES}, got {self.guides!r}")
        require_positive_numbers(self, "scenario", "duration_s")
        check_arm(self.arm)
        self.controller_config().validate()
        self.admittance.validate()
        self.operator.validate()

    def controller_config(self) -> ControllerConfig:
        """The controller's settings of a simulated run (the cell's are the driver's, at the same period)."""
        return ControllerConfig(control_period_s=self.control_period_s)
