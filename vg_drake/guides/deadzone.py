"""The stiffness term of the unified framework with dead-zones (paper Eq. 44-47, 52-53).

All 6-vectors are in Drake order, ``[rotational; translational]``, and expressed in W unless noted. The
laws are compiled kernels on packed commands and regions (:mod:`vg_drake.guides.packing`);
:func:`stiffness_term`, :func:`region_term` and :func:`stiffness_potential` take the dataclasses and pack
them for one call.
"""

import math

import numpy as np

from vg_drake.guides.command import DeadZoneRegion, GuideCommand
from vg_drake.guides.packing import (
    NUM_REGIONS,
    R_O,
    R_P,
    REGION_DISTANCE_GAIN,
    REGION_HAS_DISTANCE_GAIN,
    REGION_HAS_ORIGIN,
    REGION_K_LOWER,
    REGION_K_UPPER,
    REGION_LOWER,
    REGION_ORIGIN,
    REGION_R_ROTATION,
    REGION_R_TRANSLATION,
    REGION_SIZE,
    REGION_UPPER,
    STIFFNESS,
    pack_command,
    pack_region,
    region_offset,
)
from vg_drake.jit import kernel


@kernel
def dead_zone(
    e: np.ndarray, k_upper: np.ndarray, k_lower: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    """Eq. 45 per component: ``K+ (e - e_max)`` for e > e_max, ``K- (e - e_min)`` for e < e_min, else 0.

    Infinite bounds are allowed (no wall on that side): ``e - inf`` is -inf, clipped to 0 before scaling.
    """
    z = np.empty(len(e))
    for i in range(len(e)):
        z[i] = k_upper[i] * max(e[i] - upper[i], 0.0) + k_lower[i] * min(e[i] - lower[i], 0.0)
    return z


@kernel
def rotate_blocks(packed: np.ndarray, rotation: int, translation: int, x: np.ndarray, transpose: bool):
    """``diag(R_rot, R_trans) x`` (or its transpose times x) for two row-major 3x3 matrices stored at the
    offsets ``rotation`` and ``translation`` of ``packed``: the map of Eq. 23 / 47 between W and a frame."""
    out = np.empty(6)
    for block in range(2):
        offset = rotation if block == 0 else translation
        for i in range(3):
            total = 0.0
            for k in range(3):
                index = offset + 3 * k + i if transpose else offset + 3 * i + k
                total += packed[index] * x[3 * block + k]
            out[3 * block + i] = total
    return out


@kernel
def _region_error_and_bounds(e_x: np.ndarray, region: np.ndarray, distance_m: float, p_WT: np.ndarray):
    """The region's error ``R_R^T e_xi`` (Eq. 47) and its bounds (Eq. 52 with a distance gain)."""
    e = e_x.copy()
    if region[REGION_HAS_ORIGIN] > 0.5:
        for i in range(3):
            e[3 + i] = region[REGION_ORIGIN + i] - p_WT[i]
    z = rotate_blocks(region, REGION_R_ROTATION, REGION_R_TRANSLATION, e, True)
    lower, upper = np.empty(6), np.empty(6)
    for i in range(6):
        if region[REGION_HAS_DISTANCE_GAIN] > 0.5:
            upper[i] = region[REGION_DISTANCE_GAIN + i] * distance_m
            lower[i] = -upper[i]
        else:
            lower[i], upper[i] = region[REGION_LOWER + i], region[REGION_UPPER + i]
    return z, lower, upper


@kernel
def region_term_packed(
    e_x: np.ndarray, region: np.ndarray, distance_m: float, p_WT: np.ndarray
) -> np.ndarray:
    """Eq. 47 for a packed region: ``R_R Z(R_R^T e_xi)`` in W; with a distance gain the bounds are
    ``-/+ kappa d`` (Eq. 52). ``e_xi`` is e_x, or with the region's origin ``[e_rot; origin_W - p_WT]``."""
    z, lower, upper = _region_error_and_bounds(e_x, region, distance_m, p_WT)
    zone = dead_zone(
        z,
        region[REGION_K_UPPER : REGION_K_UPPER + 6],
        region[REGION_K_LOWER : REGION_K_LOWER + 6],
        lower,
        upper,
    )
    return rotate_blocks(region, REGION_R_ROTATION, REGION_R_TRANSLATION, zone, False)


@kernel
def _translation_norm(e_x: np.ndarray) -> float:
    return math.sqrt(e_x[3] * e_x[3] + e_x[4] * e_x[4] + e_x[5] * e_x[5])


@kernel
def stiffness_term_packed(e_x: np.ndarray, command: np.ndarray, p_WT: np.ndarray) -> np.ndarray:
    """u_s of Eq. 44-46 in W for a packed command: the plain spring ``R_t (K * R_t^T e_x)`` plus every
    region term, for the tool at ``p_WT``. The distance of Eq. 52 is ``||p_d - p||``, the norm of the
    translational part of e_x."""
    e_t = rotate_blocks(command, R_O, R_P, e_x, True)
    for i in range(6):
        e_t[i] *= command[STIFFNESS + i]
    u = rotate_blocks(command, R_O, R_P, e_t, False)
    regions = int(command[NUM_REGIONS])
    if regions > 0:
        distance = _translation_norm(e_x)
        for index in range(regions):
            start = region_offset(index)
            u += region_term_packed(e_x, command[start : start + REGION_SIZE], distance, p_WT)
    return u


@kernel
def stiffness_potential_packed(e_x: np.ndarray, command: np.ndarray, p_WT: np.ndarray) -> float:
    """The energy [J] stored in the stiffness term of a packed command at pose error e_x: the potential
    whose gradient in e_x is :func:`stiffness_term_packed` (``1/2 (R_t^T e)^T K (R_t^T e)`` plus, per region
    and axis, ``1/2 K+ (z - e_max)^2`` above the bound and ``1/2 K- (z - e_min)^2`` below it). For a region
    with a distance gain (Eq. 52) the bounds move with the distance, so its term is evaluated with the
    bounds of the current distance (not an exact potential there)."""
    e_t = rotate_blocks(command, R_O, R_P, e_x, True)
    energy = 0.0
    for i in range(6):
        energy += 0.5 * e_t[i] * command[STIFFNESS + i] * e_t[i]
    regions = int(command[NUM_REGIONS])
    if regions > 0:
        distance = _translation_norm(e_x)
        for index in range(regions):
            region = command[region_offset(index) : region_offset(index) + REGION_SIZE]
            z, lower, upper = _region_error_and_bounds(e_x, region, distance, p_WT)
            for i in range(6):
                above, below = max(z[i] - upper[i], 0.0), min(z[i] - lower[i], 0.0)
                energy += 0.5 * region[REGION_K_UPPER + i] * above * above
                energy += 0.5 * region[REGION_K_LOWER + i] * below * below
    return energy


def region_term(e_x: np.ndarray, region: DeadZoneRegion, distance_m: float, p_WT: np.ndarray) -> np.ndarray:
    """Eq. 47 for ``region`` (:func:`region_term_packed`)."""
    return region_term_packed(np.asarray(e_x, dtype=float), pack_region(region), float(distance_m), p_WT)


def stiffness_term(e_x: np.ndarray, command: GuideCommand, p_WT: np.ndarray) -> np.ndarray:
    """u_s of Eq. 44-46 for ``command`` (:func:`stiffness_term_packed`)."""
    return stiffness_term_packed(np.asarray(e_x, dtype=float), pack_command(command), np.asarray(p_WT, float))


def stiffness_potential(e_x: np.ndarray, command: GuideCommand, p_WT: np.ndarray) -> float:
    """The stiffness potential of ``command`` (:func:`stiffness_potential_packed`)."""
    return stiffness_potential_packed(
        np.asarray(e_x, dtype=float), pack_command(command), np.asarray(p_WT, float)
    )
