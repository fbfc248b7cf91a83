"""The simulated operator's motor-control laws, each against the law it implements (vg_drake.human.motor;
the operator's law in vg_drake.systems.human), and its population of people (vg_drake.human.population)."""

from dataclasses import replace

import numpy as np
import pytest

from vg_drake.human.config import OperatorConfig
from vg_drake.human.imperfections import Imperfections, ImperfectionSettings
from vg_drake.human.law import (
    CO_CONTRACTION,
    HAND_ERROR2,
    OPERATOR_STATE,
    RING_ERROR2,
    T_HAND,
    operator_wrench,
    perceived_width,
)
from vg_drake.human.motor import MINIMUM_JERK_PEAK_TO_MEAN, fitts_duration, minimum_jerk, power_law_factor
from vg_drake.human.population import TRAITS, traits_of
from vg_drake.human.route import Leg, Route
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

WIRES = ("wire_default", "wire_s_bend")
WIDTHS_M = (0.006, 0.009, 0.013, 0.02)  # tunnel widths 2 (ring - wire): all narrower than v_pref b_s asks


def unguided_run(
    seed: int, wire: str = "wire_default", width_m: float | None = None, duration_s: float = 60.0
):
    scenario = load_scenario(guides="none", duration_s=duration_s)
    scenario.operator.seed = seed
    scenario.wire.csv = f"package://vg_drake/buzzwire/{wire}.csv"
    if width_m is not None:
        scenario.wire.ring_inner_radius_m = scenario.wire.wire_radius_m + width_m / 2
    return run_buzzwire(scenario, until_complete=duration_s > 5)


def test_minimum_jerk_profile():
    """Flash and Hogan's profile: from 0 to 1 with zero speed and acceleration at both ends, the speed
    peaked at mid-movement at 1.875 times its mean (central differences, 1e-6 of the normalized time)."""
    assert minimum_jerk(0.0) == 0.0 and minimum_jerk(1.0) == 1.0 and minimum_jerk(0.5) == pytest.approx(0.5)
    tau = np.linspace(0.0, 1.0, 100001)
    x = np.array([minimum_jerk(t) for t in tau])
    speed = np.gradient(x, tau)
    assert tau[np.argmax(speed)] == pytest.approx(0.5, abs=1e-4)
    assert speed.max() / 1.0 == pytest.approx(MINIMUM_JERK_PEAK_TO_MEAN, rel=1e-6)
    assert abs(speed[0]) < 1e-6 and abs(speed[-1]) < 1e-6
    acceleration = np.gradient(speed, tau)
    assert abs(acceleration[1]) < 1e-3 and abs(acceleration[-2]) < 1e-3
    assert minimum_jerk(-0.3) == 0.0 and minimum_jerk(1.7) == 1.0


def test_fitts_and_power_law_formulas():
    """Fitts' Shannon form and the power law's factor, at values worked by hand."""
    assert fitts_duration(0.3, 0.02, 0.1, 0.2) == pytest.approx(0.1 + 0.2 * 4.0)  # log2(16) = 4 bits
    assert power_law_factor(0.0, 2.0, 1 / 3) == 1.0
    assert power_law_factor(14.0, 2.0, 1 / 3) == pytest.approx(0.5)  # (1 + 7)^(-1/3)


def test_reach_legs_are_minimum_jerk_movements_of_fitts_duration():
    """The first leg (start to p_A, 7.8 cm to a 2 cm target): the intended point moves in Fitts' time of the
    drawn person, its speed (10 ms differences of the recorded progress) peaked at mid-movement (within one
    sample) at 1.875 times the mean (2 %: the differences); the ring, pushed through the hand's impedance
    and the admittance, lags but keeps the bell: its speed along the leg matches the profile delayed by its
    best lag with a correlation of 0.95 or more, peaked at 1.6-2.15 times the intended mean speed."""
    _, record, setup = unguided_run(0, duration_s=1.5)
    scenario = load_scenario()
    person = scenario.operator.individual()
    reach = setup.route.legs[0]
    expected = fitts_duration(
        reach.length(), reach.width, person.fitts_intercept_s, person.fitts_slope_s_per_bit
    )
    t, sigma = record["t"], record["progress"].ravel()
    end = setup.route.legs[0].length()
    done = t[np.argmax(sigma >= end - 1e-12)]
    assert done == pytest.approx(expected, abs=0.011)
    inside = t <= done
    speed = np.gradient(sigma, t)[inside]
    mean = end / done
    assert speed.max() / mean == pytest.approx(MINIMUM_JERK_PEAK_TO_MEAN, rel=0.02)
    assert t[inside][np.argmax(speed)] == pytest.approx(done / 2, abs=0.011)
    direction = (reach.end - reach.start) / reach.length()
    along = record["v_T"] @ direction
    window = t <= done + 0.3
    profile = lambda lag: np.array(  # noqa: E731
        [30 * u**2 * (1 - u) ** 2 * mean if 0 <= u <= 1 else 0.0 for u in (t[window] - lag) / done]
    )
    correlation = max(np.corrcoef(profile(lag), along[window])[0, 1] for lag in np.arange(0.0, 0.2, 0.005))
    print(
        f"reach: {done:.2f} s (Fitts {expected:.3f} s), intended peak/mean {speed.max() / mean:.3f}, "
        f"ring peak/mean {along[window].max() / mean:.3f}, correlation {correlation:.3f}"
    )
    assert correlation >= 0.95
    assert 1.6 <= along[window].max() / mean <= 2.15


def test_unguided_completion_time_follows_the_steering_law():
    """Accot and Zhai's steering law, T = a + b L / W: unguided runs of the default person (seed 0) on both
    wires (0.42 and 0.30 m) through four tunnel widths W = 2 (ring - wire) of 6-20 mm: the completion times
    fit a line in L / W with R^2 >= 0.9 and a positive slope, of the order of the steering time (the wire is
    done twice, slowed in bends: between 1 and 4 times b_s). The narrowest ring takes longest on each wire."""
    person = load_scenario().operator.individual()
    rows = []
    for wire in WIRES:
        for width in WIDTHS_M:
            metrics, _, setup = unguided_run(0, wire, width)
            assert metrics["completed"], (wire, width)
            rows.append((setup.path.length / width, metrics["completion_time_s"], wire))
    x = np.array([r[0] for r in rows])
    y = np.array([r[1] for r in rows])
    slope, intercept = np.polyfit(x, y, 1)
    r2 = 1.0 - np.sum((y - (slope * x + intercept)) ** 2) / np.sum((y - y.mean()) ** 2)
    b_s = person.steering_time_s
    print(f"steering: T = {intercept:.2f} s + {slope:.4f} s x L/W, R^2 = {r2:.3f}, b_s = {b_s:.4f} s")
    print("steering runs (L/W, T [s], wire):", [(round(r[0], 1), r[1], r[2]) for r in rows])
    assert r2 >= 0.9, rows
    assert person.steering_time_s <= slope <= 4.0 * person.steering_time_s, (slope, person.steering_time_s)
    for wire in WIRES:
        times = [r[1] for r in rows if r[2] == wire]
        assert times[0] == max(times), rows


@pytest.mark.parametrize("seed", [0, 5])
def test_speed_along_the_wire_follows_the_power_law_of_curvature(seed):
    """The ring's speed on the forward leg (5 cm in from either end, unguided, the default ring) against the
    wire's curvature: ``log v`` against ``log(1 + kappa / alpha)`` has the slope -beta of the one-third power
    law within its published spread (exponents 0.25-0.4), and bends slow the ring (correlation below
    -0.7)."""
    _, record, setup = unguided_run(seed)
    alpha = load_scenario().operator.curvature_onset_per_m  # (a median of every person: not drawn)
    starts = [0.0, *np.cumsum([leg.length() for leg in setup.route.legs])]
    sigma = record["progress"].ravel()
    forward = (sigma > starts[2] + 0.05) & (sigma < starts[3] - 0.05)
    curvature = np.array([setup.route.curvature(value) for value in sigma[forward]])
    x = np.log1p(curvature / alpha)
    y = np.log(np.linalg.norm(record["v_T"][forward], axis=1))
    slope = np.polyfit(x, y, 1)[0]
    print(f"power law, seed {seed}: exponent {-slope:.3f}, correlation {np.corrcoef(x, y)[0, 1]:.3f}")
    assert 0.25 <= -slope <= 0.4, slope
    assert np.corrcoef(x, y)[0, 1] < -0.7


def test_the_population_keeps_every_person_within_the_published_ranges():
    """300 seeds: every drawn trait within its published range, and the hand's impedance at full
    co-contraction too (stiffness 100-1000 N/m, damping 5-40 N s/m); the traits' log-spread between people
    is the documented one (15 %: the draw is clipped at two deviations); spread 0 is the median person; the
    same seed the same person."""
    median = OperatorConfig()
    people = [traits_of(OperatorConfig(seed=seed)) for seed in range(300)]
    for trait in TRAITS:
        values = np.array([person[f"operator.{trait.field}"] for person in people])
        assert trait.low <= values.min() and values.max() <= trait.high, trait
        owner, _, leaf = trait.field.rpartition(".")
        centre = getattr(median.imperfections if owner else median, leaf)
        assert np.std(np.log(values / centre)) == pytest.approx(trait.spread, rel=0.15), trait
    stiffness = np.array([person["operator.stiffest_hand_stiffness"] for person in people])
    damping = np.array([person["operator.stiffest_hand_damping"] for person in people])
    assert 100.0 <= stiffness.min() and stiffness.max() <= 1000.0
    assert 5.0 <= damping.min() and damping.max() <= 40.0
    assert OperatorConfig(seed=7, individual_spread=0.0).individual() == replace(
        OperatorConfig(seed=7), individual_spread=0.0
    )
    assert traits_of(OperatorConfig(seed=7)) == traits_of(OperatorConfig(seed=7))
    assert traits_of(OperatorConfig(seed=7)) != traits_of(OperatorConfig(seed=8))


def test_the_perceived_width_widens_where_a_guide_holds_the_ring():
    """``W / clip(rms ring error / rms hand offset, 0.1, 1)``: the path's width where the ring strays as much
    as the hand (or more), five times it where the ring strays a fifth as much, at most ten times it."""
    state = np.zeros(OPERATOR_STATE.size)
    state[RING_ERROR2], state[HAND_ERROR2] = 9e-6, 9e-6
    assert perceived_width(state, 0.01) == pytest.approx(0.01)
    state[RING_ERROR2] = 4e-5
    assert perceived_width(state, 0.01) == pytest.approx(0.01)
    state[RING_ERROR2], state[HAND_ERROR2] = 0.0, 24e-6  # sqrt(1e-6 / 25e-6) = 1/5
    assert perceived_width(state, 0.01) == pytest.approx(0.05)
    state[HAND_ERROR2] = 1.0
    assert perceived_width(state, 0.01) == pytest.approx(0.1)


def test_the_motor_noise_grows_with_the_force():
    """Harris and Wolpert's signal-dependent noise: the wrench's noise is ``k |F| n(t)``, n of unit variance
    per axis (5 % over 200 s): doubling the hand's offset doubles the noise, k = 0 removes it."""
    settings = ImperfectionSettings(tracking_error_m=0.0, tremor_amplitude_m=0.0, force_noise_ratio=0.05)
    imperfections = Imperfections(settings, 3, 200.0)
    noise = np.array([imperfections.motor_noise(t) for t in np.arange(0.0, 200.0, 0.001)])
    np.testing.assert_allclose(noise.std(axis=0), 1.0, rtol=0.05)
    route = Route([Leg.line("one", [0.0, 0.0, 0.0], [0.1, 0.0, 0.0])])
    state = np.zeros(OPERATOR_STATE.size)
    state[T_HAND], state[CO_CONTRACTION] = 1.0, 1.0
    zero = np.zeros(3)
    packed = imperfections.packed()
    quiet = replace(settings, force_noise_ratio=0.0)
    quiet_packed = Imperfections(quiet, 3, 200.0).packed()
    t = 12.345
    for offset in (0.01, 0.02):
        p_T = np.array([0.0, offset, 0.0])
        noisy = operator_wrench(state, t, route.packed(), packed, p_T, zero, 300.0, 15.0)
        clean = operator_wrench(state, t, route.packed(), quiet_packed, p_T, zero, 300.0, 15.0)
        force = np.linalg.norm(clean[3:])
        assert force == pytest.approx(300.0 * offset)
        np.testing.assert_allclose(
            noisy[3:] - clean[3:], 0.05 * force * imperfections.motor_noise(t), atol=1e-12
        )
