"""PathProxy (paper Eq. 49): terminal speed, saturation at the Eq. 42 bound, end stops, the joint bound,
outputs consistent with the path kinematics, and bad configuration."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from vg_drake.paths.proxy_law import braking_speed
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.kinematics import damped_inverse
from vg_drake.robot.speed_bounds import path_speed_bound
from vg_drake.systems.path_proxy import (
    PROXY_A,
    PROXY_P,
    PROXY_R,
    PROXY_S,
    PROXY_V,
    PathProxy,
    PathProxyConfig,
)

from .conftest import FunctionSource, lwr4_jacobian

LINE = RbfPath.fit(np.c_[np.linspace(0.5, 1.0, 200), np.zeros(200), np.full(200, 0.4)], num_kernels=10)
ARC_U = np.linspace(0.0, 1.0, 300)
ARC = RbfPath.fit(
    np.c_[0.6 + 0.15 * np.cos(np.pi * ARC_U), 0.15 * np.sin(np.pi * ARC_U), np.full(300, 0.4)], num_kernels=20
)
CONFIGS = {
    "continuous": PathProxyConfig(time_step=0.0),
    "1kHz": PathProxyConfig(time_step=0.001),
}


def run(path, config, wrench_W, duration, J_pinv=None, active=None):
    builder = DiagramBuilder()
    proxy = builder.AddSystem(PathProxy(path, config))
    wrench = builder.AddSystem(ConstantVectorSource(np.asarray(wrench_W, dtype=float)))
    builder.Connect(wrench.get_output_port(), proxy.GetInputPort("wrench"))
    if active is not None:
        flag = builder.AddSystem(FunctionSource(1, lambda t: [float(active(t))]))
        builder.Connect(flag.get_output_port(), proxy.GetInputPort("active"))
    if J_pinv is not None:
        inverse = builder.AddSystem(ConstantVectorSource(np.asarray(J_pinv, dtype=float).ravel()))
        builder.Connect(inverse.get_output_port(), proxy.GetInputPort("J_pinv"))
    logs = {}
    for name in ("s", "s_dot", "s_dot_max"):
        logs[name] = builder.AddSystem(VectorLogSink(1))
        builder.Connect(proxy.GetOutputPort(name), logs[name].get_input_port())
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(duration)
    root = simulator.get_context()
    data = {name: log.FindLog(root).data()[0] for name, log in logs.items()}
    data["t"] = logs["s"].FindLog(root).sample_times()
    return data, proxy, proxy.GetMyContextFromRoot(root)


def test_ports():
    """The documented ports with their sizes."""
    proxy = PathProxy(LINE)
    assert proxy.GetInputPort("wrench").size() == 6
    assert proxy.GetInputPort("J_pinv").size() == 42
    for name, size in [("V_WP", 6), ("A_WP", 6), ("s", 1), ("s_dot", 1), ("s_dot_max", 1)]:
        assert proxy.GetOutputPort(name).size() == size
    proxy.GetOutputPort("X_WP")


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_constant_push_reaches_the_terminal_speed(name):
    """Eq. 49 under a 2 N tangential push: s_dot(t) = k_s F / b_s (1 - exp(-b_s t / m_s)) = 0.1 m/s
    (below the 0.25 m/s bound), within 1 % of 0.1 m/s along the whole run."""
    config = CONFIGS[name]
    data, _, _ = run(LINE, config, [0, 0, 0, 2.0, 0, 0], duration=0.3)
    terminal = config.force_gain * 2.0 / config.damping
    expected = terminal * (1 - np.exp(-config.damping * data["t"] / config.mass))
    np.testing.assert_allclose(data["s_dot"], expected, atol=0.01 * terminal)
    assert data["s_dot"][-1] == pytest.approx(terminal, rel=1e-3)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_inactive_proxy_ignores_the_push_and_brakes_with_its_damping(name):
    """Pushed to 0.1 m/s, then made inactive at t0 = 0.3 s under the same push: s_dot decays as
    s_dot(t0) exp(-b_s (t - t0) / m_s) (Eq. 49 with F = 0 and s_dot_d = 0), within 1 % of s_dot(t0) (the
    sampled law is the exact exponential's Euler step: 2 % per step at 1 kHz, 0.3 % of it after 25 ms);
    it never jumps to zero in one step."""
    config = CONFIGS[name]
    t0 = 0.3
    data, _, _ = run(LINE, config, [0, 0, 0, 2.0, 0, 0], duration=0.45, active=lambda t: t < t0)
    after = data["t"] >= t0 + 0.001
    start = data["s_dot"][np.argmin(np.abs(data["t"] - t0))]
    expected = start * np.exp(-config.damping * (data["t"][after] - t0) / config.mass)
    np.testing.assert_allclose(data["s_dot"][after], expected, atol=0.01 * start)
    if config.time_step > 0:  # per step it loses b_s h / m_s = 4 % of its speed, never all of it
        assert (
            np.max(np.abs(np.diff(data["s_dot"][after])))
            <= config.damping * config.time_step / config.mass * start
        )
    assert data["s_dot"][-1] < 0.01 * start


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_hard_push_saturates_at_the_bound(name):
    """A 20 N push would give 1 m/s; s_dot climbs to the 0.25 m/s bound of Eq. 38 and never exceeds it."""
    data, _, _ = run(LINE, CONFIGS[name], [0, 0, 0, 20.0, 0, 0], duration=0.5)
    np.testing.assert_allclose(data["s_dot_max"], 0.25, rtol=1e-3)  # |J_sp| = 1 on the line
    assert np.max(data["s_dot"]) <= data["s_dot_max"].max() * (1 + 1e-9) + 1e-6
    assert data["s_dot"][-1] == pytest.approx(0.25, rel=2e-3)


@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_proxy_stops_at_both_ends_without_overshoot(direction):
    """Pushed into an end, s stays within [0, s_max] at every step and comes to rest at the end."""
    config = replace(CONFIGS["1kHz"], s0=LINE.length / 2)
    data, _, _ = run(LINE, config, [0, 0, 0, 5.0 * direction, 0, 0], duration=2.5)
    assert np.all(data["s"] >= 0.0) and np.all(data["s"] <= LINE.length)
    end = LINE.length if direction > 0 else 0.0
    assert data["s"][-1] == pytest.approx(end, abs=1e-6)
    assert abs(data["s_dot"][-1]) < 1e-6


@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_proxy_brakes_into_an_end_at_the_end_deceleration(direction):
    """At the 0.25 m/s bound into an end: it brakes along the discrete braking profile (braking_speed,
    a = end_deceleration = 2 m/s^2, to 1e-9) at a deceleration of a (to 1e-6) until the last
    2 a / end_gain^2 = 1.6 mm, where the exponential creep takes over at 2 a / end_gain = 0.08 m/s with
    end_gain times its speed, at most 2 a; with end_deceleration = inf (the creep alone) the same run
    stops at end_gain times 0.25 m/s, 12.5 m/s^2."""
    config = replace(CONFIGS["1kHz"], s0=LINE.length / 2)
    peaks = {}
    for a in (config.end_deceleration, np.inf):
        data, _, _ = run(LINE, replace(config, end_deceleration=a), [0, 0, 0, 20.0 * direction, 0, 0], 2.0)
        assert np.all(data["s"] >= 0.0) and np.all(data["s"] <= LINE.length)
        assert data["s"][-1] == pytest.approx(LINE.length if direction > 0 else 0.0, abs=1e-6)
        deceleration = np.abs(np.diff(data["s_dot"]))[data["t"][1:] > 0.1] / config.time_step
        peaks[a] = deceleration.max()  # after the run-up from rest to the bound
        if np.isfinite(a):
            # the speed of a step is capped at the distance before it
            before = (LINE.length - data["s"] if direction > 0 else data["s"])[:-1]
            speed = np.abs(data["s_dot"][1:])
            braking = (before > 2.0 * a / config.end_gain**2) & (speed < 0.249) & (data["t"][1:] > 0.1)
            assert braking.sum() > 50
            profile = [braking_speed(d, a, config.time_step) for d in before[braking]]
            np.testing.assert_allclose(speed[braking], profile, rtol=1e-9)
            assert np.max(np.abs(np.diff(speed))[braking[1:]]) / config.time_step <= a * (1 + 1e-6)
    assert peaks[config.end_deceleration] <= 2.0 * config.end_deceleration * 1.01
    assert peaks[np.inf] == pytest.approx(config.end_gain * 0.25, rel=0.02)


def test_joint_bound_uses_the_connected_inverse():
    """With J^# at the virtual robot's q connected, s_dot_max is Eq. 42 with it (here the joints bind)."""
    q = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
    J = lwr4_jacobian(q)
    config = replace(CONFIGS["1kHz"], joint_speed_limit=[0.2] * 7, path_speed_max_m_per_s=1.0)
    _, proxy, context = run(ARC, config, [0, 0, 0, 1.0, 0, 0], duration=0.05, J_pinv=damped_inverse(J).pinv)
    point = ARC.point(proxy.GetOutputPort("s").Eval(context)[0])
    expected = path_speed_bound(point.J_s, 1.0, 2.0, damped_inverse(J).pinv, np.full(7, 0.2))
    assert proxy.GetOutputPort("s_dot_max").Eval(context)[0] == pytest.approx(expected, rel=1e-9)
    assert expected < path_speed_bound(point.J_s, 1.0, 2.0)  # the joints are what binds here


def test_outputs_follow_the_path_kinematics():
    """X_WP = f(s), V_WP = J_s s_dot and A_WP = J_s s_ddot + dJ_s/ds s_dot^2 (Eq. 29-31) on an arc."""
    data, proxy, context = run(ARC, CONFIGS["1kHz"], [0, 0, 0, 0.0, 3.0, 0], duration=0.2)
    s, s_dot = data["s"][-1], data["s_dot"][-1]
    point = ARC.point(s)
    np.testing.assert_allclose(
        proxy.GetOutputPort("X_WP").Eval(context).GetAsMatrix4(), point.X_WP.GetAsMatrix4(), atol=1e-12
    )
    np.testing.assert_allclose(proxy.GetOutputPort("V_WP").Eval(context), point.J_s * s_dot, atol=1e-12)
    s_ddot = context.get_discrete_state(0).value()[2]
    np.testing.assert_allclose(
        proxy.GetOutputPort("A_WP").Eval(context), point.J_s * s_ddot + point.dJ_s * s_dot**2, atol=1e-12
    )
    assert s_dot > 0.05  # it was moving, on the curved part
    # proxy_state, the state output the update writes with s, holds the same pose, twist, acceleration and s
    # as the outputs computed from the state (exactly: the same kernels on the same numbers).
    packed = proxy.GetOutputPort("proxy_state").Eval(context)
    X_WP = proxy.GetOutputPort("X_WP").Eval(context)
    np.testing.assert_array_equal(packed[PROXY_R], X_WP.rotation().matrix().ravel())
    np.testing.assert_array_equal(packed[PROXY_P], X_WP.translation())
    np.testing.assert_array_equal(packed[PROXY_V], proxy.GetOutputPort("V_WP").Eval(context))
    np.testing.assert_allclose(packed[PROXY_A], proxy.GetOutputPort("A_WP").Eval(context), rtol=0, atol=1e-15)
    assert packed[PROXY_S] == s


def test_nan_wrench_pushes_nothing():
    """A NaN wrench is ignored: s stays put and nothing becomes NaN."""
    data, _, _ = run(LINE, replace(CONFIGS["1kHz"], s0=0.2), [np.nan] * 6, duration=0.1)
    assert np.all(np.isfinite(data["s"]))
    np.testing.assert_allclose(data["s"], 0.2)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("mass", 0.0, "mass must be positive, got 0.0"),
        ("damping", -1.0, "damping must be positive, got -1.0"),
        ("path_speed_max_m_per_s", np.nan, "path_speed_max_m_per_s must be positive, got nan"),
        ("force_gain", np.inf, "force_gain must be finite, got inf"),
        ("time_step", -0.001, "time_step must be >= 0, got -0.001"),
        ("end_gain", 2000.0, "end_gain \\* time_step must be <= 1"),
        ("end_deceleration", 0.0, "end_deceleration must be > 0 \\[m/s\\^2\\] \\(inf: none\\), got 0.0"),
        ("s0", 10.0, "s0 must lie on the path, in \\[0, .*\\] m, got 10.0"),
        ("arm", "ur5", "arm must be one of .*'ur5'"),
        ("joint_speed_limit", [1.0] * 3, "joint_speed_limit must be 7 positive speeds"),
    ],
)
def test_bad_configuration_is_rejected(field, value, message):
    """Each bad PathProxyConfig field raises ValueError naming it and showing the value."""
    with pytest.raises(ValueError, match=message):
        PathProxy(LINE, replace(PathProxyConfig(), **{field: value}))


def test_path_must_be_an_rbf_path():
    """Anything but an RbfPath is refused."""
    with pytest.raises(ValueError, match=r"path must be an RbfPath, got 'wire\.csv'"):
        PathProxy("wire.csv")


CIRCLE_A = np.linspace(0.0, 2 * np.pi, 240, endpoint=False)
CIRCLE = RbfPath.fit(
    np.c_[0.55 + 0.1 * np.cos(CIRCLE_A), 0.1 * np.sin(CIRCLE_A), np.full(240, 0.4)],
    num_kernels=24,
    closed=True,
)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_a_proxy_runs_laps_on_a_closed_path(name):
    """On a closed path (a 0.1 m circle) the proxy has no ends: driven at s_dot_d = 0.1 m/s it runs 2.4
    laps, s unwrapped (it counts the laps), at the terminal speed through every seam (no braking), and its
    pose is the path's at s mod length."""
    config = replace(CONFIGS[name], desired_speed=0.1)
    data, proxy, context = run(CIRCLE, config, [0.0] * 6, duration=15.0)
    s = data["s"]
    assert s[-1] == pytest.approx(1.5 - 0.1 * config.mass / config.damping, rel=1e-3)
    assert s[-1] > 2 * CIRCLE.length and np.all(np.diff(s) >= 0)
    steady = data["t"] > 0.5
    np.testing.assert_allclose(data["s_dot"][steady], 0.1, rtol=1e-3)  # (continuous: the integrator's error)
    X_WP = proxy.GetOutputPort("X_WP").Eval(context)
    expected = CIRCLE.point(s[-1] % CIRCLE.length).X_WP
    np.testing.assert_allclose(X_WP.GetAsMatrix4(), expected.GetAsMatrix4(), atol=1e-9)
    assert int(s[-1] // CIRCLE.length) == 2  # what a policy reads as the laps done
