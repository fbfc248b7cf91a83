"""Bounds on the path velocity s_dot (paper Eq. 37-42), from the path Jacobian and the arm's J^#: the path
proxy keeps its s_dot within them, and a guide command's path-speed limit the virtual robot's own.

Task-space bounds (Eq. 37-38): ``|p_dot| <= p_dot_max`` and ``|w| <= w_max`` with ``v = J_s s_dot`` give
``s_dot_max^t = min(p_dot_max / |J_sp|, w_max / |J_so|)``. Joint bounds (Eq. 39-41): following the path with
the task-space inverse kinematics moves the joints at ``J^# J_s s_dot``, so
``s_dot_max^v = min_i q_dot_max_i / |(J^# J_s)_i|``. Eq. 42 takes the smaller. A zero denominator (the path
does not move that quantity) bounds nothing: infinity. Vectors are in Drake order, rotational first.
"""

import math

import numpy as np

from vg_drake.jit import inlined_kernel, kernel


@kernel
def task_speed_bound(J_s: np.ndarray, linear_speed_max: float, angular_speed_max: float) -> float:
    """Eq. 38 [m/s of s]: J_s = [J_so; J_sp] (Drake order), bounds in m/s and rad/s."""
    rotational = math.sqrt(J_s[0] * J_s[0] + J_s[1] * J_s[1] + J_s[2] * J_s[2])
    translational = math.sqrt(J_s[3] * J_s[3] + J_s[4] * J_s[4] + J_s[5] * J_s[5])
    bound = math.inf
    if translational > 0:
        bound = min(bound, linear_speed_max / translational)
    if rotational > 0:
        bound = min(bound, angular_speed_max / rotational)
    return bound


@kernel
def joint_speed_bound(J_pinv: np.ndarray, J_s: np.ndarray, joint_speed_max: np.ndarray) -> float:
    """Eq. 40-41: ``min_i q_dot_max_i / |(J^# J_s)_i|`` with J^# the generalized inverse of the tool
    Jacobian at the current configuration (n x 6, Drake order)."""
    bound = math.inf
    for i in range(J_pinv.shape[0]):
        rate = 0.0
        for k in range(6):
            rate += J_pinv[i, k] * J_s[k]
        rate = abs(rate)
        if rate > 0:
            bound = min(bound, joint_speed_max[i] / rate)
    return bound


@kernel
def path_speed_bound(J_s, linear_speed_max, angular_speed_max, J_pinv=None, joint_speed_max=None) -> float:
    """Eq. 42: the smaller of the task bound and, given J^# and the joint limits, the joint bound."""
    bound = task_speed_bound(J_s, linear_speed_max, angular_speed_max)
    if J_pinv is not None and joint_speed_max is not None:
        bound = min(bound, joint_speed_bound(J_pinv, J_s, joint_speed_max))
    return bound


@kernel
def path_rate(V: np.ndarray, J_s: np.ndarray) -> float:
    """The path rate ``s_dot = p' . v / |p'|^2`` [m/s of s] of a twist V along the path Jacobian J_s (both in
    Drake order; p' must not be zero): the s_dot whose path motion ``J_s s_dot`` has V's speed along p'."""
    along, squared = 0.0, 0.0
    for k in range(3, 6):
        along += J_s[k] * V[k]
        squared += J_s[k] * J_s[k]
    return along / squared


@inlined_kernel
def held_path_rate(V: np.ndarray, J_s: np.ndarray, speeds: np.ndarray, J_pinv: np.ndarray) -> float:
    """How much of twist V's path rate exceeds Eq. 42 (``speeds``: linear [m/s], angular [rad/s] and joint
    [rad/s] speed bounds, J^# at the configuration): ``s_dot - sign(s_dot) s_dot_max`` beyond the bound, 0
    within it. V less ``excess p'`` has its path rate on the bound and its motion across the path kept."""
    rate = path_rate(V, J_s)
    bound = path_speed_bound(J_s, speeds[0], speeds[1], J_pinv, np.full(J_pinv.shape[0], speeds[2]))
    if rate > bound:
        return rate - bound
    if rate < -bound:
        return rate + bound
    return 0.0
