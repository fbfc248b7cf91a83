"""Bounds on the path velocity s_dot (paper Eq. 37-42).

Task-space bounds (Eq. 37-38): ``|p_dot| <= p_dot_max`` and ``|w| <= w_max`` with ``v = J_s s_dot`` give
``s_dot_max^t = min(p_dot_max / |J_sp|, w_max / |J_so|)``. Joint bounds (Eq. 39-41): following the path with
the task-space inverse kinematics moves the joints at ``J^# J_s s_dot``, so
``s_dot_max^v = min_i q_dot_max_i / |(J^# J_s)_i|``. Eq. 42 takes the smaller. A zero denominator (the path
does not move that quantity) bounds nothing: infinity. Vectors are in Drake order, rotational first.
"""

import math

import numpy as np

from vg_drake.robot.spatial import norm


def task_speed_bound(J_s: np.ndarray, linear_speed_max: float, angular_speed_max: float) -> float:
    """Eq. 38 [m/s of s]: J_s = [J_so; J_sp] (Drake order), bounds in m/s and rad/s."""
    rotational, translational = norm(J_s[:3]), norm(J_s[3:])
    bounds = [math.inf]
    if translational > 0:
        bounds.append(linear_speed_max / translational)
    if rotational > 0:
        bounds.append(angular_speed_max / rotational)
    return min(bounds)


def joint_speed_bound(J_pinv: np.ndarray, J_s: np.ndarray, joint_speed_max: np.ndarray) -> float:
    """Eq. 40-41: ``min_i q_dot_max_i / |(J^# J_s)_i|`` with J^# the generalized inverse of the tool
    Jacobian at the current configuration (n x 6, Drake order)."""
    rates = np.abs(J_pinv @ J_s)
    moving = rates > 0
    return float(np.divide(joint_speed_max, rates, out=np.full(len(rates), math.inf), where=moving).min())


def path_speed_bound(
    J_s: np.ndarray,
    linear_speed_max: float,
    angular_speed_max: float,
    J_pinv: np.ndarray | None = None,
    joint_speed_max: np.ndarray | None = None,
) -> float:
    """Eq. 42: the smaller of the task bound and, given J^# and the joint limits, the joint bound."""
    bound = task_speed_bound(J_s, linear_speed_max, angular_speed_max)
    if J_pinv is not None:
        bound = min(bound, joint_speed_bound(J_pinv, J_s, joint_speed_max))
    return bound
