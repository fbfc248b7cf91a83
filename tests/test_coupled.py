"""The coupled hand-robot loop along one axis (vg_drake.analysis.coupled): the continuous loop against the
characteristic polynomial derived by hand, the sampled loop against the continuous one as h -> 0 and
against a brute-force integration of the same loop, and the stability maps."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.integrate

from vg_drake.analysis.coupled import (
    CoupledAxis,
    HandImpedance,
    continuous_loop,
    hand_grid,
    sampled_loop,
    stability_map,
    stability_margin,
)
from vg_drake.analysis.figures import stability_maps_figure, standard_stability_maps

AXIS = CoupledAxis(mass=0.05, damping=20.0, stiffness=200.0, time_step=0.001)
HAND = HandImpedance(mass=0.8, damping=12.0, stiffness=400.0)


def test_continuous_velocity_level_loop_has_the_hand_derived_poles():
    """Without the filter: X_v = F / (D s + K), X = R X_v with R = (kd s + kp) / (s^2 + kd s + kp), and
    F = -(m_h s^2 + B_h s + K_h) X, so the poles are the roots of
    (D s + K)(s^2 + kd s + kp) + (kd s + kp)(m_h s^2 + B_h s + K_h) (to 1e-8 relative)."""
    axis = replace(AXIS, force_filter=False, time_step=0.0)
    w = 2 * np.pi * axis.position_bandwidth_hz
    kp, kd = w * w, 2 * axis.position_damping_ratio * w
    D, K, m, B, Kh = axis.damping, axis.stiffness, HAND.mass, HAND.damping, HAND.stiffness
    polynomial = np.polyadd(np.polymul([D, K], [1.0, kd, kp]), np.polymul([kd, kp], [m, B, Kh]))
    expected = np.sort_complex(np.roots(polynomial))
    poles = np.sort_complex(np.linalg.eigvals(continuous_loop(axis, HAND)))
    np.testing.assert_allclose(poles, expected, rtol=1e-8)


@pytest.mark.parametrize(
    "level, force_filter", [("velocity", True), ("velocity", False), ("acceleration", False)]
)
def test_sampled_loop_tends_to_the_continuous_one(level, force_filter):
    """At h = 0.1 us the sampled loop's poles, log(z) / h, are the continuous loop's within 1 %. (The
    fastest, near -8800 1/s, converges slowest: through the hand mass the loop gain m_h k_d / D is 20, so
    its error is about 20 h |p|. The extra poles of the one-tick delays, far out on the left, are not
    matched.)"""
    axis = replace(AXIS, level=level, force_filter=force_filter, time_step=1e-7)
    z = np.linalg.eigvals(sampled_loop(axis, HAND))
    sampled = np.log(z[np.abs(z) > 1e-3].astype(complex)) / axis.time_step
    for pole in np.linalg.eigvals(continuous_loop(replace(axis, time_step=0.0), HAND)):
        nearest = sampled[np.argmin(np.abs(sampled - pole))]
        assert abs(nearest - pole) <= 0.01 * abs(pole)


def test_sampled_loop_matches_a_brute_force_integration():
    """The one-tick map against a direct simulation of the same loop: the virtual robot's update written
    out step by step, the arm and the hand integrated by RK45 (1e-10) under the held command, for 200
    ticks from a displaced state (to 1e-6 of the state's scale)."""
    axis, hand = replace(AXIS, force_filter=True), HAND
    h, M, D, K = axis.time_step, axis.mass, axis.damping, axis.stiffness
    w = 2 * np.pi * axis.position_bandwidth_hz
    kp, kd = w * w, 2 * w
    Phi = sampled_loop(axis, hand)
    state = np.array([0.01, 0.0, 0.0, 0.012, 0.0, 0.01, 0.0])  # x_v, v_v, F_hat, x, x', previous command
    x_v, v_v, F_hat, x, xd, x_v_prev, v_v_prev = state
    s = state.copy()
    for _ in range(200):
        F = -hand.stiffness * x - hand.damping * xd - hand.mass * (kp * (x_v_prev - x) + kd * (v_v_prev - xd))
        v_next = (F_hat - K * x_v) / D
        F_hat_next = F_hat + (1 - np.exp(-h * D / M)) * (F - F_hat)
        solution = scipy.integrate.solve_ivp(
            lambda t, z, xv=x_v, vv=v_v: [z[1], kp * (xv - z[0]) + kd * (vv - z[1])],
            (0.0, h),
            [x, xd],
            rtol=1e-10,
            atol=1e-14,
        )
        x_v_prev, v_v_prev = x_v, v_v
        x, xd = solution.y[:, -1]
        x_v, v_v, F_hat = x_v + h * v_next, v_next, F_hat_next
        s = Phi @ s
        np.testing.assert_allclose(
            s, [x_v, v_v, F_hat, x, xd, x_v_prev, v_v_prev], atol=1e-6 * 0.01, rtol=1e-6
        )


def test_sampling_destabilizes_a_loop_that_is_stable_in_continuous_time():
    """The paper's gains (D = 20 N s/m, D/M = 400 1/s) with a massless hand of damping 60 N s/m: stable in
    continuous time, unstable at 1 kHz (the hand's damping seen through a one-tick delay exceeds D); a
    heavier virtual damping D = 80 N s/m restores it."""
    hand = HandImpedance(mass=0.0, damping=60.0, stiffness=300.0)
    paper = CoupledAxis(mass=0.05, damping=20.0, stiffness=0.0, time_step=0.001)
    assert stability_margin(replace(paper, time_step=0.0), hand) < 0
    assert stability_margin(paper, hand) > 0
    assert stability_margin(replace(paper, damping=80.0, mass=0.2), hand) < 0


def test_stability_map_and_figure():
    """The map has one margin per (damping, stiffness) grid point, equal to stability_margin there; the
    standard maps give a real figure with one panel per map."""
    stiffness, damping = hand_grid(5)
    margins = stability_map(AXIS, stiffness, damping, 0.3)
    assert margins.shape == (5, 5)
    assert margins[2, 3] == stability_margin(AXIS, HandImpedance(0.3, damping[2], stiffness[3]))
    panels = standard_stability_maps(points=6)
    assert len(panels) == 15 and panels[0].stable_fraction == 1.0
    figure = stability_maps_figure(panels)
    assert len([a for a in figure.axes if a.get_visible()]) == 15


def test_bad_axis_is_rejected():
    with pytest.raises(ValueError, match=r"damping must be positive, got -1\.0"):
        stability_margin(replace(AXIS, damping=-1.0), HAND)
    with pytest.raises(ValueError, match="level must be 'velocity' or 'acceleration'"):
        stability_margin(replace(AXIS, level="jerk"), HAND)
