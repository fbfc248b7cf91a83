"""The compiled kernels of the simulated operator's law (:func:`operator_wrench`, :func:`operator_update`; the
law and its symbols are in :class:`vg_drake.systems.human.HumanOperator`'s docstring)."""

import math

import numpy as np

from vg_drake.human.imperfections import lateral_error_at, tremor_at
from vg_drake.human.route import route_at
from vg_drake.jit import kernel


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
    ``x_hand = r(sigma) + lateral(e(t), t_hand) + tremor(t) + c`` (state layout: HumanOperator)."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    error, step, frequencies, phases, amplitude = imperfections
    point, tangent = np.empty(3), np.empty(3)
    route_at(state[0], kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    hand = (
        point
        + lateral(lateral_error_at(error, step, t), state[9:12])
        + tremor_at(frequencies, phases, amplitude, t)
    )
    hand = hand + state[2:5]
    wrench = np.zeros(6)
    for i in range(3):
        wrench[3 + i] = hand_stiffness * (hand[i] - p_T[i]) + hand_damping * (state[6 + i] - v_T[i])
    return wrench


@kernel
def operator_update(state, route, p_T, settings, delay_steps, out) -> None:
    """One step of the operator's intention into ``out`` (state layout: HumanOperator): sigma advances at
    ``v_pref max(0, 1 - |r(sigma) - x_T| / lead)`` (0 at the route's end); the correction c integrates the
    lateral error seen ``delay_steps`` ago at ``k_v``, within ``c_max``; v_hand and t_hand follow the
    route through the motor lag (exact first-order step ``decay``). ``settings``: [h, v_pref, lead, k_v,
    c_max, decay]."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    h, preferred_speed, lead, gain, limit, decay = (
        settings[0],
        settings[1],
        settings[2],
        settings[3],
        settings[4],
        settings[5],
    )
    out[:] = state
    sigma, step = state[0], int(state[5])
    point, tangent = np.empty(3), np.empty(3)
    route_at(sigma, kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    sigma_dot = preferred_speed * max(0.0, 1.0 - _norm3(point - p_T) / lead)
    if sigma >= starts[-1]:
        sigma_dot = 0.0
    # What the operator sees now happened visual_delay_s ago: the slot about to be overwritten.
    slot = 12 + 9 * (step % delay_steps)
    seen_tool, seen_point, seen_tangent = (
        state[slot : slot + 3],
        state[slot + 3 : slot + 6],
        state[slot + 6 : slot + 9],
    )
    correction = state[2:5] + h * gain * lateral(seen_point - seen_tool, seen_tangent)
    size = _norm3(correction)
    if size > limit:
        correction *= limit / size
    out[slot : slot + 3] = p_T
    out[slot + 3 : slot + 6] = point
    out[slot + 6 : slot + 9] = tangent
    out[0] = min(sigma + h * sigma_dot, starts[-1])
    out[1] = sigma_dot
    out[2:5] = correction
    out[5] = step + 1
    out[6:9] = decay * state[6:9] + (1.0 - decay) * tangent * sigma_dot
    direction = decay * state[9:12] + (1.0 - decay) * tangent
    size = _norm3(direction)
    if size > 1e-9:  # (a reversal passes through zero: keep the last direction for that step)
        out[9:12] = direction / size
