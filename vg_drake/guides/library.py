"""Ready-made virtual guides of the paper (Sections 3.1-3.2.2): each is one choice of GuideCommand values.

Guides (a :class:`GuideCommand`): point attractor, free motion with damping, line guide (motion along one
line only), path-tangent guide, the approach guide of Sec. 3.2.2 (:func:`approach_guide`, turned towards its
target at every tick by :func:`towards_target`), and any guide made to follow the path proxy
(:func:`follow_proxy`). Regions (a :class:`DeadZoneRegion`, added to a command's ``regions``): plane
wall, slab, box, orientation cone. Positions in W [m], stiffness [N/m] / [N m/rad], damping [N s/m] /
[N m s/rad].
"""

from dataclasses import replace

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from vg_drake.guides.command import (
    PAPER_DAMPING,
    PAPER_MASS,
    PAPER_STIFFNESS,
    POSITIONS_ONLY,
    AxisBounds,
    AxisGains,
    DeadZoneRegion,
    GuideCommand,
    NullSpaceTask,
    PathSpeedLimit,
)
from vg_drake.guides.policy import ProxyState
from vg_drake.robot.spatial import norm, rotation_with_axis_along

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
    *,
    force_limit: AxisBounds | None = None,
    path_speed_limit: PathSpeedLimit | None = None,
) -> GuideCommand:
    """On-path guide (i) of Sec. 3.2.1 / 4: task frame x along the path tangent at the path pose X_WP, no
    stiffness along it, ``stiffness`` on the other axes (its translational x entry is ignored). Optionally
    (not the paper's) the admitted wrench bounded per task axis and the tool's path rate held to Eq. 42
    (:class:`GuideCommand`'s ``force_limit`` and ``path_speed_limit``)."""
    R_WK = rotation_with_axis_along(tangent_W, 0)
    gains = AxisGains([0.0, *stiffness.translational[1:]], stiffness.rotational)
    return GuideCommand(
        X_WD=X_WP,
        R_WK_translation=R_WK,
        stiffness=gains,
        damping=damping,
        mass=mass,
        force_limit=force_limit,
        path_speed_limit=path_speed_limit,
    )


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


def approach_guide(
    X_WD: RigidTransform,
    *,
    damping_towards: float,
    damping_across: float,
    damping_away: float,
    rotational_damping: float,
    mass: AxisGains,
    orientation_stiffness: float,
    orientation_gain_rad_per_m: float,
    q_opt: np.ndarray,
    posture_gain: float = 0.5,
    regions: tuple[DeadZoneRegion, ...] = (),
) -> GuideCommand:
    """Approaching the position of X_WD (Sec. 3.2.2): no position spring; along the task frame's z axis,
    which :func:`towards_target` turns towards X_WD's position, the damping is ``damping_towards`` (b1)
    moving towards it and ``damping_away`` (b2) away, ``damping_across`` (b0) across (Eq. 50: the preferred
    directions of Fig. 4); the positions selected and the orientation left to the posture task towards
    ``q_opt`` [rad] (S of Eq. 51, Eq. 54); the orientation free within ``orientation_gain_rad_per_m`` times
    the distance to X_WD's position [rad/m], beyond it a spring of ``orientation_stiffness`` [N m/rad]
    (Eq. 52), so the tool arrives in X_WD's orientation. ``regions`` (walls: Eq. 53) come first."""
    return GuideCommand(
        X_WD=X_WD,
        stiffness=NO_STIFFNESS,
        damping=AxisGains([damping_across, damping_across, damping_towards], rotational_damping),
        damping_negative=AxisGains([damping_across, damping_across, damping_away], rotational_damping),
        mass=mass,
        regions=(
            *regions,
            orientation_cone(stiffness=orientation_stiffness, distance_gain=orientation_gain_rad_per_m),
        ),
        selection=POSITIONS_ONLY,
        null_space=NullSpaceTask(q_opt=np.asarray(q_opt, dtype=float), posture_gain=posture_gain),
    )


def towards_target(command: GuideCommand, p_WT: np.ndarray) -> GuideCommand:
    """``command`` with its translational task frame's z axis pointing from the tool at ``p_WT`` [m] to the
    command's desired position (R_p of Eq. 50; the identity within 1 um of it)."""
    towards = command.desired_position() - p_WT
    R_p = rotation_with_axis_along(towards, 2) if norm(towards) > 1e-6 else RotationMatrix()
    return command.moved(command.X_WD, R_WK_translation=R_p)


def follow_proxy(
    command: GuideCommand, proxy: ProxyState, regions: tuple[DeadZoneRegion, ...] | None = None
) -> GuideCommand:
    """``command`` tracking the path proxy (Sec. 3.2.1, Eq. 49): its desired pose, velocity and acceleration
    the proxy's, its rotational task frame the proxy's orientation, with ``regions`` where given."""
    return command.moved(
        proxy.X_WP,
        SpatialVelocity(proxy.V_WP),
        SpatialAcceleration(proxy.A_WP),
        R_WK_rotation=proxy.X_WP.rotation(),
        regions=regions,
    )


__all__ = [
    "NO_STIFFNESS",
    "approach_guide",
    "box_region",
    "follow_proxy",
    "free_motion",
    "line_guide",
    "orientation_cone",
    "path_tangent_guide",
    "plane_wall",
    "point_attractor",
    "slab_region",
    "towards_target",
]
