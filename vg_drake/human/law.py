"""The compiled kernels of the simulated operator's law (:func:`operator_wrench`, :func:`operator_update`; the
law and its symbols are in :class:`vg_drake.systems.human.HumanOperator`'s docstring), with the layouts of
the operator's state (:data:`OPERATOR_STATE`, then per delayed step a :data:`SEEN` slot of a ring buffer)
and of the law's settings (:data:`OPERATOR_SETTINGS`)."""

import math

import numpy as np

from vg_drake.human.imperfections import lateral_error_at, tremor_at
from vg_drake.human.route import corner_speed_bound, route_at
from vg_drake.jit import kernel
from vg_drake.layout import Layout

OPERATOR_STATE = Layout(
    "operator state",
    [
        ("sigma", 1, "the intended point's route length [m]"),
        ("sigma_dot", 1, "its rate [m/s]"),
        ("correction", 3, "the visual correction c [m]"),
        ("step", 1, "the steps taken (the ring buffer's position)"),
        ("v_hand", 3, "the hand's intended velocity [m/s]"),
        ("t_hand", 3, "the hand's intended direction (unit)"),
    ],
)
SIGMA, SIGMA_DOT, CORRECTION, STEP, V_HAND, T_HAND = (
    OPERATOR_STATE.offset(f) for f in OPERATOR_STATE.offsets
)
# One slot of the ring buffer of what the operator saw, per delayed step (after OPERATOR_STATE).
SEEN = Layout(
    "seen",
    [
        ("tool", 3, "the tool position seen [m]"),
        ("point", 3, "the route point it was compared with [m]"),
        ("tangent", 3, "the route tangent there (unit)"),
    ],
)
SEEN_TOOL, SEEN_POINT, SEEN_TANGENT = (SEEN.offset(field) for field in SEEN.offsets)
STATE_SIZE, SEEN_SIZE = OPERATOR_STATE.size, SEEN.size
OPERATOR_SETTINGS = Layout(
    "operator settings",
    [
        ("time_step", 1, "h [s]"),
        ("preferred_speed", 1, "v_pref [m/s]"),
        ("lead", 1, "the intended point's largest lead [m]"),
        ("correction_gain", 1, "k_v [1/s]"),
        ("correction_limit", 1, "c_max [m]"),
        ("motor_decay", 1, "exp(-h / tau_m): the motor lag's exact step [-]"),
        ("corner_speed_scale", 1, "a_c tau_m: a corner's speed times 2 sin(theta / 2) [m/s]"),
        ("corner_acceleration", 1, "a_c: the intended speed's largest change around a corner [m/s^2]"),
    ],
)
SET_STEP, SET_SPEED, SET_LEAD, SET_GAIN, SET_LIMIT, SET_DECAY, SET_CORNER_SCALE, SET_CORNER_ACCELERATION = (
    OPERATOR_SETTINGS.offset(field) for field in OPERATOR_SETTINGS.offsets
)


@kernel
def lateral(vector, tangent):
    """The part of ``vector`` perpendicular to the unit ``tangent``."""
    along = vector[0] * tangent[0] + vector[1] * tangent[1] + vector[2] * tangent[2]
    return vector - along * tangent


@kernel
def _norm3(v) -> float:
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@kernel
def operator_wrench(state, t, route, imperfections, p_T, v_T, hand_stiffness, hand_damping):
    """The hand wrench ``[0; K_h (x_hand - x_T) + B_h (v_hand - v_T)]`` at T in W, with
    ``x_hand = r(sigma) + lateral(e(t), t_hand) + tremor(t) + c`` (state: :data:`OPERATOR_STATE`)."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    error, step, frequencies, phases, amplitude = imperfections
    point, tangent = np.empty(3), np.empty(3)
    route_at(state[SIGMA], kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    hand = (
        point
        + lateral(lateral_error_at(error, step, t), state[T_HAND : T_HAND + 3])
        + tremor_at(frequencies, phases, amplitude, t)
    )
    hand = hand + state[CORRECTION : CORRECTION + 3]
    wrench = np.zeros(6)
    for i in range(3):
        wrench[3 + i] = hand_stiffness * (hand[i] - p_T[i]) + hand_damping * (state[V_HAND + i] - v_T[i])
    return wrench


@kernel
def operator_update(state, route, turns, p_T, settings, delay_steps, out) -> None:
    """One step of the operator's intention into ``out`` (state: :data:`OPERATOR_STATE` and the
    :data:`SEEN` ring buffer): sigma advances at ``v_pref max(0, 1 - |r(sigma) - x_T| / lead)`` (0 at the
    route's end), at most at the corners' speed bound (:func:`corner_speed_bound`, ``turns`` the route's
    :meth:`~vg_drake.human.route.Route.turn_sizes`); the correction c integrates the lateral error seen
    ``delay_steps`` ago at ``k_v``, within ``c_max``; v_hand and t_hand follow the route through the motor
    lag (exact first-order step ``decay``).
    ``settings``: :data:`OPERATOR_SETTINGS`."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    h, preferred_speed, lead = settings[SET_STEP], settings[SET_SPEED], settings[SET_LEAD]
    gain, limit, decay = settings[SET_GAIN], settings[SET_LIMIT], settings[SET_DECAY]
    out[:] = state
    sigma, step = state[SIGMA], int(state[STEP])
    point, tangent = np.empty(3), np.empty(3)
    route_at(sigma, kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    sigma_dot = preferred_speed * max(0.0, 1.0 - _norm3(point - p_T) / lead)
    corner = corner_speed_bound(
        sigma, starts, turns, settings[SET_CORNER_SCALE], settings[SET_CORNER_ACCELERATION]
    )
    sigma_dot = min(sigma_dot, corner)
    if sigma >= starts[-1]:
        sigma_dot = 0.0
    # What the operator sees now happened visual_delay_s ago: the slot about to be overwritten.
    slot = STATE_SIZE + SEEN_SIZE * (step % delay_steps)
    seen_tool, seen_point, seen_tangent = (
        state[slot + SEEN_TOOL : slot + SEEN_TOOL + 3],
        state[slot + SEEN_POINT : slot + SEEN_POINT + 3],
        state[slot + SEEN_TANGENT : slot + SEEN_TANGENT + 3],
    )
    correction = state[CORRECTION : CORRECTION + 3] + h * gain * lateral(seen_point - seen_tool, seen_tangent)
    size = _norm3(correction)
    if size > limit:
        correction *= limit / size
    out[slot + SEEN_TOOL : slot + SEEN_TOOL + 3] = p_T
    out[slot + SEEN_POINT : slot + SEEN_POINT + 3] = point
    out[slot + SEEN_TANGENT : slot + SEEN_TANGENT + 3] = tangent
    out[SIGMA] = min(sigma + h * sigma_dot, starts[-1])
    out[SIGMA_DOT] = sigma_dot
    out[CORRECTION : CORRECTION + 3] = correction
    out[STEP] = step + 1
    out[V_HAND : V_HAND + 3] = decay * state[V_HAND : V_HAND + 3] + (1.0 - decay) * tangent * sigma_dot
    direction = decay * state[T_HAND : T_HAND + 3] + (1.0 - decay) * tangent
    size = _norm3(direction)
    if size > 1e-9:  # (a reversal passes through zero: keep the last direction for that step)
        out[T_HAND : T_HAND + 3] = direction / size
