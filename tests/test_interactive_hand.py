"""InteractiveHand: the sliders move the hand target, and the hand pulls the ring towards it."""

import numpy as np
import pytest
from pydrake.geometry import StartMeshcat

from vg_drake.systems.interactive_hand import SLIDERS, InteractiveHand


def test_sliders_set_the_hand_and_the_impedance_pulls_the_ring():
    """With the x slider at 0.05 m the hand pulls a ring at the start with K_h * 0.05 N along W x, less the
    damping of its velocity."""
    meshcat = StartMeshcat()
    start = np.array([0.5, -0.2, 0.4])
    hand = InteractiveHand(meshcat, start, stiffness=300.0, damping=15.0)
    context = hand.CreateDefaultContext()
    at_start = np.r_[start, np.eye(3).ravel(), 0, 0, 0, 0.0, 0.1, 0.0]  # tool_motion: [p | R | V]
    hand.GetInputPort("tool_motion").FixValue(context, at_start)
    np.testing.assert_allclose(hand.GetOutputPort("applied_wrench").Eval(context), [0, 0, 0, 0, -1.5, 0])
    meshcat.SetSliderValue(SLIDERS[0], 0.05)
    context.SetTime(0.001)  # a new evaluation reads the slider again
    hand.GetInputPort("tool_motion").FixValue(context, np.r_[start, np.eye(3).ravel(), np.zeros(6)])
    np.testing.assert_allclose(hand.GetOutputPort("applied_wrench").Eval(context), [0, 0, 0, 15.0, 0, 0])


def test_bad_impedance_is_rejected():
    """Non-positive stiffness is refused, naming it."""
    with pytest.raises(ValueError, match="stiffness must be > 0"):
        InteractiveHand(StartMeshcat(), np.zeros(3), stiffness=0.0)


def test_buzzwire_runs_with_the_interactive_hand():
    """The Buzz-Wire diagram takes the interactive hand in place of the operator; with the sliders at rest
    the ring stays where it started (0.2 s, within 1 mm) in zone A."""
    from pydrake.systems.analysis import Simulator

    from vg_drake.tasks.buzzwire.diagram import make_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    meshcat = StartMeshcat()
    diagram, setup, recorder = make_buzzwire(load_scenario(duration_s=0.2), meshcat, interactive=True)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.2)
    record = recorder.record.arrays()
    np.testing.assert_allclose(record["p_T"][-1], setup.p_start, atol=1e-3)
    assert set(record["zone"]) == {0}
    with pytest.raises(ValueError, match="interactive=True needs a meshcat"):
        make_buzzwire(load_scenario(), None, interactive=True)
