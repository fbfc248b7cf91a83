"""The simulated operator's intention and imperfections (used by HumanOperator), with the compiled kernels
of its law (:func:`operator_wrench`, :func:`operator_update`; the law and its symbols are in
:class:`vg_drake.systems.human.HumanOperator`'s docstring).

- :class:`TaskRoute`: the Buzz-Wire task as one route parametrized by its length sigma [m]: from the
  start to p_A, along the line to p_0, along the wire to its end and back, back to p_A, home.
- :class:`Imperfections`: seeded human imperfection on a 1 ms grid, reproducible per seed:
  a lateral tracking error (an Ornstein-Uhlenbeck process of standard deviation ``tracking_error_m`` and
  correlation time ``tracking_error_time_s``, stepped exactly), and physiological tremor (three sinusoids
  between 8 and 12 Hz of random phase, ``tremor_amplitude_m`` in all).
"""

import math
from dataclasses import dataclass

import numpy as np

from vg_drake.jit import kernel
from vg_drake.paths.rbf_path import RbfPath, position_and_tangent_into

PHASES = ("reach", "insert", "forward", "back", "remove", "retreat")


LINE, WIRE = 0, 1


class TaskRoute:
    """The intended route of the ring centre: straight legs and the wire, end to end.

    Packed for the kernels (:meth:`packed`): ``kinds`` (legs: LINE or WIRE), ``starts`` (legs + 1 route
    lengths [m]), ``ends`` legs x 6: a line's start and end points [m], a wire leg's start and end s in
    the first entry of each half; then the path's packed RBF (:meth:`RbfPath.packed`) and its length."""

    def __init__(self, path: RbfPath, p_start: np.ndarray, p_A: np.ndarray):
        self.path = path
        p_0 = path.point(0.0).X_WP.translation()
        p_start, p_A = np.asarray(p_start, float), np.asarray(p_A, float)
        legs = [
            ("reach", LINE, p_start, p_A),
            ("insert", LINE, p_A, p_0),
            ("forward", WIRE, 0.0, path.length),
            ("back", WIRE, path.length, 0.0),
            ("remove", LINE, p_0, p_A),
            ("retreat", LINE, p_A, p_start),
        ]
        self._names = [name for name, *_ in legs]
        lengths = [np.linalg.norm(b - a) if kind == LINE else abs(b - a) for _, kind, a, b in legs]
        self._kinds = np.array([kind for _, kind, _, _ in legs], dtype=np.int64)
        self._ends = np.array([np.r_[np.broadcast_to(a, 3), np.broadcast_to(b, 3)] for _, _, a, b in legs])
        self._starts = np.array([0.0, *np.cumsum(lengths).tolist()])
        self.length = float(self._starts[-1])

    def packed(self) -> tuple:
        """What :func:`route_at` takes after sigma: (kinds, starts, ends, centres, inverse widths, weights,
        path length)."""
        return (self._kinds, self._starts, self._ends, *self.path.packed(), self.path.length)

    def phase(self, sigma: float) -> str:
        return self._names[route_leg(self._starts, float(sigma))]

    def at(self, sigma: float) -> tuple[np.ndarray, np.ndarray]:
        """The route point and its unit tangent at sigma (clamped to the route)."""
        point, tangent = np.empty(3), np.empty(3)
        route_at(float(sigma), *self.packed(), point, tangent)
        return point, tangent


@kernel
def route_leg(starts, sigma) -> int:
    """The leg holding sigma: the last whose start is <= sigma, clamped to the legs."""
    leg = 0
    for i in range(1, len(starts) - 1):
        if starts[i] <= sigma:
            leg = i
    return leg


@kernel
def route_at(sigma, kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent) -> None:
    """The route point and unit tangent at sigma (clamped to the route) into ``point`` and ``tangent``: on a
    line ``a + (sigma - start) (b - a) / |b - a|``, on the wire the path's p(s) and p'(s) / |p'(s)| at
    ``s = a +- (sigma - start)`` (the sign of the leg's direction)."""
    sigma = min(max(sigma, 0.0), starts[-1])
    leg = route_leg(starts, sigma)
    local = sigma - starts[leg]
    if kinds[leg] == LINE:
        d = ends[leg, 3:] - ends[leg, :3]
        scale = max(math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1e-12)
        for i in range(3):
            tangent[i] = d[i] / scale
            point[i] = ends[leg, i] + local * tangent[i]
        return
    a, b = ends[leg, 0], ends[leg, 3]
    sign = 1.0 if b >= a else -1.0
    s = min(max(a + sign * local, 0.0), length)
    position_and_tangent_into(centers, inverse_widths, weights, s, point, tangent)
    for i in range(3):
        tangent[i] *= sign


@dataclass
class ImperfectionSettings:
    """Seeded human imperfection (see the module doc). Units: m, s, Hz."""

    tracking_error_m: float = 0.003
    tracking_error_time_s: float = 0.5
    tremor_amplitude_m: float = 0.0003


class Imperfections:
    """The lateral error e(t) (3-vector, m) and tremor (3-vector, m) of one seeded operator."""

    def __init__(self, settings: ImperfectionSettings, seed: int, duration_s: float, step_s: float = 0.001):
        # Independent streams, so that a longer duration extends the same operator instead of drawing
        # another one (the noise is drawn last and in order: its prefix does not depend on its length).
        start_rng, tremor_rng, noise_rng = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3)
        )
        count = int(np.ceil(duration_s / step_s)) + 2
        a = np.exp(-step_s / settings.tracking_error_time_s)
        noise = noise_rng.normal(size=(count, 3)) * settings.tracking_error_m * np.sqrt(1 - a * a)
        error = np.empty((count, 3))
        error[0] = start_rng.normal(size=3) * settings.tracking_error_m  # the stationary distribution
        for k in range(1, count):
            error[k] = a * error[k - 1] + noise[k]
        self._error = error
        self._step = step_s
        self._tremor_frequencies = tremor_rng.uniform(8.0, 12.0, size=3)
        self._tremor_phases = tremor_rng.uniform(0.0, 2 * np.pi, size=(3, 3))
        self._tremor_amplitude = settings.tremor_amplitude_m / 3.0

    def packed(self) -> tuple:
        """What the kernels take: (error grid, step [s], tremor frequencies [Hz], phases [rad], amplitude)."""
        return (
            self._error,
            self._step,
            self._tremor_frequencies,
            self._tremor_phases,
            self._tremor_amplitude,
        )

    def lateral_error(self, t: float) -> np.ndarray:
        return lateral_error_at(self._error, self._step, float(t))

    def tremor(self, t: float) -> np.ndarray:
        return tremor_at(self._tremor_frequencies, self._tremor_phases, self._tremor_amplitude, float(t))


@kernel
def lateral_error_at(error, step, t):
    """e(t): the sample of the 1 ms grid at or before t (clamped to the grid)."""
    k = min(max(int(t / step), 0), len(error) - 1)
    return error[k]


@kernel
def tremor_at(frequencies, phases, amplitude, t):
    """``amplitude * sum_i sin(2 pi f_i t + phase_i)`` per axis (three sinusoids)."""
    tremor = np.zeros(3)
    for axis in range(3):
        for i in range(3):
            tremor[axis] += math.sin(2 * np.pi * frequencies[i] * t + phases[i, axis])
        tremor[axis] *= amplitude
    return tremor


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
