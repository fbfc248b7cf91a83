"""Seeded human imperfection on a 1 ms grid, reproducible per seed: a lateral tracking error (an
Ornstein-Uhlenbeck process of correlation time ``tracking_error_time_s``, stepped exactly, then smoothed by a
first-order lag of ``tracking_error_smoothing_s``, standard deviation ``tracking_error_m``), physiological
tremor (three sinusoids between 8 and 12 Hz of random phase, ``tremor_amplitude_m`` in all), and
signal-dependent motor noise (Harris and Wolpert 1998, "Signal-dependent noise determines motor planning",
Nature 394: the noise of a motor command grows with its size, its standard deviation a constant fraction of
it): a unit Gaussian 3-vector per step, through the same first-order lag as the tracking error (the
muscles' low pass), that the operator's law scales by ``force_noise_ratio`` times the hand's force. The
fraction, a force's coefficient of variation, is some 1-5 % for moderate forces (Jones, Hamilton and Wolpert
2002, J. Neurophysiol. 88).

The smoothing: a tracking error is a movement of the hand, made through the same muscles as the intended
one, so it has a velocity; an Ornstein-Uhlenbeck path has none (it is nowhere differentiable), and its 1 ms
increments (0.19 mm at 3 mm and 0.5 s) gave the 300 N/m hand a force rate of some 57 N/s rms, white: 3-4
m/s^2 rms of commanded tool acceleration at the paper's damping, set by the simulation's step rather than by
any hand. Through a 40 ms lag the error's rate is some 20 mm/s rms (6 N/s of force rate)."""

import math
from dataclasses import dataclass

import numpy as np

from vg_drake.jit import kernel


@dataclass
class ImperfectionSettings:
    """Seeded human imperfection (see the module doc). Units: m, s, Hz."""

    tracking_error_m: float = 0.003
    tracking_error_time_s: float = 0.5
    tracking_error_smoothing_s: float = 0.04
    tremor_amplitude_m: float = 0.0003
    force_noise_ratio: float = 0.03


class Imperfections:
    """The lateral error e(t) (3-vector, m), tremor (3-vector, m) and unit motor noise of one seeded
    operator."""

    def __init__(self, settings: ImperfectionSettings, seed: int, duration_s: float, step_s: float = 0.001):
        # Independent streams, so that a longer duration extends the same operator instead of drawing
        # another one (the noise is drawn last and in order: its prefix does not depend on its length).
        start_rng, tremor_rng, noise_rng, motor_rng = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)
        )
        count = int(np.ceil(duration_s / step_s)) + 2
        a = np.exp(-step_s / settings.tracking_error_time_s)
        noise = noise_rng.normal(size=(count, 3)) * settings.tracking_error_m * np.sqrt(1 - a * a)
        error = np.empty((count, 3))
        error[0] = start_rng.normal(size=3) * settings.tracking_error_m  # the stationary distribution
        for k in range(1, count):
            error[k] = a * error[k - 1] + noise[k]
        self._error = smoothed(error, step_s, settings)
        self._motor_noise = unit_lagged_noise(motor_rng.normal(size=(count, 3)), step_s, settings)
        self._force_noise_ratio = settings.force_noise_ratio
        self._step = step_s
        self._tremor_frequencies = tremor_rng.uniform(8.0, 12.0, size=3)
        self._tremor_phases = tremor_rng.uniform(0.0, 2 * np.pi, size=(3, 3))
        self._tremor_amplitude = settings.tremor_amplitude_m / 3.0

    def packed(self) -> tuple:
        """What the kernels take: (error grid, step [s], tremor frequencies [Hz], phases [rad], amplitude,
        unit motor-noise grid, force-noise ratio)."""
        return (
            self._error,
            self._step,
            self._tremor_frequencies,
            self._tremor_phases,
            self._tremor_amplitude,
            self._motor_noise,
            self._force_noise_ratio,
        )

    def motor_noise(self, t: float) -> np.ndarray:
        """The unit motor noise at t (the operator's law scales it by the force and the ratio)."""
        return grid_sample_at(self._motor_noise, self._step, float(t))

    def lateral_error(self, t: float) -> np.ndarray:
        return grid_sample_at(self._error, self._step, float(t))

    def tremor(self, t: float) -> np.ndarray:
        return tremor_at(self._tremor_frequencies, self._tremor_phases, self._tremor_amplitude, float(t))


def smoothed(error: np.ndarray, step_s: float, settings: ImperfectionSettings) -> np.ndarray:
    """The OU samples through the exact step of a first-order lag of ``tracking_error_smoothing_s`` (0: none),
    scaled by ``sqrt(1 + tau / T)`` so that the standard deviation stays ``tracking_error_m`` (a first-order
    lag of tau passes ``T / (T + tau)`` of an OU process's variance, T its correlation time); causal, so a
    longer grid extends the same path."""
    tau, T = settings.tracking_error_smoothing_s, settings.tracking_error_time_s
    if tau <= 0:
        return error
    b = math.exp(-step_s / tau)
    return _lagged(error, b, error[0]) * math.sqrt(1.0 + tau / T)


def unit_lagged_noise(white: np.ndarray, step_s: float, settings: ImperfectionSettings) -> np.ndarray:
    """Unit white noise through the exact step of a first-order lag of ``tracking_error_smoothing_s`` (none
    at 0), rescaled to unit variance (a lag of tau passes ``(1 - b) / (1 + b)`` of white noise's variance,
    b = exp(-step / tau)); causal, started at its stationary spread."""
    tau = settings.tracking_error_smoothing_s
    if tau <= 0:
        return white
    b = math.exp(-step_s / tau)
    return _lagged(white, b, white[0] * math.sqrt((1.0 - b) / (1.0 + b))) * math.sqrt((1.0 + b) / (1.0 - b))


def _lagged(samples: np.ndarray, b: float, first: np.ndarray) -> np.ndarray:
    """``samples`` through the exact step of a first-order lag, ``out[k] = b out[k-1] + (1 - b) samples[k]``,
    from ``out[0] = first``."""
    out = np.empty_like(samples)
    out[0] = first
    for k in range(1, len(samples)):
        out[k] = b * out[k - 1] + (1.0 - b) * samples[k]
    return out


@kernel
def grid_sample_at(grid, step, t):
    """The row of a grid of samples every ``step`` (the lateral error e, the unit motor noise) at or before t
    (clamped to the grid)."""
    k = min(max(int(t / step), 0), len(grid) - 1)
    return grid[k]


@kernel
def tremor_at(frequencies, phases, amplitude, t):
    """``amplitude * sum_i sin(2 pi f_i t + phase_i)`` per axis (three sinusoids)."""
    tremor = np.zeros(3)
    for axis in range(3):
        for i in range(3):
            tremor[axis] += math.sin(2 * np.pi * frequencies[i] * t + phases[i, axis])
        tremor[axis] *= amplitude
    return tremor
