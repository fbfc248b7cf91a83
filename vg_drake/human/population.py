"""A population of simulated operators: each seed draws one person, so that a study's repetitions are
different people.

Every trait of :data:`TRAITS` is log-normal about the operator's median (:class:`OperatorConfig`'s value),
``median exp(spread z)`` with z a standard normal clipped to +-2 (so a drawn person stays within the
published range of a median inside it), times ``OperatorConfig.individual_spread``. The draw uses its own
stream of the seed (the imperfections use others), so a person's traits do not depend on the run's length.

The spreads are the between-person spreads reported for each trait; ``low`` and ``high`` the range the
literature reports across people and conditions, which the tests hold every drawn person to
(tests/test_operator_laws.py). ``traits_of`` gives a person's traits by name, as a study's table
records them.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from vg_drake.human.config import OperatorConfig

POPULATION_STREAM = 4  # the seed's child stream of the draw (the imperfections use children 0-3)
CLIP_Z = 2.0


@dataclass(frozen=True)
class Trait:
    """One drawn trait: the ``field`` of :class:`OperatorConfig` (``imperfections.`` for an imperfection),
    its log-normal ``spread`` between people, the published range ``low``-``high`` in its units, and where
    the range comes from."""

    field: str
    spread: float
    low: float
    high: float
    unit: str
    source: str


TRAITS = (
    Trait("preferred_speed_m_per_s", 0.2, 0.05, 0.4, "m/s", "unhurried hand speeds along a path"),
    Trait("steering_time_s", 0.3, 0.05, 0.5, "s", "Accot and Zhai 1997, 1999: the steering law's b"),
    Trait("fitts_slope_s_per_bit", 0.25, 0.05, 0.35, "s/bit", "MacKenzie 1992: Fitts' law's b"),
    Trait("hand_stiffness", 0.25, 100.0, 1000.0, "N/m", "Mussa-Ivaldi et al. 1985; Tsuji et al. 1995"),
    Trait("hand_damping", 0.25, 5.0, 40.0, "N s/m", "Tsuji et al. 1995"),
    Trait("visual_delay_s", 0.15, 0.1, 0.25, "s", "Miall et al. 1993; Saunders and Knill 2003"),
    Trait("correction_gain_per_s", 0.25, 1.0, 5.0, "1/s", "McRuer and Jex 1967's crossover frequency"),
    Trait("imperfections.tracking_error_m", 0.25, 0.001, 0.006, "m", "lateral error of tracking a path"),
    Trait("imperfections.force_noise_ratio", 0.3, 0.005, 0.08, "-", "Jones, Hamilton and Wolpert 2002"),
)


def _get(config, name: str) -> float:
    owner, _, leaf = name.rpartition(".")
    return getattr(config.imperfections if owner else config, leaf)


def draw_individual(config: OperatorConfig) -> OperatorConfig:
    """The person ``config.seed`` draws about the medians of ``config`` (see the module doc), with
    ``individual_spread`` 0 (it is one person); ``individual_spread`` 0 in gives a copy."""
    rng = np.random.default_rng(np.random.SeedSequence(config.seed).spawn(POPULATION_STREAM + 1)[-1])
    z = np.clip(rng.normal(size=len(TRAITS)), -CLIP_Z, CLIP_Z) * config.individual_spread
    drawn = {
        trait.field: _get(config, trait.field) * math.exp(trait.spread * k)
        for trait, k in zip(TRAITS, z, strict=True)
    }
    imperfections = dataclasses.replace(
        config.imperfections,
        **{name.split(".")[1]: value for name, value in drawn.items() if name.startswith("imperfections.")},
    )
    return dataclasses.replace(
        config,
        individual_spread=0.0,
        imperfections=imperfections,
        **{name: value for name, value in drawn.items() if "." not in name},
    )


def traits_of(config: OperatorConfig) -> dict[str, float]:
    """The drawn person's traits by field name (``operator.`` + the field), with the stiffest hand's
    impedance (``operator.stiffest_hand_stiffness``, ``operator.stiffest_hand_damping``)."""
    person = config.individual()
    traits = {f"operator.{trait.field}": float(_get(person, trait.field)) for trait in TRAITS}
    stiffness, damping = person.stiffest_hand()
    return {
        **traits,
        "operator.stiffest_hand_stiffness": stiffness,
        "operator.stiffest_hand_damping": damping,
    }
