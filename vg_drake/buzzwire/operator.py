"""The simulated operator's intention and imperfections, as plain Python (used by HumanOperator).

- :class:`TaskRoute`: the Buzz-Wire task as one route parametrized by its length sigma [m]: from the
  start to p_A, along the line to p_0, along the wire to its end and back, back to p_A, home.
- :class:`Imperfections`: seeded human imperfection on a 1 ms grid, reproducible per seed:
  a lateral tracking error (an Ornstein-Uhlenbeck process of standard deviation ``tracking_error_m`` and
  correlation time ``tracking_error_time_s``, stepped exactly), and physiological tremor (three sinusoids
  between 8 and 12 Hz of random phase, ``tremor_amplitude_m`` in all).
"""

import bisect
from dataclasses import dataclass

import numpy as np

from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.spatial import norm

PHASES = ("reach", "insert", "forward", "back", "remove", "retreat")


class TaskRoute:
    """The intended route of the ring centre: straight legs and the wire, end to end."""

    def __init__(self, path: RbfPath, p_start: np.ndarray, p_A: np.ndarray):
        self.path = path
        p_0 = path.point(0.0).X_WP.translation()
        self._legs = [
            ("reach", "line", np.asarray(p_start, float), np.asarray(p_A, float)),
            ("insert", "line", np.asarray(p_A, float), p_0),
            ("forward", "wire", 0.0, path.length),
            ("back", "wire", path.length, 0.0),
            ("remove", "line", p_0, np.asarray(p_A, float)),
            ("retreat", "line", np.asarray(p_A, float), np.asarray(p_start, float)),
        ]
        lengths = [np.linalg.norm(b - a) if kind == "line" else abs(b - a) for _, kind, a, b in self._legs]
        self._starts = [0.0, *np.cumsum(lengths).tolist()]
        self.length = float(self._starts[-1])
        self._last = None

    def phase(self, sigma: float) -> str:
        return self._legs[self._leg(sigma)][0]

    def _leg(self, sigma: float) -> int:
        return min(max(bisect.bisect_right(self._starts, sigma) - 1, 0), len(self._legs) - 1)

    def at(self, sigma: float) -> tuple[np.ndarray, np.ndarray]:
        """The route point and its unit tangent at sigma (clamped to the route). The last answer is kept:
        the operator's wrench and its update ask for the same sigma in one tick."""
        sigma = min(max(float(sigma), 0.0), self.length)
        if self._last is not None and self._last[0] == sigma:
            return self._last[1]
        answer = self._at(sigma)
        self._last = (sigma, answer)
        return answer

    def _at(self, sigma: float) -> tuple[np.ndarray, np.ndarray]:
        index = self._leg(sigma)
        _, kind, a, b = self._legs[index]
        local = sigma - self._starts[index]
        if kind == "line":
            direction = (b - a) / max(norm(b - a), 1e-12)
            return a + local * direction, direction
        sign = 1.0 if b >= a else -1.0
        point, tangent = self.path.position_and_tangent(min(max(a + sign * local, 0.0), self.path.length))
        return point, sign * tangent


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

    def lateral_error(self, t: float) -> np.ndarray:
        k = min(max(int(t / self._step), 0), len(self._error) - 1)
        return self._error[k]

    def tremor(self, t: float) -> np.ndarray:
        waves = np.sin(2 * np.pi * self._tremor_frequencies[:, None] * t + self._tremor_phases)
        return self._tremor_amplitude * waves.sum(axis=0)


def lateral(vector: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """The part of ``vector`` perpendicular to the unit ``tangent``."""
    return vector - (vector @ tangent) * tangent
