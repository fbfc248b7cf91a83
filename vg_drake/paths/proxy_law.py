"""The path proxy's law (paper Eq. 49 with the bounds of Eq. 37-42) as a compiled kernel: what
:class:`vg_drake.systems.path_proxy.PathProxy` runs at every tick (symbols in its docstring).

Two layouts: the law's ``settings`` (:data:`PROXY_SETTINGS`, packed by the system from its config) and the
proxy's packed state (:data:`PROXY_STATE`, the system's ``proxy_state`` output).
"""

import math

import numpy as np

from vg_drake.jit import copy_into, kernel
from vg_drake.layout import Layout
from vg_drake.paths.rbf_path import POINT_DJ, POINT_J, POINT_P, POINT_R, path_point_into
from vg_drake.robot.kinematics import limit_velocity_into
from vg_drake.robot.speed_bounds import path_speed_bound

PROXY_SETTINGS = Layout(
    "path proxy settings",
    [
        ("mass", 1, "m_s [kg]"),
        ("damping", 1, "b_s [N s/m]"),
        ("force_gain", 1, "k_s [-]"),
        ("desired_speed", 1, "s_dot_d [m/s]"),
        ("path_speed_max_m_per_s", 1, "the task bound of Eq. 38 [m/s]"),
        ("angular_speed_max", 1, "the task bound of Eq. 38 [rad/s]"),
        ("step", 1, "the time step, or the braking time in continuous time [s]"),
        ("end_gain", 1, "the speed cap towards a path end per metre left [1/s]"),
        ("length", 1, "the path's length s_max [m]"),
        ("end_deceleration", 1, "the braking deceleration into a path end [m/s^2]"),
        ("closed", 1, "1: a closed path (a lap): no ends, s unwrapped, the path evaluated at s mod length"),
    ],
)
(
    SET_MASS,
    SET_DAMPING,
    SET_FORCE_GAIN,
    SET_DESIRED_SPEED,
    SET_PATH_SPEED_MAX,
    SET_ANGULAR_SPEED_MAX,
    SET_STEP,
    SET_END_GAIN,
    SET_LENGTH,
    SET_END_DECELERATION,
    SET_CLOSED,
) = (PROXY_SETTINGS.offset(field) for field in PROXY_SETTINGS.offsets)
PROXY_STATE = Layout(
    "path proxy state",
    [
        ("R_WP", 9, "the proxy's rotation, row-major"),
        ("p_WP", 3, "its position [m]"),
        ("V_WP", 6, "its spatial velocity J_s s_dot [rad/s; m/s]"),
        ("A_WP", 6, "its spatial acceleration J_s s_ddot + dJ_s/ds s_dot^2 [rad/s^2; m/s^2]"),
        ("s", 1, "its path position [m]"),
    ],
)
STATE_R, STATE_P, STATE_V, STATE_A, STATE_S = (PROXY_STATE.offset(field) for field in PROXY_STATE.offsets)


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
    mass, damping = settings[SET_MASS], settings[SET_DAMPING]
    force_gain, desired_speed = settings[SET_FORCE_GAIN], settings[SET_DESIRED_SPEED]
    step, end_gain = settings[SET_STEP], settings[SET_END_GAIN]
    length, end_deceleration = settings[SET_LENGTH], settings[SET_END_DECELERATION]
    linear, angular = settings[SET_PATH_SPEED_MAX], settings[SET_ANGULAR_SPEED_MAX]
    if has_pinv:
        bound = path_speed_bound(J_s, linear, angular, J_pinv, joint_speed)
    else:
        bound = path_speed_bound(J_s, linear, angular, None, None)
    push = 0.0
    if np.isfinite(F.sum()):
        for k in range(6):
            push += J_s[k] * F[k]
    if inactive:
        s_ddot = -damping * s_dot / mass
    else:
        s_ddot = (damping * (desired_speed - s_dot) + force_gain * push) / mass
    closed = settings[SET_CLOSED] > 0.5
    limited = np.empty(1)
    limit_velocity_into(
        np.array([s]),
        np.array([s_dot + step * s_ddot]),
        np.full(1, -np.inf) if closed else np.zeros(1),
        np.full(1, np.inf) if closed else np.array([length]),
        np.array([bound]),
        end_gain,
        limited,
    )
    s_dot_next = limited[0]
    if np.isfinite(end_deceleration) and not closed:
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
    [0, length] (on a closed path s runs on unwrapped, the path evaluated at ``s mod length``)."""
    s, s_dot = state[0], state[1]
    closed, length = settings[SET_CLOSED] > 0.5, settings[SET_LENGTH]
    path_point_into(
        centers, inverse_widths, weights, s - length * math.floor(s / length) if closed else s, point
    )
    control = np.empty(2)
    J_s = point[POINT_J : POINT_J + 6]
    proxy_law(settings, s, s_dot, J_s, F, J_pinv, joint_speed, has_pinv, inactive, control)
    s_dot_next = s_dot + time_step * control[1]
    s_next = s + time_step * s_dot_next
    out[0] = s_next if closed else min(max(s_next, 0.0), length)
    out[1] = s_dot_next
    out[2] = control[1]


@kernel
def proxy_state_into(centers, inverse_widths, weights, s, s_dot, s_ddot, point, out) -> None:
    """The proxy's packed state (:data:`PROXY_STATE`) at s (Eq. 29-31; the path point goes into
    ``point``)."""
    path_point_into(centers, inverse_widths, weights, s, point)
    copy_into(out, STATE_R, point[POINT_R : POINT_R + 9])
    copy_into(out, STATE_P, point[POINT_P : POINT_P + 3])
    for k in range(6):
        out[STATE_V + k] = point[POINT_J + k] * s_dot
        out[STATE_A + k] = point[POINT_J + k] * s_ddot + point[POINT_DJ + k] * s_dot**2
    out[STATE_S] = s
