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


@pytest.fixture
def wiring_floor(monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import wiring_floor

    return wiring_floor


def _python_calls(evaluate) -> int:
    """How many Python functions run while ``evaluate()`` runs (itself not counted)."""
    import sys

    calls = []

    def profile(frame, event, arg):
        if event == "call" and frame.f_code is not evaluate.__code__:
            calls.append(frame.f_code.co_name)

    sys.setprofile(profile)
    try:
        evaluate()
    finally:
        sys.setprofile(None)
    return len(calls)


def test_the_least_wiring_reads_its_ports_without_python(wiring_floor):
    """In the state_outputs wiring every block's output is a state output (reading it runs no Python
    function: a new context's outputs are Drake's copies of the state), where the packed wiring's outputs
    are Python callbacks; both run and keep the start posture."""
    counts = {}
    for wiring in ("packed", "state_outputs"):
        diagram = wiring_floor.build(wiring)
        blocks = [s for s in _leaves(diagram) if isinstance(s, wiring_floor.Block)]
        assert len(blocks) == 4
        context = diagram.CreateDefaultContext()
        ports = [
            (block.get_output_port(k), block.GetMyContextFromRoot(context))
            for block in blocks
            for k in range(block.num_output_ports())
            if block.get_output_port(k).get_name() != "state"
        ]
        counts[wiring] = sum(_python_calls(lambda port=port, c=c: port.Eval(c)) for port, c in ports)
        final = _run(diagram, 0.05)
        (robot,) = [b for b in blocks if b.HasOutputPort("state")]
        np.testing.assert_array_equal(
            robot.GetOutputPort("state").Eval(robot.GetMyContextFromRoot(final)), np.r_[Q0, np.zeros(7)]
        )
    assert counts["state_outputs"] == 0
    assert counts["packed"] >= 4


def test_an_unknown_wiring_is_refused(wiring_floor):
    with pytest.raises(ValueError, match=r"wiring must be one of .*'loose'"):
        wiring_floor.build("loose")


def test_the_bare_plant_is_the_lwr_plant_alone(monkeypatch):
    """The yardstick is one MultibodyPlant (Drake's C++), discrete at 1 ms, with the LWR's 7 joints, run
    past its start."""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import report
    from pydrake.multibody.plant import MultibodyPlant

    simulator = report.bare_plant_simulator()
    plant = simulator.get_system()
    assert isinstance(plant, MultibodyPlant)
    assert plant.time_step() == report.BARE_PLANT_STEP_S == 0.001
    assert plant.num_positions() == 7
    assert simulator.get_context().get_time() == pytest.approx(0.1)


def test_the_bare_plant_alongside_times_each_chunk_against_the_slice_before_it(monkeypatch):
    """BarePlantAlongside, called after each chunk of a run, keeps one run time and one bare-plant time a
    chunk after the first (the slices out of the run's time), with its slice's steps really simulated;
    the ratio is the median of the chunks' ratios."""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import report

    clock = iter(np.arange(0.0, 100.0, 1.0))  # perf_counter: one second later at every reading
    alongside = report.BarePlantAlongside(chunk_s=0.1, slice_steps=10)
    monkeypatch.setattr(report.time, "perf_counter", lambda: next(clock))
    for _ in range(4):
        assert alongside(0.0, None, None) is False
    # Each call reads the clock four times: the chunk's end, the slice's start and end, and the mark the
    # next chunk starts from: a chunk is 1 s over 100 steps, a slice 1 s over 10 steps.
    assert alongside.run_us == [1e4, 1e4, 1e4]
    assert alongside.bare_us == [1e5, 1e5, 1e5]
    assert alongside.ratio() == pytest.approx(0.1)
    plant_time = alongside._simulator.get_context().get_time()
    assert plant_time == pytest.approx(0.1 + 4 * 10 * report.BARE_PLANT_STEP_S)
    with pytest.raises(ValueError, match="no chunk was timed"):
        report.BarePlantAlongside(chunk_s=0.1).ratio()


def test_timing_against_the_bare_plant_adds_it_to_the_same_rounds(monkeypatch):
    """timed_against_bare_plant runs the bare plant in the simulators' rounds: every simulator advances by
    the rounds' time, the bare plant is in the result at ratio 1, and each entry's median is at least its
    best."""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import report

    other = report.bare_plant_simulator()
    results = report.timed_against_bare_plant({"other": other}, rounds=3, duration_s=0.01, period_s=0.001)
    assert set(results) == {"other", "bare_plant"}
    assert results["bare_plant"]["bare_plant_steps"] == 1.0 and results["other"]["bare_plant_steps"] > 0.0
    assert all(row["median_us_per_step"] >= row["best_us_per_step"] > 0.0 for row in results.values())
    assert other.get_context().get_time() == pytest.approx(0.1 + 3 * 0.01)
