"""The path proxy's law (paper Eq. 49 with the bounds of Eq. 37-42) as a compiled kernel: what
:class:`vg_drake.systems.path_proxy.PathProxy` runs at every tick (symbols in its docstring).

``settings`` (``PROXY_SETTINGS_SIZE`` floats)::

    mass m_s [kg] | damping b_s [N s/m] | force_gain k_s | desired_speed [m/s] | linear_speed_max [m/s]
    angular_speed_max [rad/s] | step [s] (time_step, or braking_time in continuous time) | end_gain [1/s]
    length [m] | end_deceleration [m/s^2]
"""

import math

import numpy as np

from vg_drake.jit import kernel
from vg_drake.paths.bounds import path_speed_bound
from vg_drake.paths.rbf_path import path_point_into
from vg_drake.robot.kinematics import limit_velocity_into

PROXY_SETTINGS_SIZE = 10


@kernel
def braking_speed(distance, deceleration, step):
    """The speed [m/s] from which a discrete motion of period ``step`` that moves by its new speed each step
    (``d' = d - h v'``) stops within ``distance`` at ``deceleration`` a: the root of ``d = v^2 / (2 a) + v h
    / 2``, ``v = -a h / 2 + sqrt((a h / 2)^2 + 2 a d)`` (sqrt(2 a d) as h -> 0). Capped at this speed at
    every step, the speed falls by exactly a h per step."""
    half = 0.5 * deceleration * step
    return -half + math.sqrt(half * half + 2.0 * deceleration * distance)


@kernel
def proxy_law(settings, s, s_dot, J_s, F, J_pinv, joint_speed, has_pinv, inactive, out):
    """Eq. 49 at (s, s_dot) for the path Jacobian J_s and the hand wrench F (W): writes ``out = [bound,
    s_ddot]``, the speed bound of Eq. 42 [m/s] and the acceleration [m/s^2] after the bounds.

    ``s_ddot = (b_s (s_dot_d - s_dot) + k_s J_s^T F) / m_s``, or with ``inactive`` the braking
    ``-b_s s_dot / m_s``; a wrench that is not finite pushes nothing. The speed reached after one step is
    kept within the bound and, near the ends, below ``min(braking_speed(distance), end_gain * distance)``:
    the proxy brakes towards an end at the deceleration a_e = ``end_deceleration``, then, in the last
    ``2 a_e / end_gain^2``, creeps in exponentially (time constant 1 / end_gain, deceleration ``end_gain``
    times its speed: at most 2 a_e), so s stays in [0, length]. Without the first cap it would
    arrive at an end at full speed and stop within a few steps (end_gain times its speed: 8.5 m/s^2 at
    0.17 m/s), which the virtual tool, and the arm, would follow."""
    mass, damping, force_gain, desired_speed = settings[0], settings[1], settings[2], settings[3]
    step, end_gain, length, end_deceleration = settings[6], settings[7], settings[8], settings[9]
    if has_pinv:
        bound = path_speed_bound(J_s, settings[4], settings[5], J_pinv, joint_speed)
    else:
        bound = path_speed_bound(J_s, settings[4], settings[5], None, None)
    push = 0.0
    if np.isfinite(F.sum()):
        for k in range(6):
            push += J_s[k] * F[k]
    if inactive:
        s_ddot = -damping * s_dot / mass
    else:
        s_ddot = (damping * (desired_speed - s_dot) + force_gain * push) / mass
    limited = np.empty(1)
    limit_velocity_into(
        np.array([s]),
        np.array([s_dot + step * s_ddot]),
        np.zeros(1),
        np.array([length]),
        np.array([bound]),
        end_gain,
        limited,
    )
    s_dot_next = limited[0]
    if np.isfinite(end_deceleration):
        towards_start = braking_speed(max(s, 0.0), end_deceleration, step)
        towards_end = braking_speed(max(length - s, 0.0), end_deceleration, step)
        s_dot_next = min(max(s_dot_next, -towards_start), towards_end)
    out[0] = bound
    out[1] = (s_dot_next - s_dot) / step


@kernel
def proxy_update(
    settings,
    state,
    centers,
    inverse_widths,
    weights,
    F,
    J_pinv,
    joint_speed,
    has_pinv,
    inactive,
    time_step,
    point,
    out,
) -> None:
    """One periodic step of the proxy: the path point at s (into ``point``, :func:`path_point_into`), the
    law (:func:`proxy_law`) and ``out = [s + h s_dot', s_dot' = s_dot + h s_ddot, s_ddot]`` with s kept in
    [0, length]."""
    s, s_dot = state[0], state[1]
    path_point_into(centers, inverse_widths, weights, s, point)
    control = np.empty(2)
    proxy_law(settings, s, s_dot, point[7:13], F, J_pinv, joint_speed, has_pinv, inactive, control)
    s_dot_next = s_dot + time_step * control[1]
    out[0] = min(max(s + time_step * s_dot_next, 0.0), settings[8])
    out[1] = s_dot_next
    out[2] = control[1]


@kernel
def proxy_state_into(centers, inverse_widths, weights, s, s_dot, s_ddot, point, out) -> None:
    """The proxy's packed state ``[R_WP (9) | p_WP | V_WP = J_s s_dot | A_WP = J_s s_ddot + dJ_s/ds s_dot^2
    | s]`` at s (Eq. 29-31; the path point goes into ``point``)."""
    path_point_into(centers, inverse_widths, weights, s, point)
    out[0:9] = point[19:28]
    out[9:12] = point[4:7]
    for k in range(6):
        out[12 + k] = point[7 + k] * s_dot
        out[18 + k] = point[7 + k] * s_ddot + point[13 + k] * s_dot**2
    out[24] = s
