"""The motor-control laws the simulated operator's intention follows, each from the paper that found it.

- **Minimum jerk** (Flash and Hogan 1985, "The coordination of arm movements: an experimentally confirmed
  mathematical model", J. Neurosci. 5(7)): an unconstrained point-to-point reach of length D in time T
  follows ``x(t) = D (10 tau^3 - 15 tau^4 + 6 tau^5)``, tau = t / T: a bell-shaped speed, peaked at mid-
  movement at 1.875 times the mean speed (:func:`minimum_jerk`).
- **Fitts' law** (Fitts 1954; the Shannon form of MacKenzie 1992, "Fitts' law as a research and design tool
  in human-computer interaction", Human-Computer Interaction 7): a reach of length D to a target of width W
  takes ``T = a + b log2(D / W + 1)`` (:func:`fitts_duration`); b is some 0.1-0.3 s/bit for the hand and
  arm, a a few tenths of a second at most.
- **The steering law** (Accot and Zhai 1997, "Beyond Fitts' law: models for trajectory-based HCI tasks",
  CHI '97): steering through a tunnel of width W takes ``T = a + b integral ds / W(s)``, which holds when the
  speed along it is ``v = W / b`` (:func:`steering_speed`; b, the time constant of the person and the device,
  some 0.05-0.3 s across devices: Accot and Zhai 1999).
- **The power law of curvature** (Lacquaniti, Terzuolo and Viviani 1983, "The law relating the kinematic
  and figural aspects of drawing movements", Acta Psychologica 54: the angular velocity goes with the
  curvature to the power 2/3, so the speed as the radius of curvature to the power 1/3; with the offset of
  Viviani and Stucchi 1992, J. Exp. Psychol. HPP 18(3), that lets the speed saturate on straight stretches):
  ``v = v_0 (1 + kappa / alpha)^(-beta)``, beta = 1/3 (individual exponents 0.25-0.4), alpha the curvature
  above which the path slows the hand (:func:`power_law_factor`).
"""

import math

from vg_drake.jit import kernel

MINIMUM_JERK_PEAK_TO_MEAN = 1.875  # 30 / 16: the speed of minimum_jerk at tau = 1/2 over its mean


@kernel
def minimum_jerk(tau: float) -> float:
    """The fraction of a minimum-jerk reach done at the normalized time tau (clamped to [0, 1]):
    ``10 tau^3 - 15 tau^4 + 6 tau^5``."""
    tau = min(max(tau, 0.0), 1.0)
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


def fitts_duration(distance_m: float, width_m: float, intercept_s: float, slope_s_per_bit: float) -> float:
    """Fitts' law in its Shannon form: ``a + b log2(D / W + 1)`` [s] for a reach of ``distance_m`` to a
    target of ``width_m``."""
    return intercept_s + slope_s_per_bit * math.log2(distance_m / width_m + 1.0)


@kernel
def steering_speed(width: float, steering_time: float) -> float:
    """The steering law's speed through a tunnel of ``width`` [m]: ``W / b`` [m/s] (inf for an infinite
    width)."""
    return width / steering_time


@kernel
def power_law_factor(curvature: float, onset: float, exponent: float) -> float:
    """The power law of curvature's slowing, ``(1 + kappa / alpha)^(-beta)``: 1 on a straight path."""
    return (1.0 + curvature / onset) ** (-exponent)
