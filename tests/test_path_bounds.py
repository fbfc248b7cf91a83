"""Path-velocity bounds (paper Eq. 37-42) against a brute-force search of the largest admissible s_dot."""

import numpy as np
import pytest

from vg_drake.robot.kinematics import damped_inverse
from vg_drake.robot.speed_bounds import joint_speed_bound, path_speed_bound, task_speed_bound

from .conftest import LWR4_POSITION_LIMITS, LWR4_SPEED_LIMITS, lwr4_jacobian

SPEED = LWR4_SPEED_LIMITS


def brute_force(J_s, J_pinv, p_dot_max, w_max, q_dot_max, top=20.0, count=400001):
    """The largest s_dot on a grid of 5e-5 m/s steps for which every constraint of Eq. 37 and 39 holds."""
    s_dot = np.linspace(0.0, top, count)
    ok = np.linalg.norm(np.outer(s_dot, J_s[3:]), axis=1) <= p_dot_max
    ok &= np.linalg.norm(np.outer(s_dot, J_s[:3]), axis=1) <= w_max
    if J_pinv is not None:
        ok &= np.all(np.abs(np.outer(s_dot, J_pinv @ J_s)) <= q_dot_max, axis=1)
    return s_dot[np.flatnonzero(~ok)[0] - 1] if not ok.all() else top, s_dot[1] - s_dot[0]


def test_bounds_equal_brute_force_at_sampled_configurations():
    """At 30 random configurations and random path directions (tangent and rotation rate, as a curly
    wire's), Eq. 42 equals the largest s_dot satisfying every constraint, to the grid step."""
    rng = np.random.default_rng(11)
    lower, upper = LWR4_POSITION_LIMITS
    joint_limited = 0
    for _ in range(30):
        q = rng.uniform(0.7 * lower, 0.7 * upper)
        J_pinv = damped_inverse(lwr4_jacobian(q)).pinv
        tangent = rng.normal(size=3)
        J_s = np.r_[rng.normal(scale=3.0, size=3), tangent / np.linalg.norm(tangent)]
        expected, step = brute_force(J_s, J_pinv, 0.25, 2.0, SPEED)
        bound = path_speed_bound(J_s, 0.25, 2.0, J_pinv, SPEED)
        assert bound == pytest.approx(expected, abs=step)
        joint_limited += joint_speed_bound(J_pinv, J_s, SPEED) < task_speed_bound(J_s, 0.25, 2.0)
    assert 0 < joint_limited < 30  # both kinds of bound were the binding one somewhere


def test_task_bound_by_hand():
    """Eq. 38: |J_sp| = 1, |J_so| = 5 rad/m: min(0.25 / 1, 2 / 5) = 0.25; a pure rotation: 2 / 5."""
    assert task_speed_bound(np.r_[0, 0, 5.0, 1.0, 0, 0], 0.25, 2.0) == pytest.approx(0.25)
    assert task_speed_bound(np.r_[0, 0, 5.0, 0, 0, 0], 0.25, 2.0) == pytest.approx(0.4)
    assert task_speed_bound(np.zeros(6), 0.25, 2.0) == np.inf


def test_joint_bound_by_hand():
    """Eq. 40-41 with a diagonal J^#: the joint that moves most per metre of path binds."""
    J_pinv = np.diag([1.0, 2.0, 4.0, 1.0, 1.0, 1.0])
    J_s = np.ones(6)  # joint rates J^# J_s = [1, 2, 4, 1, 1, 1] per metre of path
    assert joint_speed_bound(J_pinv, J_s, np.full(6, 2.0)) == pytest.approx(2.0 / 4.0)
