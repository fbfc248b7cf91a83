"""The compiled kernels of the simulated operator's law (:func:`operator_wrench`, :func:`operator_update`; the
law and its symbols are in :class:`vg_drake.systems.human.HumanOperator`'s docstring), with the layouts of
the operator's state (:data:`OPERATOR_STATE`, then per delayed step a :data:`SEEN` slot of a ring buffer)
and of the law's settings (:data:`OPERATOR_SETTINGS`)."""

import math

import numpy as np

from vg_drake.human.imperfections import grid_sample_at, tremor_at
from vg_drake.human.motor import minimum_jerk, power_law_factor, steering_speed
from vg_drake.human.route import LINE, corner_speed_bound, route_at, route_curvature, route_leg
from vg_drake.jit import copy_into, kernel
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
        ("clock", 1, "the normalized time tau of the line leg's minimum-jerk reach [-]"),
        ("ring_error2", 1, "the mean square of the ring's lateral error seen [m^2]"),
        ("hand_error2", 1, "the mean square of the hand's own lateral offset [m^2]"),
        ("co_contraction", 1, "the hand's stiffness over the relaxed hand's [-]"),
        ("waited", 1, "how long the intention has waited at a stop [s]"),
    ],
)
(
    SIGMA,
    SIGMA_DOT,
    CORRECTION,
    STEP,
    V_HAND,
    T_HAND,
    CLOCK,
    RING_ERROR2,
    HAND_ERROR2,
    CO_CONTRACTION,
    WAITED,
) = (OPERATOR_STATE.offset(f) for f in OPERATOR_STATE.offsets)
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
        ("steering_time", 1, "b of the steering law [s]"),
        ("curvature_onset", 1, "alpha of the power law [1/m]"),
        ("power_exponent", 1, "beta of the power law [-]"),
        ("guidance_decay", 1, "exp(-h / guidance_time): the perceived guidance's exact step [-]"),
        ("co_contraction_gain", 1, "the stiffening at the narrowest width [-]"),
        ("co_contraction_width", 1, "W_c [m]"),
        ("co_contraction_decay", 1, "exp(-h / co_contraction_time) [-]"),
    ],
)
(
    SET_STEP,
    SET_SPEED,
    SET_LEAD,
    SET_GAIN,
    SET_LIMIT,
    SET_DECAY,
    SET_CORNER_SCALE,
    SET_CORNER_ACCELERATION,
    SET_STEERING,
    SET_ONSET,
    SET_EXPONENT,
    SET_GUIDANCE_DECAY,
    SET_CO_GAIN,
    SET_CO_WIDTH,
    SET_CO_DECAY,
) = (OPERATOR_SETTINGS.offset(field) for field in OPERATOR_SETTINGS.offsets)
STOP_TURN = 1.0  # a corner that turns the route by 60 degrees or more (2 sin(theta / 2) >= 1) is a stop
STOP_PATIENCE_S = 0.5  # the longest the operator waits at a stop for the ring to arrive [s]
GUIDANCE_FLOOR = 0.1  # the least ring-to-hand error ratio the operator credits a guide with
ERROR_FLOOR2 = 1e-6  # (1 mm)^2: errors below a millimetre the operator does not tell apart


@kernel
def lateral(vector, tangent):
    """The part of ``vector`` perpendicular to the unit ``tangent``."""
    along = vector[0] * tangent[0] + vector[1] * tangent[1] + vector[2] * tangent[2]
    return vector - along * tangent


@kernel
def _dot3(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def _norm3(v) -> float:
    return math.sqrt(_dot3(v, v))


@kernel
def hand_offset(state, t, imperfections):
    """The hand's offset from the intended point, ``lateral(e(t), t_hand) + tremor(t) + c`` [m]."""
    error, step, frequencies, phases, amplitude, _, _ = imperfections
    offset = lateral(grid_sample_at(error, step, t), state[T_HAND : T_HAND + 3])
    return offset + tremor_at(frequencies, phases, amplitude, t) + state[CORRECTION : CORRECTION + 3]


@kernel
def operator_wrench(state, t, route, imperfections, p_T, v_T, hand_stiffness, hand_damping):
    """The hand wrench ``[0; F (1 + k n(t))]`` at T in W, with ``F = f K_h (x_hand - x_T) + sqrt(f) B_h
    (v_hand - v_T)``, ``x_hand = r(sigma) + lateral(e(t), t_hand) + tremor(t) + c``, f the co-contraction
    and ``k |F| n(t)`` the signal-dependent noise (n the unit motor noise, k its ratio; state:
    :data:`OPERATOR_STATE`)."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    _, step, _, _, _, motor_noise, noise_ratio = imperfections
    point, tangent = np.empty(3), np.empty(3)
    route_at(state[SIGMA], kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    hand = point + hand_offset(state, t, imperfections)
    stiffness = hand_stiffness * state[CO_CONTRACTION]
    damping = hand_damping * math.sqrt(state[CO_CONTRACTION])
    wrench = np.zeros(6)
    for i in range(3):
        wrench[3 + i] = stiffness * (hand[i] - p_T[i]) + damping * (state[V_HAND + i] - v_T[i])
    noise = noise_ratio * _norm3(wrench[3:]) * grid_sample_at(motor_noise, step, t)
    for i in range(3):
        wrench[3 + i] += noise[i]
    return wrench


@kernel
def perceived_width(state, width) -> float:
    """The width the operator perceives, ``W / g`` with g the ring's rms lateral error over its hand's own
    (within [GUIDANCE_FLOOR, 1]): the path's width where the ring goes where the hand goes, wider where a
    guide holds the ring whatever the hand does."""
    ratio = math.sqrt((state[RING_ERROR2] + ERROR_FLOOR2) / (state[HAND_ERROR2] + ERROR_FLOOR2))
    return width / min(max(ratio, GUIDANCE_FLOOR), 1.0)


@kernel
def operator_update(
    state, t, route, turns, profile, durations, imperfections, p_T, settings, delay_steps, out
):
    """One step of the operator's intention into ``out`` (state: :data:`OPERATOR_STATE` and the
    :data:`SEEN` ring buffer).

    On a line leg sigma follows a minimum-jerk reach of the leg's Fitts duration (``durations``, per leg
    [s]); on a path leg it advances at ``min(v_pref, W_seen / b) (1 + kappa / alpha)^(-beta) w``,
    ``w = clip(2 (1 - |r(sigma) - x_T| / lead), 0, 1)`` (steering law, power law of curvature, waiting for a
    ring that lags by more than half the lead; W_seen
    :func:`perceived_width`), at most at the corners' speed bound (:func:`corner_speed_bound`, ``turns`` the
    route's :meth:`~vg_drake.human.route.Route.turn_sizes`); 0 at the route's end. At a stop (a corner of
    60 degrees or more: a reversal, a reach's end) sigma waits until the ring is within half the arriving
    leg's width (half the lead at most) of the corner along the arriving leg (across it is the steering's
    business), for STOP_PATIENCE_S at most. The correction c
    integrates the lateral error seen ``delay_steps`` ago at ``k_v``, within ``c_max``; v_hand and t_hand
    follow the route through the motor lag (exact first-order step ``decay``); the mean squares of the
    ring's lateral error seen and of the hand's own offset, and the co-contraction
    ``1 + gain min(1, W_c / W_seen)``, through their lags. ``profile``: the route's
    :meth:`~vg_drake.human.route.Route.profile`; ``settings``: :data:`OPERATOR_SETTINGS`."""
    kinds, starts, ends, centers, inverse_widths, weights, length = route
    widths, curvatures, curvature_step = profile
    h, preferred_speed, lead = settings[SET_STEP], settings[SET_SPEED], settings[SET_LEAD]
    gain, limit, decay = settings[SET_GAIN], settings[SET_LIMIT], settings[SET_DECAY]
    copy_into(out, 0, state)
    sigma, step = state[SIGMA], int(state[STEP])
    point, tangent = np.empty(3), np.empty(3)
    route_at(sigma, kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent)
    leg = route_leg(starts, sigma)
    width = perceived_width(state, widths[leg])
    clock = 0.0
    # At a stop (a reversal, a reach's end) the operator waits for the ring to arrive before it goes on.
    arrived, waited = True, 0.0
    if leg > 0 and sigma == starts[leg] and turns[leg - 1] >= STOP_TURN and state[CLOCK] == 0.0:
        arriving_point, arriving = np.empty(3), np.empty(3)  # the tangent the ring arrives along
        route_at(
            sigma - 1e-9,
            kinds,
            starts,
            ends,
            centers,
            inverse_widths,
            weights,
            length,
            arriving_point,
            arriving,
        )
        close = abs(_dot3(point - p_T, arriving)) <= 0.5 * min(widths[leg - 1], lead)
        arrived = close or state[WAITED] >= STOP_PATIENCE_S
        waited = 0.0 if arrived else state[WAITED] + h
    if sigma >= starts[-1] or not arrived:
        sigma_next = min(sigma, starts[-1])
    elif kinds[leg] == LINE:
        clock = state[CLOCK] + h / durations[leg]
        if clock >= 1.0:
            sigma_next, clock = starts[leg + 1], 0.0
        else:
            sigma_next = starts[leg] + (starts[leg + 1] - starts[leg]) * minimum_jerk(clock)
    else:
        speed = min(preferred_speed, steering_speed(width, settings[SET_STEERING]))
        curvature = route_curvature(curvatures, curvature_step, sigma)
        speed *= power_law_factor(curvature, settings[SET_ONSET], settings[SET_EXPONENT])
        speed *= min(1.0, max(0.0, 2.0 * (1.0 - _norm3(point - p_T) / lead)))
        corner = corner_speed_bound(
            sigma, starts, turns, settings[SET_CORNER_SCALE], settings[SET_CORNER_ACCELERATION]
        )
        sigma_next = min(sigma + h * min(speed, corner), starts[-1])
        if leg + 1 < len(kinds) and turns[leg] >= STOP_TURN:  # the path leg ends at a stop
            sigma_next = min(sigma_next, starts[leg + 1])
    sigma_dot = (sigma_next - sigma) / h
    # What the operator sees now happened visual_delay_s ago: the slot about to be overwritten.
    slot = STATE_SIZE + SEEN_SIZE * (step % delay_steps)
    seen_tool, seen_point, seen_tangent = (
        state[slot + SEEN_TOOL : slot + SEEN_TOOL + 3],
        state[slot + SEEN_POINT : slot + SEEN_POINT + 3],
        state[slot + SEEN_TANGENT : slot + SEEN_TANGENT + 3],
    )
    seen_error = lateral(seen_point - seen_tool, seen_tangent)
    correction = state[CORRECTION : CORRECTION + 3] + h * gain * seen_error
    size = _norm3(correction)
    if size > limit:
        correction *= limit / size
    own = lateral(hand_offset(state, t, imperfections), tangent)  # felt at once (proprioception)
    g = settings[SET_GUIDANCE_DECAY]
    out[RING_ERROR2] = g * state[RING_ERROR2] + (1.0 - g) * _dot3(seen_error, seen_error)
    out[HAND_ERROR2] = g * state[HAND_ERROR2] + (1.0 - g) * _dot3(own, own)
    co = settings[SET_CO_DECAY]
    target = 1.0 + settings[SET_CO_GAIN] * min(1.0, settings[SET_CO_WIDTH] / width)
    out[CO_CONTRACTION] = co * state[CO_CONTRACTION] + (1.0 - co) * target
    copy_into(out, slot + SEEN_TOOL, p_T)
    copy_into(out, slot + SEEN_POINT, point)
    copy_into(out, slot + SEEN_TANGENT, tangent)
    out[SIGMA] = sigma_next
    out[SIGMA_DOT] = sigma_dot
    out[CLOCK] = clock
    out[WAITED] = waited
    copy_into(out, CORRECTION, correction)
    out[STEP] = step + 1
    copy_into(out, V_HAND, decay * state[V_HAND : V_HAND + 3] + (1.0 - decay) * tangent * sigma_dot)
    direction = decay * state[T_HAND : T_HAND + 3] + (1.0 - decay) * tangent
    size = _norm3(direction)
    if size > 1e-9:  # (a reversal passes through zero: keep the last direction for that step)
        copy_into(out, T_HAND, direction / size)
