"""Guide commands as flat arrays: the layout that the compiled laws read, and the functions that pack a
:class:`GuideCommand` (with its regions and blend) into it.

People build and read guides as dataclasses; the 1 kHz path works on one float array per command, packed
when the command changes (a selector that moves a guide at every tick writes the moved fields into its
packed template instead). Every 6-vector is in Drake order ``[rotational; translational]`` and every 3x3
matrix row-major.

A packed *command* is the layout :data:`COMMAND` (``COMMAND_SIZE`` floats; its offsets are the
constants below); a packed *region* (Eq. 45-47, 52) the layout :data:`REGION`.

A packed *guide* (``GUIDE_SIZE``) is what one control step reads: ``[blend (1) | command | blend_from]``:
the virtual robot mixes ``command`` with weight ``blend`` and ``blend_from`` with ``1 - blend``; with
``blend = 1`` the second command is not read.
"""

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from vg_drake.guides.command import (
    AxisBounds,
    AxisGains,
    AxisSelection,
    DeadZoneRegion,
    GuideCommand,
    NullSpaceTask,
    PathSpeedLimit,
)
from vg_drake.jit import kernel
from vg_drake.layout import Layout

MAX_JOINTS = 7
MAX_REGIONS = 8  # a guide with more regions is refused when packed (ValueError naming the count)


REGION = Layout(
    "dead-zone region",
    [
        ("k_upper", 6, "stiffness beyond the upper bound [N m/rad; N/m]"),
        ("k_lower", 6, "stiffness beyond the lower bound [N m/rad; N/m]"),
        ("lower", 6, "the dead-zone's lower bounds [rad; m]"),
        ("upper", 6, "the dead-zone's upper bounds [rad; m]"),
        ("R_rotation", 9, "the region frame for orientations, row-major"),
        ("R_translation", 9, "the region frame for positions, row-major"),
        ("has_distance_gain", 1, "1: Eq. 52's bounds that grow with the distance"),
        ("distance_gain", 6, "their gains [rad/m; -]"),
        ("has_origin", 1, "1: the region's own reference point (Eq. 47's e_xi)"),
        ("origin", 3, "that point [m]"),
    ],
)
REGION_SIZE = REGION.size
COMMAND = Layout(
    "guide command",
    [
        ("R_WD", 9, "the desired orientation, row-major"),
        ("p_WD", 3, "the desired position [m]"),
        ("V_WD", 6, "the desired spatial velocity [rad/s; m/s]"),
        ("A_WD", 6, "the desired spatial acceleration [rad/s^2; m/s^2]"),
        ("R_o", 9, "the task frame for orientations R_o (Eq. 23), row-major"),
        ("R_p", 9, "the task frame for positions R_p (Eq. 23), row-major"),
        ("mass", 6, "M per task axis [kg m^2; kg]"),
        ("damping", 6, "D per task axis [N m s/rad; N s/m]"),
        ("damping_negative", 6, "Eq. 50's damping moving the other way"),
        ("has_damping_negative", 1, "1: damping_negative is used"),
        ("stiffness", 6, "K per task axis [N m/rad; N/m]"),
        ("selection", 6, "S: 1.0 selected"),
        ("virtual_force_scaling", 6, "A of Eq. 25 (D when not given)"),
        ("virtual_force_limit", 6, "F_n,max [N m; N]"),
        ("has_null_space", 1, "1: the secondary task of Eq. 54"),
        ("posture_gain", 1, "K1 [1/s]"),
        ("body_gain", 1, "K2"),
        ("q_opt", MAX_JOINTS, "the posture task's target [rad]"),
        ("has_force_limit", 1, "1: the admitted wrench is bounded per task axis"),
        ("force_limit", 6, "that bound [N m; N] (inf: none)"),
        ("has_path_speed_limit", 1, "1: the tool's path rate is held to Eq. 42"),
        ("path_J_s", 6, "the path Jacobian J_s there [rad/m; -]"),
        ("path_speeds", 3, "Eq. 42's linear [m/s], angular [rad/s] and joint [rad/s] speeds (inf: none)"),
        ("num_regions", 1, "how many regions follow"),
        ("regions", MAX_REGIONS * REGION_SIZE, "MAX_REGIONS regions (REGION)"),
    ],
)
COMMAND_SIZE = COMMAND.size
GUIDE_SIZE = 1 + 2 * COMMAND_SIZE

# Offsets as module constants: numba compiles them into the kernels.
REGION_K_UPPER = REGION.offset("k_upper")
REGION_K_LOWER = REGION.offset("k_lower")
REGION_LOWER = REGION.offset("lower")
REGION_UPPER = REGION.offset("upper")
REGION_R_ROTATION = REGION.offset("R_rotation")
REGION_R_TRANSLATION = REGION.offset("R_translation")
REGION_HAS_DISTANCE_GAIN = REGION.offset("has_distance_gain")
REGION_DISTANCE_GAIN = REGION.offset("distance_gain")
REGION_HAS_ORIGIN = REGION.offset("has_origin")
REGION_ORIGIN = REGION.offset("origin")

R_WD = COMMAND.offset("R_WD")
P_WD = COMMAND.offset("p_WD")
V_WD = COMMAND.offset("V_WD")
A_WD = COMMAND.offset("A_WD")
R_O = COMMAND.offset("R_o")
R_P = COMMAND.offset("R_p")
MASS = COMMAND.offset("mass")
DAMPING = COMMAND.offset("damping")
DAMPING_NEGATIVE = COMMAND.offset("damping_negative")
HAS_DAMPING_NEGATIVE = COMMAND.offset("has_damping_negative")
STIFFNESS = COMMAND.offset("stiffness")
SELECTION = COMMAND.offset("selection")
VIRTUAL_FORCE_SCALING = COMMAND.offset("virtual_force_scaling")
VIRTUAL_FORCE_LIMIT = COMMAND.offset("virtual_force_limit")
HAS_NULL_SPACE = COMMAND.offset("has_null_space")
POSTURE_GAIN = COMMAND.offset("posture_gain")
BODY_GAIN = COMMAND.offset("body_gain")
Q_OPT = COMMAND.offset("q_opt")
HAS_FORCE_LIMIT = COMMAND.offset("has_force_limit")
FORCE_LIMIT = COMMAND.offset("force_limit")
HAS_PATH_SPEED_LIMIT = COMMAND.offset("has_path_speed_limit")
PATH_J_S = COMMAND.offset("path_J_s")
PATH_SPEEDS = COMMAND.offset("path_speeds")
NUM_REGIONS = COMMAND.offset("num_regions")
REGIONS = COMMAND.offset("regions")


@kernel
def region_offset(index: int) -> int:
    """Where region ``index`` starts in a packed command."""
    return REGIONS + index * REGION_SIZE


def pack_region(region: DeadZoneRegion, out: np.ndarray | None = None) -> np.ndarray:
    """``region`` as a packed region (into ``out`` if given)."""
    out = np.zeros(REGION_SIZE) if out is None else out
    out[REGION_K_UPPER : REGION_K_UPPER + 6] = region.stiffness_upper.vector()
    out[REGION_K_LOWER : REGION_K_LOWER + 6] = region.stiffness_lower.vector()
    out[REGION_LOWER : REGION_LOWER + 6] = region.lower.vector()
    out[REGION_UPPER : REGION_UPPER + 6] = region.upper.vector()
    out[REGION_R_ROTATION : REGION_R_ROTATION + 9] = region.R_WR_rotation.matrix().ravel()
    out[REGION_R_TRANSLATION : REGION_R_TRANSLATION + 9] = region.R_WR_translation.matrix().ravel()
    has_gain = region.distance_gain is not None
    out[REGION_HAS_DISTANCE_GAIN] = float(has_gain)
    out[REGION_DISTANCE_GAIN : REGION_DISTANCE_GAIN + 6] = region.distance_gain.vector() if has_gain else 0.0
    has_origin = region.origin_W is not None
    out[REGION_HAS_ORIGIN] = float(has_origin)
    out[REGION_ORIGIN : REGION_ORIGIN + 3] = region.origin_W if has_origin else 0.0
    return out


def pack_command(command: GuideCommand, out: np.ndarray | None = None) -> np.ndarray:
    """``command`` (its own fields; not its blend) as a packed command (into ``out`` if given).

    Raises ValueError if it has more than ``MAX_REGIONS`` regions or a null-space task for more than
    ``MAX_JOINTS`` joints."""
    if len(command.regions) > MAX_REGIONS:
        raise ValueError(
            f"command.regions must hold at most {MAX_REGIONS} regions, got {len(command.regions)}"
        )
    out = np.zeros(COMMAND_SIZE) if out is None else out
    out[R_WD : R_WD + 9] = command.desired_rotation().ravel()
    out[P_WD : P_WD + 3] = command.desired_position()
    out[V_WD : V_WD + 6] = command.desired_velocity()
    out[A_WD : A_WD + 6] = command.desired_acceleration()
    out[R_O : R_O + 9] = command.R_WK_rotation.matrix().ravel()
    out[R_P : R_P + 9] = command.R_WK_translation.matrix().ravel()
    out[MASS : MASS + 6] = command.mass.vector()
    out[DAMPING : DAMPING + 6] = command.damping.vector()
    negative = command.damping_negative
    out[DAMPING_NEGATIVE : DAMPING_NEGATIVE + 6] = negative.vector() if negative is not None else 0.0
    out[HAS_DAMPING_NEGATIVE] = float(negative is not None)
    out[STIFFNESS : STIFFNESS + 6] = command.stiffness.vector()
    out[SELECTION : SELECTION + 6] = command.selection.mask()
    out[VIRTUAL_FORCE_SCALING : VIRTUAL_FORCE_SCALING + 6] = command.virtual_force_gains()
    out[VIRTUAL_FORCE_LIMIT : VIRTUAL_FORCE_LIMIT + 6] = command.virtual_force_limit.vector()
    task = command.null_space
    out[HAS_NULL_SPACE] = float(task is not None)
    out[Q_OPT : Q_OPT + MAX_JOINTS] = 0.0
    out[POSTURE_GAIN] = out[BODY_GAIN] = 0.0
    if task is not None:
        if len(task.q_opt) > MAX_JOINTS:
            raise ValueError(f"null_space.q_opt must have at most {MAX_JOINTS} joints, got {task.q_opt!r}")
        out[POSTURE_GAIN], out[BODY_GAIN] = task.posture_gain, task.body_gain
        out[Q_OPT : Q_OPT + len(task.q_opt)] = task.q_opt
    force_limit, path_limit = command.force_limit, command.path_speed_limit
    out[HAS_FORCE_LIMIT] = float(force_limit is not None)
    out[FORCE_LIMIT : FORCE_LIMIT + 6] = force_limit.vector() if force_limit is not None else np.inf
    out[HAS_PATH_SPEED_LIMIT] = float(path_limit is not None)
    out[PATH_J_S : PATH_J_S + 6] = path_limit.J_s if path_limit is not None else 0.0
    out[PATH_SPEEDS : PATH_SPEEDS + 3] = path_limit.speeds() if path_limit is not None else np.inf
    out[NUM_REGIONS] = len(command.regions)
    for index, region in enumerate(command.regions):
        start = region_offset(index)
        pack_region(region, out[start : start + REGION_SIZE])
    return out


def unpack_region(packed: np.ndarray) -> DeadZoneRegion:
    """The DeadZoneRegion of a packed region (:func:`pack_region`'s inverse)."""
    has_gain, has_origin = packed[REGION_HAS_DISTANCE_GAIN] > 0.5, packed[REGION_HAS_ORIGIN] > 0.5
    return DeadZoneRegion(
        stiffness_upper=_gains(packed, REGION_K_UPPER),
        stiffness_lower=_gains(packed, REGION_K_LOWER),
        lower=_bounds(packed, REGION_LOWER),
        upper=_bounds(packed, REGION_UPPER),
        R_WR_translation=_rotation(packed, REGION_R_TRANSLATION),
        R_WR_rotation=_rotation(packed, REGION_R_ROTATION),
        distance_gain=_gains(packed, REGION_DISTANCE_GAIN) if has_gain else None,
        origin_W=packed[REGION_ORIGIN : REGION_ORIGIN + 3].copy() if has_origin else None,
    )


def unpack_command(packed: np.ndarray, num_joints: int = MAX_JOINTS) -> GuideCommand:
    """The GuideCommand of a packed command (:func:`pack_command`'s inverse: ``pack_command(unpack_command(x))
    == x``), for an arm of ``num_joints`` joints (the null-space task's q_opt). The virtual-force scaling
    comes back explicit (D where the command had none: the same law)."""
    selection = packed[SELECTION : SELECTION + 6] > 0.5
    null_space = (
        NullSpaceTask(
            q_opt=packed[Q_OPT : Q_OPT + num_joints].copy(),
            posture_gain=float(packed[POSTURE_GAIN]),
            body_gain=float(packed[BODY_GAIN]),
        )
        if packed[HAS_NULL_SPACE] > 0.5
        else None
    )
    regions = tuple(
        unpack_region(packed[region_offset(k) : region_offset(k) + REGION_SIZE])
        for k in range(int(packed[NUM_REGIONS]))
    )
    return GuideCommand(
        X_WD=RigidTransform(_rotation(packed, R_WD), packed[P_WD : P_WD + 3].copy()),
        V_WD=SpatialVelocity(packed[V_WD : V_WD + 6].copy()),
        A_WD=SpatialAcceleration(packed[A_WD : A_WD + 6].copy()),
        R_WK_translation=_rotation(packed, R_P),
        R_WK_rotation=_rotation(packed, R_O),
        mass=_gains(packed, MASS),
        damping=_gains(packed, DAMPING),
        damping_negative=_gains(packed, DAMPING_NEGATIVE) if packed[HAS_DAMPING_NEGATIVE] > 0.5 else None,
        stiffness=_gains(packed, STIFFNESS),
        regions=regions,
        selection=AxisSelection(
            translational=tuple(bool(x) for x in selection[3:]),
            rotational=tuple(bool(x) for x in selection[:3]),
        ),
        virtual_force_scaling=_gains(packed, VIRTUAL_FORCE_SCALING),
        virtual_force_limit=_gains(packed, VIRTUAL_FORCE_LIMIT),
        null_space=null_space,
        force_limit=_bounds(packed, FORCE_LIMIT) if packed[HAS_FORCE_LIMIT] > 0.5 else None,
        path_speed_limit=_path_speed_limit(packed) if packed[HAS_PATH_SPEED_LIMIT] > 0.5 else None,
    )


def _path_speed_limit(packed: np.ndarray) -> PathSpeedLimit:
    linear, angular, joint = (float(x) for x in packed[PATH_SPEEDS : PATH_SPEEDS + 3])
    return PathSpeedLimit(packed[PATH_J_S : PATH_J_S + 6].copy(), linear, angular, joint)


def _gains(packed: np.ndarray, offset: int) -> AxisGains:
    """The AxisGains of a packed 6-vector ``[rotational; translational]`` at ``offset``."""
    return AxisGains(
        translational=packed[offset + 3 : offset + 6].copy(), rotational=packed[offset : offset + 3].copy()
    )


def _bounds(packed: np.ndarray, offset: int) -> AxisBounds:
    return AxisBounds(
        translational=packed[offset + 3 : offset + 6].copy(), rotational=packed[offset : offset + 3].copy()
    )


def _rotation(packed: np.ndarray, offset: int) -> RotationMatrix:
    return RotationMatrix(packed[offset : offset + 9].reshape(3, 3).copy())


def pack_guide(command: GuideCommand, out: np.ndarray | None = None) -> np.ndarray:
    """``command`` with its blend as a packed guide (into ``out`` if given)."""
    out = np.zeros(GUIDE_SIZE) if out is None else out
    blending = command.blend_from is not None and command.blend < 1.0
    out[0] = command.blend if blending else 1.0
    pack_command(command, out[1 : 1 + COMMAND_SIZE])
    if blending:
        pack_command(command.blend_from, out[1 + COMMAND_SIZE :])
    return out


class PackedGuide:
    """A packed guide on a ``guide_command`` port: what a selector that moves its guides at every tick
    outputs instead of a new :class:`GuideCommand` (``array``: ``GUIDE_SIZE`` floats, layout in the module
    doc; the producer writes it in place, the consumer reads it in the same step)."""

    __slots__ = ("array",)

    def __init__(self, array: np.ndarray | None = None):
        self.array = np.zeros(GUIDE_SIZE) if array is None else np.asarray(array, dtype=float)
        if self.array.shape != (GUIDE_SIZE,):
            raise ValueError(f"array must hold {GUIDE_SIZE} floats, got shape {self.array.shape!r}")


def guide_part(guide: np.ndarray, index: int) -> np.ndarray:
    """The packed command ``index`` (0: the command, 1: the one it blends from) of a packed guide (a view)."""
    start = 1 + index * COMMAND_SIZE
    return guide[start : start + COMMAND_SIZE]
