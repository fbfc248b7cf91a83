"""The parts that benchmarks/push_floor.py times are what its docstring says: the plant and controller hold
the start posture with no Python system, the free-math virtual robot keeps its state, and the F/T reading
is read every step where the benchmark claims it is."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import VectorLogSink

from vg_drake.diagrams.station import StationConfig

Q0 = np.asarray(StationConfig().q0)


@pytest.fixture
def push_floor(monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import push_floor

    return push_floor


def _leaves(diagram) -> list:
    return [s for s in diagram.GetSystems() if not hasattr(s, "GetSystems")]


def _run(diagram, duration_s=0.02):
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration_s)
    return simulator.get_context()


def test_plant_and_controller_is_drakes_cpp_only_and_holds_the_posture(push_floor):
    """No Python LeafSystem in the C++ part; the arm stays at q0 to 1e-6 rad over 20 ms."""
    diagram = push_floor.build("plant_and_controller")
    assert all(type(system).__module__.startswith("pydrake") for system in _leaves(diagram))
    context = _run(diagram)
    plant = diagram.GetSubsystemByName("plant")
    q = plant.GetPositions(plant.GetMyContextFromRoot(context))
    np.testing.assert_allclose(q, Q0, atol=1e-6)


def test_station_and_ft_logs_the_reading_every_step(push_floor):
    """The logger of measured_wrench holds one sample per 1 ms step."""
    diagram = push_floor.build("station_and_ft")
    (sink,) = [s for s in diagram.GetSystems() if isinstance(s, VectorLogSink)]
    context = _run(diagram)
    log = sink.GetLog(sink.GetMyContextFromRoot(context))
    assert log.data().shape == (6, 21)
    np.testing.assert_allclose(np.diff(log.sample_times()), push_floor.PERIOD_S, atol=1e-12)


def test_the_free_math_robot_keeps_the_start_posture(push_floor):
    """push_free_math's virtual robot commands [q0; 0] throughout while the scripted hand pushes."""
    diagram = push_floor.build("push_free_math")
    context = _run(diagram, 0.3)
    (robot,) = [s for s in _leaves(diagram) if isinstance(s, push_floor.Block)]
    np.testing.assert_array_equal(
        robot.GetOutputPort("state").Eval(robot.GetMyContextFromRoot(context)), np.r_[Q0, np.zeros(7)]
    )


def test_an_unknown_part_is_refused(push_floor):
    """A part the benchmark does not know is a ValueError naming it."""
    with pytest.raises(ValueError, match=r"part must be one of .*'pusher'"):
        push_floor.build("pusher")
