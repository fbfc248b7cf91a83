"""The stiffness term of the unified framework with dead-zones (paper Eq. 44-47, 52-53), as plain functions.

All 6-vectors are in Drake order, ``[rotational; translational]``, and expressed in W unless noted.
"""

import math

import numpy as np

from vg_drake.guides.command import DeadZoneRegion, GuideCommand


def dead_zone(
    e: np.ndarray, k_upper: np.ndarray, k_lower: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    """Eq. 45 per component: ``K+ (e - e_max)`` for e > e_max, ``K- (e - e_min)`` for e < e_min, else 0.

    Infinite bounds are allowed (no wall on that side): ``e - inf`` is -inf, clipped to 0 before scaling.
    """
    return k_upper * np.maximum(e - upper, 0.0) + k_lower * np.minimum(e - lower, 0.0)


def region_term(e_x: np.ndarray, region: DeadZoneRegion, distance_m: float, p_WT: np.ndarray) -> np.ndarray:
    """Eq. 47: ``R_R Z(R_R^T e_xi)`` in W; with ``distance_gain`` the bounds are ``-/+ kappa d`` (Eq. 52).

    ``e_xi`` is e_x, or with the region's ``origin_W`` the error ``[e_rot; origin_W - p_WT]``.
    """
    if region.origin_W is not None:
        e_x = np.concatenate((e_x[:3], region.origin_W - p_WT))
    R = region.region_rotation()
    if region.distance_gain is not None:
        upper = region.distance_gain.vector() * distance_m
        lower = -upper
    else:
        lower, upper = region.lower.vector(), region.upper.vector()
    z = dead_zone(R.T @ e_x, region.stiffness_upper.vector(), region.stiffness_lower.vector(), lower, upper)
    return R @ z


def stiffness_term(e_x: np.ndarray, command: GuideCommand, p_WT: np.ndarray) -> np.ndarray:
    """u_s of Eq. 44-46 in W: the plain spring ``R_t (K * R_t^T e_x)`` plus every region term, for the
    tool at ``p_WT``. The distance of Eq. 52 is ``||p_d - p||``, the norm of the translational part of e_x.
    """
    R_t = command.task_rotation()
    u = R_t @ (command.stiffness.vector() * (R_t.T @ e_x))
    if command.regions:
        t = e_x[3:]
        distance = math.sqrt(t @ t)
        for region in command.regions:
            u = u + region_term(e_x, region, distance, p_WT)
    return u


def stiffness_potential(e_x: np.ndarray, command: GuideCommand, p_WT: np.ndarray) -> float:
    """The energy [J] stored in the stiffness term of ``command`` at pose error e_x: the potential whose
    gradient in e_x is :func:`stiffness_term` (``1/2 (R_t^T e)^T K (R_t^T e)`` plus, per region and axis,
    ``1/2 K+ (z - e_max)^2`` above the bound and ``1/2 K- (z - e_min)^2`` below it). For a region with
    ``distance_gain`` (Eq. 52) the bounds move with the distance, so its term is evaluated with the bounds
    of the current distance (not an exact potential there)."""
    R_t = command.task_rotation()
    e_t = R_t.T @ e_x
    energy = 0.5 * float(e_t @ (command.stiffness.vector() * e_t))
    if command.regions:
        t = e_x[3:]
        distance = math.sqrt(t @ t)
        for region in command.regions:
            e = e_x if region.origin_W is None else np.concatenate((e_x[:3], region.origin_W - p_WT))
            if region.distance_gain is not None:
                upper = region.distance_gain.vector() * distance
                lower = -upper
            else:
                lower, upper = region.lower.vector(), region.upper.vector()
            z = region.region_rotation().T @ e
            above, below = np.maximum(z - upper, 0.0), np.minimum(z - lower, 0.0)
            energy += 0.5 * float(region.stiffness_upper.vector() @ above**2)
            energy += 0.5 * float(region.stiffness_lower.vector() @ below**2)
    return energy
