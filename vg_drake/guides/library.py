"""Ready-made virtual guides of the paper (Sections 3.1-3.2.2): each is one choice of GuideCommand values.

Guides (a :class:`GuideCommand`): point attractor, free motion with damping, line guide (motion along one
line only), path-tangent guide. Regions (a :class:`DeadZoneRegion`, added to a command's ``regions``): plane
wall, slab, box, orientation cone. Positions in W [m], stiffness [N/m] / [N m/rad], damping [N s/m] /
[N m s/rad].
"""

from dataclasses import replace

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.guides.command import (
    PAPER_DAMPING,
    PAPER_MASS,
    PAPER_STIFFNESS,
    AxisBounds,
    AxisGains,
    DeadZoneRegion,
    GuideCommand,
)
from vg_drake.robot.spatial import rotation_with_axis_along

NO_STIFFNESS = AxisGains(0.0, 0.0)


def point_attractor(
    X_WD: RigidTransform,
    stiffness: AxisGains = PAPER_STIFFNESS,
    damping: AxisGains = PAPER_DAMPING,
    mass: AxisGains = PAPER_MASS,
) -> GuideCommand:
    """A spring towards the pose X_WD (Sec. 3.1, the *point* constraint)."""
    return GuideCommand(X_WD=X_WD, stiffness=stiffness, damping=damping, mass=mass)


def free_motion(
    X_WD: RigidTransform,
    damping: AxisGains = PAPER_DAMPING,
    orientation_stiffness: float = PAPER_STIFFNESS.rotational[0],
    mass: AxisGains = PAPER_MASS,
) -> GuideCommand:
    """Damping only on the position (K = 0, Sec. 3.2.2); the orientation is held at X_WD's by a rotational
    spring (0 frees it too)."""
    return GuideCommand(
        X_WD=X_WD, stiffness=AxisGains(0.0, orientation_stiffness), damping=damping, mass=mass
    )


def line_guide(
    p_from: np.ndarray,
    p_to: np.ndarray,
    R_WD: RotationMatrix,
    stiffness: float = 100.0,
    orientation_stiffness: float = 100.0,
    damping: AxisGains = PAPER_DAMPING,
    mass: AxisGains = PAPER_MASS,
) -> GuideCommand:
    """Motion only along the line p_from -> p_to, orientation held at R_WD (zone B of Sec. 4:
    ``K = 100 diag(0, 1, 1, 1, 1, 1)`` in a task frame whose x axis is the line)."""
    R_WK = rotation_with_axis_along(np.asarray(p_to, dtype=float) - np.asarray(p_from, dtype=float), 0)
    return GuideCommand(
        X_WD=RigidTransform(R_WD, np.asarray(p_to, dtype=float)),
        R_WK_translation=R_WK,
        stiffness=AxisGains([0.0, stiffness, stiffness], orientation_stiffness),
        damping=damping,
        mass=mass,
    )


def path_tangent_guide(
    X_WP: RigidTransform,
    tangent_W: np.ndarray,
    stiffness: AxisGains = PAPER_STIFFNESS,
    damping: AxisGains = PAPER_DAMPING,
    mass: AxisGains = PAPER_MASS,
) -> GuideCommand:
    """On-path guide (i) of Sec. 3.2.1 / 4: task frame x along the path tangent at the path pose X_WP, no
    stiffness along it, ``stiffness`` on the other axes (its translational x entry is ignored)."""
    R_WK = rotation_with_axis_along(tangent_W, 0)
    gains = AxisGains([0.0, *stiffness.translational[1:]], stiffness.rotational)
    return GuideCommand(X_WD=X_WP, R_WK_translation=R_WK, stiffness=gains, damping=damping, mass=mass)


def _translational_region(
    origin_W,
    R_WR: RotationMatrix,
    lower: np.ndarray,
    upper: np.ndarray,
    stiffness_lower: np.ndarray,
    stiffness_upper: np.ndarray,
) -> DeadZoneRegion:
    return DeadZoneRegion(
        stiffness_upper=AxisGains(stiffness_upper, 0.0),
        stiffness_lower=AxisGains(stiffness_lower, 0.0),
        lower=AxisBounds(lower, -np.inf),
        upper=AxisBounds(upper, np.inf),
        R_WR_translation=R_WR,
        origin_W=np.asarray(origin_W, dtype=float),
    )


def plane_wall(point_W: np.ndarray, normal_W: np.ndarray, stiffness: float = 2000.0) -> DeadZoneRegion:
    """A wall through ``point_W``; ``normal_W`` points into the forbidden side (Fig. 2, 5).

    In the region frame (z along the normal) the error is ``e_z = (point - p) . n``, allowed for
    ``e_z >= 0``; beyond the wall the spring ``stiffness`` pushes back: penetration F/K under a push F.
    """
    R_WR = rotation_with_axis_along(normal_W, 2)
    inf = np.inf
    return _translational_region(
        point_W, R_WR, [-inf, -inf, 0.0], [inf, inf, inf], [0.0, 0.0, stiffness], [0.0, 0.0, 0.0]
    )


def slab_region(
    center_W: np.ndarray,
    normal_W: np.ndarray,
    half_width_m: float,
    stiffness_upper: float = 2000.0,
    stiffness_lower: float = 2000.0,
) -> DeadZoneRegion:
    """The slab ``|(p - center) . n| <= half_width`` (Eq. 43-45 along one axis): ``stiffness_upper`` (K+)
    acts beyond the face on the -n side (e_z > e_max), ``stiffness_lower`` (K-) beyond the +n face."""
    if not (np.isfinite(half_width_m) and half_width_m >= 0):
        raise ValueError(f"half_width_m must be >= 0, got {half_width_m!r}")
    R_WR = rotation_with_axis_along(normal_W, 2)
    inf = np.inf
    return _translational_region(
        center_W,
        R_WR,
        [-inf, -inf, -half_width_m],
        [inf, inf, half_width_m],
        [0.0, 0.0, stiffness_lower],
        [0.0, 0.0, stiffness_upper],
    )


def box_region(
    center_W: np.ndarray,
    R_WB: RotationMatrix,
    half_extents_m: np.ndarray,
    stiffness: float = 2000.0,
) -> DeadZoneRegion:
    """Keeps the tool inside the box centred at ``center_W`` with axes R_WB and the given half extents."""
    half = np.asarray(half_extents_m, dtype=float)
    if half.shape != (3,) or not np.all(np.isfinite(half)) or np.any(half < 0):
        raise ValueError(f"half_extents_m must be three non-negative numbers, got {half_extents_m!r}")
    return _translational_region(center_W, R_WB, -half, half, np.full(3, stiffness), np.full(3, stiffness))


def orientation_cone(
    stiffness: float = 50.0,
    half_angle_rad: float | None = None,
    distance_gain: float | None = None,
    R_WR: RotationMatrix | None = None,
) -> DeadZoneRegion:
    """An orientation dead-zone about the command's desired orientation: free within ``half_angle_rad`` on
    each rotational axis, or within ``distance_gain * ||p_d - p||`` (Eq. 52, zone A of Sec. 4); beyond, a
    rotational spring. ``R_WR`` orients the axes (identity: W's)."""
    if (half_angle_rad is None) == (distance_gain is None):
        raise ValueError(
            "give exactly one of half_angle_rad and distance_gain, "
            f"got {half_angle_rad!r} and {distance_gain!r}"
        )
    region = DeadZoneRegion(
        stiffness_upper=AxisGains(0.0, stiffness),
        stiffness_lower=AxisGains(0.0, stiffness),
        lower=AxisBounds(-np.inf, -(half_angle_rad or 0.0)),
        upper=AxisBounds(np.inf, half_angle_rad or 0.0),
        R_WR_rotation=R_WR if R_WR is not None else RotationMatrix(),
    )
    if distance_gain is not None:
        region = replace(region, distance_gain=AxisGains(0.0, distance_gain))
    return region


__all__ = [
    "NO_STIFFNESS",
    "box_region",
    "free_motion",
    "line_guide",
    "orientation_cone",
    "path_tangent_guide",
    "plane_wall",
    "point_attractor",
    "slab_region",
]
