"""Injected F/T faults: the SensorFaults system's output per kind, and the Buzz-Wire controller living
through each kind (no NaN, joint speeds within the limits, recovery after the fault)."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.sensor_faults import FAULT_KINDS, SensorFault, SensorFaults
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario


class Ramp(LeafSystem):
    """F(t) = [t, 2t, 3t, 10t, 20t, 30t]: every reading tells the time it was taken at."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort(
            "y",
            BasicVector(6),
            lambda c, o: o.SetFromVector(c.get_time() * np.array([1, 2, 3, 10, 20, 30.0])),
        )


def faulted(fault: SensorFault, times):
    builder = DiagramBuilder()
    source = builder.AddSystem(Ramp())
    faults = builder.AddSystem(SensorFaults([fault]))
    builder.Connect(source.get_output_port(), faults.GetInputPort("wrench_in"))
    simulator = Simulator(builder.Build())
    context = faults.GetMyContextFromRoot(simulator.get_context())
    out = []
    for t in times:
        simulator.AdvanceTo(t)
        out.append(
            (
                faults.GetOutputPort("wrench_out").Eval(context).copy(),
                faults.GetOutputPort("sequence").Eval(context)[0],
            )
        )
    return out


RAMP = np.array([1, 2, 3, 10, 20, 30.0])


def test_each_fault_kind_changes_the_reading_as_documented_inside_its_window_only():
    """At t = 0.15 s inside a [0.1, 0.2) window and at 0.25 s after it, per kind (delay 20 ms, spike 1e6 N,
    drift 50 N/s, saturation 5)."""
    times = [0.05, 0.15, 0.25]
    expect = {
        "nan": np.full(6, np.nan),
        "spike": 0.15 * RAMP + np.r_[0, 0, 0, 1e6, 1e6, 1e6],
        "bias_drift": 0.15 * RAMP + np.r_[0, 0, 0, 2.5, 2.5, 2.5],
        "saturation": np.clip(0.15 * RAMP, -5, 5),
        "delay": 0.13 * RAMP,
        "dropout": 0.099 * RAMP,
    }
    for kind in FAULT_KINDS:
        (before, seq_before), (inside, seq_inside), (after, seq_after) = faulted(
            SensorFault(kind, 0.1, 0.1), times
        )
        np.testing.assert_allclose(before, 0.05 * RAMP, atol=1e-12, err_msg=kind)
        np.testing.assert_allclose(inside, expect[kind], atol=1e-9, err_msg=kind)
        np.testing.assert_allclose(after, 0.25 * RAMP, atol=1e-12, err_msg=kind)
        assert seq_before == 51 and seq_after == 251
        assert seq_inside == (100 if kind == "dropout" else 151), kind


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "hiccup"}, "kind must be one of"),
        ({"kind": "nan", "start_s": -1.0}, "start_s must be a non-negative"),
        ({"kind": "spike", "magnitude": float("nan")}, "magnitude must be a non-negative"),
    ],
)
def test_bad_faults_are_refused_naming_the_field(kwargs, message):
    """A fault with an unknown kind, a negative start or a NaN magnitude raises ValueError naming it."""
    with pytest.raises(ValueError, match=message):
        SensorFault(**kwargs)


@pytest.fixture(scope="module")
def healthy():
    metrics, record, _ = run_buzzwire(load_scenario(duration_s=2.5))
    return metrics, record


@pytest.mark.parametrize("kind", FAULT_KINDS)
def test_the_buzzwire_controller_lives_through_each_fault(kind, healthy):
    """The default run with the fault from 1.0 to 1.2 s: every recorded value finite, the joint speeds within
    the arm's limits, and the ring back on its way after it (within 1 cm of the healthy run's ring at
    2.5 s, 4 cm for the drifting bias); NaN, the 1e6 N spike and the dropout (a frozen sequence) are each
    one fault episode."""
    metrics, record, setup = run_buzzwire(
        load_scenario(duration_s=2.5), sensor_faults=[SensorFault(kind, 1.0, 0.2)]
    )
    for name in ("p_T", "joint_speed", "force"):
        assert np.all(np.isfinite(record[name])), (kind, name)
    plant = MultibodyPlant(time_step=0.0)
    add_arm_with_tool(plant, setup.scenario.arm)
    plant.Finalize()
    assert np.all(np.abs(record["joint_speed"]) <= plant.GetVelocityUpperLimits() + 1e-9)
    # A drifting bias (up to 10 N here) is a force the controller cannot tell from a hand's: it moves the ring
    # until the operator's 300 N/m hand pulls it back (10 N / 300 N/m = 3.3 cm).
    tolerance = 0.04 if kind == "bias_drift" else 0.01
    assert np.linalg.norm(record["p_T"][-1] - healthy[1]["p_T"][-1]) < tolerance
    assert metrics["fault_episodes"] == (1 if kind in ("nan", "spike", "dropout") else 0)
