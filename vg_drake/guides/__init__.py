"""The guides floor: the unified parameter set of one control step (:class:`GuideCommand`, Eq. 48), the
dead-zone law (Eq. 45-47), the paper's guides as constructors, and the admittance laws they feed."""

from vg_drake.guides.command import (
    ALL_AXES,
    POSITIONS_ONLY,
    AxisBounds,
    AxisGains,
    AxisSelection,
    DeadZoneRegion,
    GuideCommand,
    NullSpaceTask,
)
from vg_drake.guides.deadzone import dead_zone, stiffness_potential, stiffness_term
from vg_drake.guides.energy import port_energy
from vg_drake.guides.library import (
    NO_STIFFNESS,
    box_region,
    free_motion,
    line_guide,
    orientation_cone,
    path_tangent_guide,
    plane_wall,
    point_attractor,
    slab_region,
)

__all__ = [
    "ALL_AXES",
    "NO_STIFFNESS",
    "POSITIONS_ONLY",
    "AxisBounds",
    "AxisGains",
    "AxisSelection",
    "DeadZoneRegion",
    "GuideCommand",
    "NullSpaceTask",
    "box_region",
    "dead_zone",
    "free_motion",
    "line_guide",
    "orientation_cone",
    "path_tangent_guide",
    "plane_wall",
    "point_attractor",
    "port_energy",
    "slab_region",
    "stiffness_potential",
    "stiffness_term",
]
