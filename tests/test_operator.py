"""The simulated operator's seeded imperfections (vg_drake.human.imperfections.Imperfections)."""

from dataclasses import replace

import numpy as np
import pytest

from vg_drake.human.imperfections import Imperfections, ImperfectionSettings

SETTINGS = ImperfectionSettings(tracking_error_m=0.003, tracking_error_time_s=0.5, tremor_amplitude_m=0.0003)


def errors(imperfections: Imperfections, times: np.ndarray) -> np.ndarray:
    return np.array([imperfections.lateral_error(t) for t in times])


def test_a_longer_run_extends_the_same_operator():
    """The same seed gives the same lateral error and tremor whatever the duration (so a 5 s run is the
    first 5 s of the 25 s run); another seed gives another operator."""
    short, long = Imperfections(SETTINGS, 3, 5.0), Imperfections(SETTINGS, 3, 25.0)
    times = np.arange(0.0, 5.0, 0.001)
    np.testing.assert_array_equal(errors(short, times), errors(long, times))
    np.testing.assert_array_equal(short.tremor(1.234), long.tremor(1.234))
    other = Imperfections(SETTINGS, 4, 5.0)
    assert np.abs(errors(other, times) - errors(short, times)).max() > 1e-3


def test_lateral_error_has_the_stated_deviation_correlation_and_rate():
    """The smoothed Ornstein-Uhlenbeck error (T = 0.5 s through a tau = 40 ms lag), over a long run (4000
    correlation times): standard deviation tracking_error_m (5 %); autocorrelation at lag T the filtered
    process's ``(T e^-1 - tau e^(-T/tau)) / (T - tau)`` = 0.400 (0.03); and a rate, rms
    ``sigma / sqrt(tau T)`` = 21 mm/s (5 %), where the unsmoothed path's 1 ms differences give
    ``sigma sqrt(2 / (T h))`` = 190 mm/s, a rate set by the step."""
    imperfections = Imperfections(SETTINGS, 0, 2000.0)
    e = errors(imperfections, np.arange(0.0, 2000.0, 0.001))[:, 0]
    sigma, T = SETTINGS.tracking_error_m, SETTINGS.tracking_error_time_s
    tau = SETTINGS.tracking_error_smoothing_s
    assert abs(e.std() / sigma - 1.0) < 0.05
    lag = int(T / 0.001)
    correlation = np.corrcoef(e[:-lag], e[lag:])[0, 1]
    assert abs(correlation - (T * np.exp(-1.0) - tau * np.exp(-T / tau)) / (T - tau)) < 0.03
    rate = np.diff(e) / 0.001
    assert np.sqrt(np.mean(rate**2)) == pytest.approx(sigma / np.sqrt(tau * T), rel=0.05)
    raw = Imperfections(replace(SETTINGS, tracking_error_smoothing_s=0.0), 0, 200.0)
    raw_rate = np.diff(errors(raw, np.arange(0.0, 200.0, 0.001))[:, 0]) / 0.001
    assert np.sqrt(np.mean(raw_rate**2)) == pytest.approx(sigma * np.sqrt(2 / (T * 0.001)), rel=0.05)


def test_tremor_amplitude_is_bounded_by_the_setting():
    """Three sinusoids of a third of tremor_amplitude_m each: never above the amplitude."""
    imperfections = Imperfections(SETTINGS, 1, 1.0)
    tremor = np.array([imperfections.tremor(t) for t in np.arange(0.0, 2.0, 0.0005)])
    assert np.abs(tremor).max() <= SETTINGS.tremor_amplitude_m + 1e-15
    assert np.abs(tremor).max() > 0.5 * SETTINGS.tremor_amplitude_m


def test_the_held_wrench_is_the_hand_law_at_the_plants_current_state():
    """HumanOperator's ``applied_wrench`` is a state output that each update writes for the next sample
    time; at a sample time (after the plant's step and the updates, where the plant and the loggers read
    it) it equals the hand law (operator_wrench) at that time, the operator's state and the tool's motion
    then, bit for bit: what an output computed on demand gave. Also at the start, from the initialization
    event. (Between samples it holds the next sample's value, which nothing reads: the plant is discrete.)"""
    from pydrake.systems.analysis import Simulator

    from vg_drake.human.law import operator_wrench
    from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_V
    from vg_drake.tasks.buzzwire.diagram import make_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    scenario = load_scenario(duration_s=0.5)
    diagram, _, _ = make_buzzwire(scenario)
    simulator = Simulator(diagram)
    simulator.Initialize()
    operator = diagram.GetSubsystemByName("operator")
    config = operator.operator  # the person the seed drew
    checked = 0
    for t in (0.0, 0.001, 0.137, 0.3, 0.499):
        if t > 0:
            simulator.AdvanceTo(t)
        context = operator.GetMyContextFromRoot(simulator.get_context())
        motion = operator.GetInputPort("tool_motion").Eval(context)
        expected = operator_wrench(
            context.get_discrete_state(0).value(),
            context.get_time(),
            operator.route.packed(),
            operator._imperfections.packed(),
            motion[MOTION_P],
            motion[MOTION_V][3:],
            config.hand_stiffness,
            config.hand_damping,
        )
        held = operator.GetOutputPort("applied_wrench").Eval(context)
        np.testing.assert_array_equal(held, expected, err_msg=f"t = {context.get_time()}")
        checked += np.abs(held).max() > 0.1
    assert checked >= 4  # the operator pushes: the comparison is not of zeros
