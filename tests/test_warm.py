"""evaluate_leaves (the warm-up's split of its work): which outputs and updates of which leaves it runs."""

from pydrake.systems.framework import DiagramBuilder, LeafSystem

from vg_drake.diagrams.warm import evaluate_leaves
from vg_drake.warm_up import _not_the_law_output, _not_the_robot


class Counting(LeafSystem):
    """Counts its two outputs' and its periodic update's calls (its module makes it one of the package's
    leaves, which evaluate_leaves considers)."""

    __module__ = "vg_drake.tests_counting"

    def __init__(self):
        super().__init__()
        self.calls = {"a": 0, "b": 0, "update": 0}
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.001, 0.0, self._update)
        for name in ("a", "b"):
            self.DeclareVectorOutputPort(name, 1, lambda context, out, name=name: self._calc(name, out))

    def _calc(self, name, out):
        self.calls[name] += 1
        out.SetFromVector([0.0])

    def _update(self, context, discrete_state):
        self.calls["update"] += 1


def evaluated(output=lambda leaf, name: True, update=lambda leaf: True) -> dict:
    builder = DiagramBuilder()
    leaf = builder.AddSystem(Counting())
    diagram = builder.Build()
    evaluate_leaves(diagram, diagram.CreateDefaultContext(), output, update)
    return leaf.calls


def test_evaluate_leaves_runs_what_it_is_told():
    assert evaluated() == {"a": 1, "b": 1, "update": 1}
    assert evaluated(lambda leaf, name: False, lambda leaf: False) == {"a": 0, "b": 0, "update": 0}
    assert evaluated(update=lambda leaf: False) == {"a": 1, "b": 1, "update": 0}
    assert evaluated(lambda leaf, name: False) == {"a": 0, "b": 0, "update": 1}
    assert evaluated(lambda leaf, name: name == "b") == {"a": 0, "b": 1, "update": 1}


def test_the_task_part_leaves_the_law_to_the_robot_part():
    """The task part runs every leaf but the virtual robot whole, and the robot's outputs but virtual_force
    (which runs the law, the robot part's kernel)."""
    from vg_drake.diagrams.push import make_push_loop
    from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot

    diagram = make_push_loop("lwr4", "velocity", True)
    robot = next(s for s in diagram.GetSystems() if isinstance(s, AdmittanceVirtualRobot))
    other = Counting()
    assert not _not_the_robot(robot) and _not_the_robot(other)
    assert not _not_the_law_output(robot, "virtual_force")
    assert _not_the_law_output(robot, "virtual_tool") and _not_the_law_output(other, "virtual_force")
