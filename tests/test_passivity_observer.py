"""The energy through a port: PassivityObserver (online) and port_energy (from samples), against the
closed form for a known power signal and against each other."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vg_drake.guides.energy import port_energy
from vg_drake.systems.passivity_observer import PassivityObserver

from .conftest import FunctionSource


def observer_energy(duration_s: float) -> float:
    """The observer's energy after ``duration_s`` at 1 kHz for F = [0, 0, 0, 2 sin t, 0, 3] and
    V = [0, 0, 0, cos t, 0, 0.1]."""
    builder = DiagramBuilder()
    observer = builder.AddSystem(PassivityObserver(0.001))
    wrench = builder.AddSystem(FunctionSource(6, lambda t: [0, 0, 0, 2 * np.sin(t), 0, 3.0]))
    velocity = builder.AddSystem(FunctionSource(6, lambda t: [0, 0, 0, np.cos(t), 0, 0.1]))
    builder.Connect(wrench.get_output_port(), observer.GetInputPort("wrench"))
    builder.Connect(velocity.get_output_port(), observer.GetInputPort("velocity"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(duration_s)
    context = observer.GetMyContextFromRoot(simulator.get_context())
    return observer.GetOutputPort("energy").Eval(context)[0]


def test_energy_is_the_integral_of_the_power():
    """Power sin 2t + 0.3, energy (1 - cos 2t) / 2 + 0.3 t; the 1 kHz rectangle sum is within
    h max|power'| t = 2 mJ of it at 1 s."""
    assert observer_energy(1.0) == pytest.approx((1 - np.cos(2.0)) / 2 + 0.3, abs=2e-3)


def test_port_energy_of_samples_is_the_observer_sum():
    """port_energy of the 1 kHz samples of the same signals at t_k = k h: E[k] is the rectangle sum over
    the samples before t_k (to 1e-12), and its last value is the observer's energy at 1 s."""
    h = 0.001
    t = h * np.arange(1000)
    F = np.zeros((1000, 6))
    V = np.zeros((1000, 6))
    F[:, 3], F[:, 5], V[:, 3], V[:, 5] = 2 * np.sin(t), 3.0, np.cos(t), 0.1
    energy = port_energy(F, V, h)
    assert energy.shape == (1001,) and energy[0] == 0.0
    np.testing.assert_allclose(energy[1:], np.cumsum(h * (np.sin(2 * t) + 0.3)), rtol=1e-12)
    assert energy[-1] == pytest.approx(observer_energy(1.0), rel=1e-12)


def test_bad_time_step_is_rejected():
    with pytest.raises(ValueError, match=r"time_step must be positive, got 0\.0"):
        PassivityObserver(0.0)
    with pytest.raises(ValueError, match=r"time_step must be positive, got -1"):
        port_energy(np.zeros((2, 6)), np.zeros((2, 6)), -1)
    with pytest.raises(ValueError, match=r"equal k x n arrays, got \(2, 6\) and \(3, 6\)"):
        port_energy(np.zeros((2, 6)), np.zeros((3, 6)), 0.001)
