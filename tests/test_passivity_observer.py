"""PassivityObserver: the energy through a port, against the closed form for a known power signal."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vg_drake.systems.passivity_observer import PassivityObserver

from .conftest import FunctionSource


def test_energy_is_the_integral_of_the_power():
    """F = [0, 0, 0, 2 sin t, 0, 3], V = [0, 0, 0, cos t, 0, 0.1]: power sin 2t + 0.3, energy
    (1 - cos 2t) / 2 + 0.3 t; the 1 kHz rectangle sum is within h max|power'| t = 2 mJ of it at 1 s."""
    builder = DiagramBuilder()
    observer = builder.AddSystem(PassivityObserver(0.001))
    wrench = builder.AddSystem(FunctionSource(6, lambda t: [0, 0, 0, 2 * np.sin(t), 0, 3.0]))
    velocity = builder.AddSystem(FunctionSource(6, lambda t: [0, 0, 0, np.cos(t), 0, 0.1]))
    builder.Connect(wrench.get_output_port(), observer.GetInputPort("wrench"))
    builder.Connect(velocity.get_output_port(), observer.GetInputPort("velocity"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(1.0)
    context = observer.GetMyContextFromRoot(simulator.get_context())
    energy = observer.GetOutputPort("energy").Eval(context)[0]
    assert energy == pytest.approx((1 - np.cos(2.0)) / 2 + 0.3, abs=2e-3)


def test_bad_time_step_is_rejected():
    with pytest.raises(ValueError, match=r"time_step must be positive, got 0\.0"):
        PassivityObserver(0.0)
