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
    PathSpeedLimit,
)
from vg_drake.guides.coupled_loop import HandImpedance
from vg_drake.guides.deadzone import dead_zone, stiffness_potential, stiffness_term
from vg_drake.guides.energy import port_energy
from vg_drake.guides.library import (
    NO_STIFFNESS,
    approach_guide,
    box_region,
    follow_proxy,
    free_motion,
    line_guide,
    orientation_cone,
    path_tangent_guide,
    plane_wall,
    point_attractor,
    slab_region,
    towards_target,
)
from vg_drake.guides.packing import PackedGuide, pack_command
from vg_drake.guides.policy import GuidePolicy, PackedProxy, ProxyState, ZonePolicy

__all__ = [
    "ALL_AXES",
    "NO_STIFFNESS",
    "POSITIONS_ONLY",
    "AxisBounds",
    "AxisGains",
    "AxisSelection",
    "DeadZoneRegion",
    "GuideCommand",
    "GuidePolicy",
    "HandImpedance",
    "NullSpaceTask",
    "PackedGuide",
    "PackedProxy",
    "PathSpeedLimit",
    "ProxyState",
    "ZonePolicy",
    "approach_guide",
    "box_region",
    "dead_zone",
    "follow_proxy",
    "free_motion",
    "line_guide",
    "orientation_cone",
    "pack_command",
    "path_tangent_guide",
    "plane_wall",
    "point_attractor",
    "port_energy",
    "slab_region",
    "stiffness_potential",
    "stiffness_term",
    "towards_target",
]
