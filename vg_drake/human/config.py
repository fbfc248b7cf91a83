"""The simulated operator's settings (see :class:`vg_drake.systems.human.HumanOperator`)."""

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
)


@dataclass
class OperatorConfig:
    """The simulated operator.

    Attributes:
        seed: seeds the imperfections.
        preferred_speed_m_per_s: the speed the operator means to move the tool at along its route [m/s].
        hand_stiffness: K_h of the hand impedance [N/m] (relaxed grasp: 200-800 N/m, Tsumugiwa et al. 2002).
        hand_damping: B_h [N s/m] (5-30 N s/m, Rahman et al. 2002).
        motor_time_constant_s: the hand's intended velocity follows the route's with this first-order lag
            [s], so it turns smoothly where the route turns (a hand is no step source; muscle activation
            and deactivation take some 10-50 ms, Winters & Stark 1985).
        lead_m: the intended point slows down as it leads the tool by up to this much [m].
        visual_delay_s: delay of the visual correction [s] (about 150 ms of visuomotor latency).
        correction_gain_per_s: gain of the visual correction of the tool's lateral error [1/s].
        correction_limit_m: largest correction [m].
        corner_acceleration_m_per_s2: a_c, the most the hand's intended velocity changes per second at a
            corner of the route [m/s^2]: the intention slows into a corner that turns the route by theta
            to ``a_c motor_time_constant_s / (2 sin(theta / 2))`` and speeds up out of it at a_c (a person
            slows where the path turns: Lacquaniti, Terzuolo and Viviani 1983; the peak acceleration of an
            unhurried 10-30 cm reach is some 2-7 m/s^2, Flash and Hogan 1985's minimum-jerk profile,
            5.77 D / T^2). On the Buzz-Wire route the default operator slows to 0.073 m/s at p_A (a turn of
            110 degrees) and to 0.06 m/s where it reverses at the wire's end; a 0.4 m/s operator turning at
            p_A within 40 ms would otherwise ask 16 m/s^2 of its hand (0.4 m/s x 1.64 / 0.04 s).
        imperfections: lateral tracking error and tremor.
    """

    seed: int = 0
    preferred_speed_m_per_s: float = 0.08
    hand_stiffness: float = 300.0
    hand_damping: float = 15.0
    motor_time_constant_s: float = 0.04
    lead_m: float = 0.02
    visual_delay_s: float = 0.15
    correction_gain_per_s: float = 2.0
    correction_limit_m: float = 0.01
    corner_acceleration_m_per_s2: float = 3.0
    imperfections: ImperfectionSettings = field(default_factory=ImperfectionSettings)

    def validate(self, owner: str = "operator") -> None:
        """Raises ValueError naming the first bad field (as ``<owner>.<field>``) and its value."""
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"{owner}.seed must be a non-negative integer, got {self.seed!r}")
        require_positive_numbers(self, owner, *_POSITIVE)
        for name in (
            "tracking_error_m",
            "tracking_error_time_s",
            "tracking_error_smoothing_s",
            "tremor_amplitude_m",
        ):
            value = getattr(self.imperfections, name)
            if not (math.isfinite(value) and value >= 0) or (name == "tracking_error_time_s" and value == 0):
                raise ValueError(f"{owner}.imperfections.{name} must be non-negative, got {value!r}")
