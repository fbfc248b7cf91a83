"""Stability maps of the coupled human-robot loop along one task axis (the model, continuous and sampled,
is :mod:`vg_drake.guides.coupled_loop`, where the controller's check of its gains uses it):
:func:`stability_map` evaluates the stability margin on a grid of hand stiffness and damping.

Ranges of the hand from the pHRI literature: stiffness 100-5000 N/m (about 300 N/m relaxed, a few
thousand co-contracted: Mussa-Ivaldi et al. 1985, Perreault et al. 2004), damping 2-100 N s/m (Tsuji et
al. 1995: 5-30 N s/m in a posture task), mass 1-3 kg (Tsuji et al. 1995).
"""

import numpy as np

from vg_drake.guides.coupled_loop import (
    HAND_DAMPING_RANGE,
    HAND_MASS,
    HAND_STIFFNESS_RANGE,
    CoupledAxis,
    HandImpedance,
    UnstableLoopError,
    check_coupled_stability,
    continuous_loop,
    sampled_loop,
    smallest_stable_damping,
    stability_margin,
)

__all__ = [
    "HAND_DAMPING_RANGE",
    "HAND_MASS",
    "HAND_STIFFNESS_RANGE",
    "CoupledAxis",
    "HandImpedance",
    "UnstableLoopError",
    "check_coupled_stability",
    "continuous_loop",
    "hand_grid",
    "sampled_loop",
    "smallest_stable_damping",
    "stability_map",
    "stability_margin",
]


def stability_map(
    axis: CoupledAxis,
    stiffness_N_per_m: np.ndarray,
    damping_Ns_per_m: np.ndarray,
    hand_mass_kg: float = HAND_MASS,
) -> np.ndarray:
    """The stability margin on the grid (rows: damping, columns: stiffness)."""
    return np.array(
        [
            [stability_margin(axis, HandImpedance(hand_mass_kg, b, k)) for k in stiffness_N_per_m]
            for b in damping_Ns_per_m
        ]
    )


def hand_grid(points: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Log-spaced hand stiffness and damping over the literature's ranges (module doc)."""
    return (
        np.geomspace(*HAND_STIFFNESS_RANGE, points),
        np.geomspace(*HAND_DAMPING_RANGE, points),
    )
