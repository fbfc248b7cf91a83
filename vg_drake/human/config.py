"""The simulated operator's settings (see :class:`vg_drake.systems.human.HumanOperator`): the median person
of a population (:mod:`vg_drake.human.population`), from which each seed draws one."""

import math
from dataclasses import dataclass, field

from vg_drake.human.imperfections import ImperfectionSettings
from vg_drake.validation import require_positive_numbers

_POSITIVE = (
    "preferred_speed_m_per_s",
    "hand_stiffness",
    "hand_damping",
    "motor_time_constant_s",
    "lead_m",
    "visual_delay_s",
    "correction_gain_per_s",
    "correction_limit_m",
    "corner_acceleration_m_per_s2",
    "steering_time_s",
    "curvature_onset_per_m",
    "power_law_exponent",
    "fitts_slope_s_per_bit",
    "guidance_time_s",
    "co_contraction_width_m",
    "co_contraction_time_s",
)
_NON_NEGATIVE = ("fitts_intercept_s", "co_contraction_gain", "individual_spread")


@dataclass
class OperatorConfig:
    """The simulated operator: the median person of its population; ``seed`` draws one person of it (their
    traits spread about these values by :data:`vg_drake.human.population.TRAITS`, times
    ``individual_spread``) and seeds their imperfections. The laws are in
    :class:`vg_drake.systems.human.HumanOperator` and :mod:`vg_drake.human.motor`.

    Attributes:
        seed: draws the person and seeds their imperfections.
        preferred_speed_m_per_s: the fastest the operator moves along a path that asks no accuracy of it
            [m/s] (unhurried hand speeds along a guided or wide path: 0.1-0.3 m/s).
        steering_time_s: b of the steering law (Accot and Zhai 1997): along a path leg of width W it means
            to move at ``W_seen / b``, W_seen the width it perceives (below) [s] (some 0.05-0.3 s across
            people and devices; 0.15 s: a handle on a robot is no stylus).
        curvature_onset_per_m: alpha of the power law of curvature (Lacquaniti et al. 1983 with Viviani and
            Stucchi 1992's offset): the speed goes as ``(1 + kappa / alpha)^(-beta)`` [1/m] (2: bends tighter
            than 0.5 m radius slow the hand).
        power_law_exponent: beta [-] (1/3; individual exponents 0.25-0.4).
        fitts_intercept_s, fitts_slope_s_per_bit: a and b of Fitts' law (MacKenzie 1992's Shannon form),
            the duration of each line leg, a minimum-jerk reach (Flash and Hogan 1985) to a target of the
            leg's width [s, s/bit] (b some 0.1-0.3 s/bit for the hand and arm).
        guidance_time_s: the width the operator perceives is the path's, widened by what it feels a guide
            do: ``W_seen = W / g``, g the ratio of the ring's lateral error to its own hand's (rms over this
            time [s]), within [0.1, 1]: where a guide holds the ring on the path whatever the hand does, the
            operator learns to go faster, as people do within a second or two of feeling a fixture.
        hand_stiffness: K_h of the relaxed hand at the grip [N/m] (Mussa-Ivaldi, Hogan and Bizzi 1985;
            Tsuji et al. 1995: some 100-1000 N/m from relaxed to co-contracted).
        hand_damping: B_h of the relaxed hand [N s/m] (Tsuji et al. 1995: 5-40 N s/m); it grows with the
            square root of the stiffness as the hand co-contracts (a constant damping ratio).
        co_contraction_gain, co_contraction_width_m, co_contraction_time_s: the hand stiffens as the width
            it perceives shrinks (Burdet et al. 2001, "The central nervous system stabilizes unstable
            dynamics by learning optimal impedance", Nature 414: stiffness rises where accuracy is needed):
            ``K_h (1 + gain min(1, W_c / W_seen))``, reached through a lag of this time [-, m, s].
        motor_time_constant_s: the hand's intended velocity follows the route's with this first-order lag
            [s], so it turns smoothly where the route turns (a hand is no step source; muscle activation
            and deactivation take some 10-50 ms, Winters & Stark 1985).
        lead_m: along a path, the intended point slows down as it leads the tool by up to this much [m].
        visual_delay_s: delay of the visual correction [s] (visuomotor feedback latency, some 0.1-0.2 s:
            Miall et al. 1993; Saunders and Knill 2003).
        correction_gain_per_s: gain of the visual correction of the tool's lateral error [1/s]: the
            crossover frequency of the operator's correction loop (McRuer and Jex 1967's crossover model:
            some 1-5 rad/s with a 0.1-0.2 s delay).
        correction_limit_m: largest correction [m].
        corner_acceleration_m_per_s2: a_c, the most the hand's intended velocity changes per second at a
            corner of a path leg [m/s^2]: the intention slows into a corner that turns the route by theta
            to ``a_c motor_time_constant_s / (2 sin(theta / 2))`` and speeds up out of it at a_c (a reach
            ends at rest, so a path leg after a line starts from ``a_c tau_m / 2``). On the Buzz-Wire route
            the operator reverses at the wire's end at 0.06 m/s.
        individual_spread: how far the seed's person strays from these medians, in units of the
            population's documented spread (1; 0: every seed the median person, with its own noise).
        imperfections: lateral tracking error, tremor and signal-dependent motor noise.
    """

    seed: int = 0
    preferred_speed_m_per_s: float = 0.2
    steering_time_s: float = 0.15
    curvature_onset_per_m: float = 2.0
    power_law_exponent: float = 1.0 / 3.0
    fitts_intercept_s: float = 0.2
    fitts_slope_s_per_bit: float = 0.2
    guidance_time_s: float = 1.0
    hand_stiffness: float = 300.0
    hand_damping: float = 15.0
    co_contraction_gain: float = 1.0
    co_contraction_width_m: float = 0.01
    co_contraction_time_s: float = 0.2
    motor_time_constant_s: float = 0.04
    lead_m: float = 0.02
    visual_delay_s: float = 0.15
    correction_gain_per_s: float = 2.0
    correction_limit_m: float = 0.01
    corner_acceleration_m_per_s2: float = 3.0
    individual_spread: float = 1.0
    imperfections: ImperfectionSettings = field(default_factory=ImperfectionSettings)

    def validate(self, owner: str = "operator") -> None:
        """Raises ValueError naming the first bad field (as ``<owner>.<field>``) and its value."""
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"{owner}.seed must be a non-negative integer, got {self.seed!r}")
        require_positive_numbers(self, owner, *_POSITIVE)
        for name in _NON_NEGATIVE:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{owner}.{name} must be a non-negative number, got {value!r}")
        for name in (
            "tracking_error_m",
            "tracking_error_time_s",
            "tracking_error_smoothing_s",
            "tremor_amplitude_m",
            "force_noise_ratio",
        ):
            value = getattr(self.imperfections, name)
            if not (math.isfinite(value) and value >= 0) or (name == "tracking_error_time_s" and value == 0):
                raise ValueError(f"{owner}.imperfections.{name} must be non-negative, got {value!r}")

    def individual(self) -> "OperatorConfig":
        """The person ``seed`` draws from the population about these medians
        (:func:`vg_drake.human.population.draw_individual`); ``individual_spread`` 0 gives a copy."""
        from vg_drake.human.population import draw_individual

        return draw_individual(self)

    def stiffest_hand(self) -> tuple[float, float]:
        """The hand's impedance at full co-contraction, (K_h [N/m], B_h [N s/m]): what a loop with it must
        stay stable with."""
        factor = 1.0 + self.co_contraction_gain
        return self.hand_stiffness * factor, self.hand_damping * math.sqrt(factor)
