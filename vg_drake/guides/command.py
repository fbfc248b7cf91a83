"""The guide command: every parameter one control step of the unified framework needs (right of Eq. 48).

A virtual guide, from free motion to a forbidden region, is one choice of these values; a
:class:`GuideCommand` may change at every control step. Gains are given per task axis as named
translational and rotational triples (:class:`AxisGains`), never as bare 6-vectors, and act in the task
frame K whose rotation is ``R_WK_translation`` (the paper's R_p) and ``R_WK_rotation`` (R_o), Eq. 23.
Ready-made guides of the paper are in :mod:`vg_drake.guides.library`.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from vg_drake import paper
from vg_drake.robot.spatial import block_rotation


def _triple(name: str, value, *, allow_infinite: bool = False) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape == ():
        array = np.full(3, float(array))
    ok = ~np.isnan(array) if allow_infinite else np.isfinite(array)
    if array.shape != (3,) or not np.all(ok):
        kind = "numbers (not NaN)" if allow_infinite else "finite numbers"
        raise ValueError(f"{name} must be three {kind}, got {value!r}")
    return array


@dataclass(frozen=True)
class AxisGains:
    """A gain per task axis: ``translational`` along K's x, y, z and ``rotational`` about them.

    A scalar stands for the same value on all three axes. Units depend on the gain: mass [kg] / [kg m^2],
    damping [N s/m] / [N m s/rad], stiffness [N/m] / [N m/rad], force [N] / [N m].
    """

    translational: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "translational", _triple("translational", self.translational))
        object.__setattr__(self, "rotational", _triple("rotational", self.rotational))
        object.__setattr__(self, "_vector", np.concatenate([self.rotational, self.translational]))

    def vector(self) -> np.ndarray:
        """The six gains in Drake order, ``[rotational; translational]`` (do not modify)."""
        return self._vector

    def require(self, name: str, *, positive: bool) -> None:
        """Raises ValueError naming ``name`` unless every gain is > 0 (``positive``) or >= 0."""
        smallest = self._vector.min()
        if smallest <= 0 if positive else smallest < 0:
            sign = "positive" if positive else "non-negative"
            raise ValueError(f"{name} must be {sign} on every axis, got {self!r}")


@dataclass(frozen=True)
class AxisBounds:
    """A bound per axis, in the units of the pose error e_x [m] / [rad]; may be -inf or +inf."""

    translational: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        for name in ("translational", "rotational"):
            object.__setattr__(self, name, _triple(name, getattr(self, name), allow_infinite=True))
        object.__setattr__(self, "_vector", np.concatenate([self.rotational, self.translational]))

    def vector(self) -> np.ndarray:
        """The six bounds in Drake order (do not modify)."""
        return self._vector

    @classmethod
    def of_floats(cls, rotational: tuple[float, float, float], translational: tuple[float, float, float]):
        """Bounds from six Python floats known not to be NaN (e.g. computed at each control step from
        checked settings), without the constructor's conversion: about a tenth of its cost."""
        bounds = object.__new__(cls)
        vector = np.array((*rotational, *translational))
        object.__setattr__(bounds, "rotational", vector[:3])
        object.__setattr__(bounds, "translational", vector[3:])
        object.__setattr__(bounds, "_vector", vector)
        return bounds


UNBOUNDED_BELOW = AxisBounds(-np.inf, -np.inf)
UNBOUNDED_ABOVE = AxisBounds(np.inf, np.inf)


@dataclass(frozen=True)
class AxisSelection:
    """The selection S of task DOFs (Eq. 24, 51): True where the task frame axis belongs to the task."""

    translational: tuple[bool, bool, bool] = (True, True, True)
    rotational: tuple[bool, bool, bool] = (True, True, True)

    def __post_init__(self):
        for name in ("translational", "rotational"):
            value = getattr(self, name)
            flags = tuple(value) if np.ndim(value) == 1 else ()
            if len(flags) != 3 or not all(isinstance(flag, bool | np.bool_) for flag in flags):
                raise ValueError(f"selection.{name} must be three booleans, got {value!r}")
            object.__setattr__(self, name, tuple(bool(flag) for flag in flags))
        if not any(self.translational + self.rotational):
            raise ValueError(f"selection must select at least one task DOF, got {self!r}")
        mask = np.array(self.rotational + self.translational, dtype=bool)
        object.__setattr__(self, "_mask", mask)

    def mask(self) -> np.ndarray:
        """The six flags in Drake order (do not modify)."""
        return self._mask

    def selects_all(self) -> bool:
        return bool(self._mask.all())


ALL_AXES = AxisSelection()
POSITIONS_ONLY = AxisSelection(rotational=(False, False, False))


def _is_proper_rotation(matrix: np.ndarray) -> bool:
    """Orthonormal to 1e-9 with determinant +1 (checked on floats: commands are built at every step)."""
    if matrix.shape != (3, 3):
        return False
    rows = matrix.tolist()
    for i in range(3):
        for j in range(i, 3):
            a, b = rows[i], rows[j]
            dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
            # "not <=" also rejects NaN.
            if not abs(dot - (1.0 if i == j else 0.0)) <= 1e-9:
                return False
    (a, b, c), (d, e, f), (g, h, i) = rows
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0


def _copy(frozen):
    """A shallow copy of a frozen dataclass (what ``copy.copy`` makes, at a fifth of its cost)."""
    new = object.__new__(type(frozen))
    new.__dict__.update(frozen.__dict__)
    return new


def _set_given(target, **fields) -> list[str]:
    """Sets the fields given (not None) on ``target``, a copy of a frozen dataclass being moved; returns
    their names (the caller re-checks them)."""
    given = [name for name, value in fields.items() if value is not None]
    for name in given:
        object.__setattr__(target, name, fields[name])
    return given


def _rotation(name: str, value) -> RotationMatrix:
    R = value if isinstance(value, RotationMatrix) else None
    matrix = R.matrix() if R is not None else np.asarray(value, dtype=float)
    if not _is_proper_rotation(matrix):
        raise ValueError(f"{name} must be a proper rotation matrix, got {value!r}")
    return R if R is not None else RotationMatrix(matrix)


@dataclass(frozen=True)
class DeadZoneRegion:
    """One stiffness term with a dead-zone, in its own region frame R (Eq. 45-47, 52-53).

    The pose error e_x = [2 log(Q_d Q^-1); p_d - p] is expressed in R (``R_WR_translation``,
    ``R_WR_rotation``), passed through the dead-zone Z of Eq. 45 per axis, and mapped back to W. With
    ``origin_W`` the region's own error e_xi of Eq. 47 uses ``origin_W - p`` as translational part, so a
    region can be placed by geometry alone (a point on a wall) whatever the command's p_d:
    ``u = R_R Z(R_R^T e_x)``, with ``Z(e) = K+ (e - e_max)`` above ``upper`` (e_max), ``K- (e - e_min)`` below
    ``lower`` (e_min), and 0 in between. An infinite bound puts no wall on that side (Eq. 53's "inf").
    With ``distance_gain`` (kappa, Eq. 52) the bounds are ``-/+ kappa ||p_d - p||`` on every axis instead.
    Stiffness [N/m] / [N m/rad].
    """

    stiffness_upper: AxisGains
    stiffness_lower: AxisGains
    lower: AxisBounds = UNBOUNDED_BELOW
    upper: AxisBounds = UNBOUNDED_ABOVE
    R_WR_translation: RotationMatrix = field(default_factory=RotationMatrix)
    R_WR_rotation: RotationMatrix = field(default_factory=RotationMatrix)
    distance_gain: AxisGains | None = None
    origin_W: np.ndarray | None = None

    def __post_init__(self):
        if self.origin_W is not None:
            origin = np.asarray(self.origin_W, dtype=float)
            if origin.shape != (3,) or not np.all(np.isfinite(origin)):
                raise ValueError(f"origin_W must be three finite coordinates [m], got {self.origin_W!r}")
            object.__setattr__(self, "origin_W", origin)
        self.stiffness_upper.require("stiffness_upper", positive=False)
        self.stiffness_lower.require("stiffness_lower", positive=False)
        self._check_bounds()
        self._check_frames()
        if self.distance_gain is not None:
            self.distance_gain.require("distance_gain", positive=False)

    def _check_bounds(self) -> None:
        lower, upper = self.lower.vector(), self.upper.vector()
        if not ((lower <= upper) & (lower < np.inf) & (upper > -np.inf)).all():
            self._raise_bad_bounds(lower, upper)

    def _raise_bad_bounds(self, lower: np.ndarray, upper: np.ndarray) -> None:
        if np.any(lower > upper):
            raise ValueError(
                f"lower (e_min) must not exceed upper (e_max), got lower={self.lower!r}, upper={self.upper!r}"
            )
        if np.any(lower == np.inf) or np.any(upper == -np.inf):
            raise ValueError(
                f"lower must be < +inf and upper > -inf (an infinite bound means no wall on that side), "
                f"got lower={self.lower!r}, upper={self.upper!r}"
            )
        raise ValueError(f"lower and upper must not be NaN, got lower={self.lower!r}, upper={self.upper!r}")

    def _check_frames(self, names=("R_WR_translation", "R_WR_rotation")) -> None:
        for name in names:
            object.__setattr__(self, name, _rotation(name, getattr(self, name)))
        object.__setattr__(
            self, "_rotation6", block_rotation(self.R_WR_rotation.matrix(), self.R_WR_translation.matrix())
        )

    def moved(
        self,
        *,
        R_WR_translation: RotationMatrix | None = None,
        R_WR_rotation: RotationMatrix | None = None,
        lower: AxisBounds | None = None,
        upper: AxisBounds | None = None,
    ) -> "DeadZoneRegion":
        """This region with new frames and/or bounds where given (checked as the constructor does); the
        stiffness is shared. For a region that moves with the tool or the path at every step."""
        region = _copy(self)
        if _set_given(region, lower=lower, upper=upper):
            region._check_bounds()
        if frames := _set_given(region, R_WR_translation=R_WR_translation, R_WR_rotation=R_WR_rotation):
            region._check_frames(frames)
        return region

    def region_rotation(self) -> np.ndarray:
        """R_R of Eq. 47 (6x6, Drake order; do not modify)."""
        return self._rotation6


@dataclass(frozen=True)
class NullSpaceTask:
    """The secondary joint velocity of Eq. 54, ``qdot_n = K1 (q_opt - q_v) + K2 tau_body``.

    ``q_opt`` [rad], ``posture_gain`` K1 [1/s], ``body_gain`` K2 [rad/(N m s)]. ``tau_body`` are the joint
    torques that external forces on the links apply: the station's ``external_torque`` minus the share of
    the measured tool wrench, ``J^T F``. (The paper writes ``-K2 J^T F_body`` with the sign convention of the
    KUKA controller's reported force; here the arm yields to a push on its links.)
    """

    q_opt: np.ndarray
    posture_gain: float = 1.0
    body_gain: float = 0.0

    def __post_init__(self):
        q_opt = np.asarray(self.q_opt, dtype=float)
        if q_opt.ndim != 1 or not np.all(np.isfinite(q_opt)):
            raise ValueError(f"q_opt must be a vector of finite joint positions [rad], got {self.q_opt!r}")
        object.__setattr__(self, "q_opt", q_opt)
        for name in ("posture_gain", "body_gain"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be non-negative, got {value!r}")


# Paper values (Sec. 4): D = 20 N s/m, K = 2000 N/m, force-filter cut-off D/M = 400 1/s. The rotational
# values are ours (the paper gives none): stiff enough to hold the ring's orientation against a hand torque
# of 0.1 N m to within 2 mrad, with the same D/M ratio.
PAPER_DAMPING = AxisGains(translational=paper.DAMPING_N_S_PER_M, rotational=2.0)
PAPER_STIFFNESS = AxisGains(translational=paper.STIFFNESS_N_PER_M, rotational=50.0)
PAPER_MASS = AxisGains(
    translational=paper.DAMPING_N_S_PER_M / paper.FILTER_CUTOFF_PER_S,
    rotational=2.0 / paper.FILTER_CUTOFF_PER_S,
)
# Virtual-force limits F_n,max (Eq. 26), ours: a tenth of a typical hand push and twist.
DEFAULT_VIRTUAL_FORCE_LIMIT = AxisGains(translational=2.0, rotational=0.2)


@dataclass(frozen=True)
class PathSpeedLimit:
    """Eq. 42 held by the virtual robot itself: the tool's path rate ``s_dot = p' . v / |p'|^2`` along the
    path Jacobian ``J_s = [w_s; p']`` (Eq. 30, Drake order, at the guide's point of the path) kept within
    ``min(linear_speed_max / |p'|, angular_speed_max / |w_s|, min_i joint_speed_max / |(J^# J_s)_i|)``, the
    last with J^# at the virtual robot's own configuration. What exceeds the bound is taken off along the
    tangent p', so the motion across the path and the rotation are kept (a bound on the speed along the
    path, not on the hand's push).

    ``linear_speed_max`` [m/s], ``angular_speed_max`` [rad/s] and ``joint_speed_max`` [rad/s] are positive
    (inf: that term bounds nothing); ``J_s`` moves with the path point (a selector writes it at every tick).
    """

    J_s: np.ndarray
    linear_speed_max: float
    angular_speed_max: float = math.inf
    joint_speed_max: float = math.inf

    def __post_init__(self):
        J_s = np.asarray(self.J_s, dtype=float)
        if J_s.shape != (6,) or not np.all(np.isfinite(J_s)) or not np.any(J_s[3:] != 0):
            raise ValueError(
                "path_speed_limit.J_s must be six finite numbers [w_s; p'] with p' not zero, "
                f"got {self.J_s!r}"
            )
        object.__setattr__(self, "J_s", J_s)
        for name in ("linear_speed_max", "angular_speed_max", "joint_speed_max"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0):  # (NaN fails too)
                raise ValueError(f"path_speed_limit.{name} must be positive (inf: none), got {value!r}")

    def speeds(self) -> np.ndarray:
        """``[linear_speed_max, angular_speed_max, joint_speed_max]``."""
        return np.array([self.linear_speed_max, self.angular_speed_max, self.joint_speed_max], dtype=float)


# The motion moved() gives when none is given (never modified: commands copy the coefficients).
_ZERO_VELOCITY, _ZERO_ACCELERATION = SpatialVelocity.Zero(), SpatialAcceleration.Zero()


@dataclass(frozen=True)
class GuideCommand:
    """The unified guide parameters for one control step (paper Eq. 11, 15, 21-28, 45-54).

    Desired motion of the tool frame T: ``X_WD`` pose [m], ``V_WD`` spatial velocity [rad/s; m/s] and
    ``A_WD`` spatial acceleration [rad/s^2; m/s^2], all in W. Task frame K: ``R_WK_translation`` (R_p) and
    ``R_WK_rotation`` (R_o) map task-axis gains to W (Eq. 21-23).

    Admittance gains per task axis: ``mass`` (M, acceleration level and force filter), ``damping`` (D) and
    ``stiffness`` (K, a spring on ``R_t^T e_x`` without dead-zone). ``damping_negative``, if given, is the
    damping used on an axis while the tool moves in that axis' negative direction relative to ``V_WD``
    (Eq. 50: b1 on one side, b2 on the other); ``damping`` then acts in the positive direction.

    ``regions`` add dead-zone stiffness terms (Eq. 45-47, 52-53). ``selection`` is S (Eq. 24, 51): on the
    axes it leaves out, the secondary task of ``null_space`` acts through the virtual force
    ``F_n = A J (I - J_T^# J_T) qdot_n / alpha`` (Eq. 25-26, A = ``virtual_force_scaling`` in K, defaulting to
    D so that F_n reproduces the secondary motion; alpha keeps every component of F_n within
    ``virtual_force_limit``). ``null_space`` (Eq. 54) also drives the intrinsic self-motion (Eq. 16, 22).

    Two bounds that are not the paper's (None: the paper's law): ``force_limit`` bounds each task-axis
    component of the admitted external wrench ``R_t^T (F + F_n)`` to ``+-force_limit`` [N m; N] (inf: no
    bound on that axis): a guide that must hold against any push (the ring on its wire) then holds the tool
    within ``force_limit / K`` of its spring's rest whatever the reading says. ``path_speed_limit``
    (:class:`PathSpeedLimit`) holds the tool's own speed along a path to Eq. 42.

    ``blend_from`` and ``blend`` make zone switches smooth: the virtual robot mixes the task-space motion of
    this command (weight ``blend``) with that of ``blend_from`` (weight ``1 - blend``); a guide selector
    ramps ``blend`` from 0 to 1 after a switch.
    """

    X_WD: RigidTransform
    V_WD: SpatialVelocity = field(default_factory=SpatialVelocity.Zero)
    A_WD: SpatialAcceleration = field(default_factory=SpatialAcceleration.Zero)
    R_WK_translation: RotationMatrix = field(default_factory=RotationMatrix)
    R_WK_rotation: RotationMatrix = field(default_factory=RotationMatrix)
    mass: AxisGains = PAPER_MASS
    damping: AxisGains = PAPER_DAMPING
    damping_negative: AxisGains | None = None
    stiffness: AxisGains = PAPER_STIFFNESS
    regions: tuple[DeadZoneRegion, ...] = ()
    selection: AxisSelection = ALL_AXES
    virtual_force_scaling: AxisGains | None = None
    virtual_force_limit: AxisGains = DEFAULT_VIRTUAL_FORCE_LIMIT
    null_space: NullSpaceTask | None = None
    force_limit: AxisBounds | None = None
    path_speed_limit: PathSpeedLimit | None = None
    blend_from: "GuideCommand | None" = None
    blend: float = 1.0

    def __post_init__(self):
        self._check_motion()
        self._check_frames()
        self.mass.require("mass", positive=True)
        self.damping.require("damping", positive=False)
        if self.damping_negative is not None:
            self.damping_negative.require("damping_negative", positive=False)
        self.stiffness.require("stiffness", positive=False)
        self._check_regions()
        if not isinstance(self.selection, AxisSelection):
            raise ValueError(f"selection must be an AxisSelection, got {self.selection!r}")
        if self.virtual_force_scaling is not None:
            self.virtual_force_scaling.require("virtual_force_scaling", positive=False)
        self.virtual_force_limit.require("virtual_force_limit", positive=True)
        if self.null_space is not None and not isinstance(self.null_space, NullSpaceTask):
            raise ValueError(f"null_space must be a NullSpaceTask, got {self.null_space!r}")
        if self.force_limit is not None and not (
            isinstance(self.force_limit, AxisBounds) and np.all(self.force_limit.vector() > 0)
        ):
            raise ValueError(
                f"force_limit must be AxisBounds > 0 on every axis (inf: none), got {self.force_limit!r}"
            )
        if self.path_speed_limit is not None and not isinstance(self.path_speed_limit, PathSpeedLimit):
            raise ValueError(f"path_speed_limit must be a PathSpeedLimit, got {self.path_speed_limit!r}")
        if not (isinstance(self.blend, int | float) and 0.0 <= self.blend <= 1.0):
            raise ValueError(f"blend must be in [0, 1], got {self.blend!r}")
        if self.blend_from is not None:
            if not isinstance(self.blend_from, GuideCommand):
                raise ValueError(f"blend_from must be a GuideCommand, got {self.blend_from!r}")
            if self.blend_from.blend_from is not None:
                raise ValueError("blend_from must not blend itself (blend one command into the next only)")

    def _check_motion(self) -> None:
        if not isinstance(self.X_WD, RigidTransform) or not math.isfinite(self.X_WD.GetAsMatrix34().sum()):
            raise ValueError(f"X_WD must be a finite RigidTransform, got {self.X_WD!r}")
        for name in ("V_WD", "A_WD"):
            value = getattr(self, name)
            if not math.isfinite(value.get_coeffs().sum()):
                raise ValueError(f"{name} must be finite, got {value!r}")
        object.__setattr__(self, "_R_WD", self.X_WD.rotation().matrix())
        object.__setattr__(self, "_p_WD", self.X_WD.translation())
        object.__setattr__(self, "_V_WD", self.V_WD.get_coeffs().copy())
        object.__setattr__(self, "_A_WD", self.A_WD.get_coeffs().copy())

    def _check_frames(self, names=("R_WK_translation", "R_WK_rotation")) -> None:
        for name in names:
            object.__setattr__(self, name, _rotation(name, getattr(self, name)))
        object.__setattr__(
            self,
            "_task_rotation",
            block_rotation(self.R_WK_rotation.matrix(), self.R_WK_translation.matrix()),
        )

    def _check_regions(self) -> None:
        regions = tuple(self.regions)
        for region in regions:
            if not isinstance(region, DeadZoneRegion):
                raise ValueError(f"regions must hold DeadZoneRegion values, got {region!r}")
        object.__setattr__(self, "regions", regions)

    def moved(
        self,
        X_WD: RigidTransform,
        V_WD: SpatialVelocity | None = None,
        A_WD: SpatialAcceleration | None = None,
        *,
        R_WK_translation: RotationMatrix | None = None,
        R_WK_rotation: RotationMatrix | None = None,
        regions: tuple["DeadZoneRegion", ...] | None = None,
    ) -> "GuideCommand":
        """This command with a new desired motion (zero velocity and acceleration unless given) and, where
        given, a new task frame and regions; the gains, selection and secondary task are shared. The
        changed fields get the constructor's checks; the others were checked when this one was built.
        A guide that moves with the tool or the path is built once and moved at every step, which costs a
        fraction of a new construction."""
        command = _copy(self)
        object.__setattr__(command, "X_WD", X_WD)
        object.__setattr__(command, "V_WD", V_WD if V_WD is not None else _ZERO_VELOCITY)
        object.__setattr__(command, "A_WD", A_WD if A_WD is not None else _ZERO_ACCELERATION)
        command._check_motion()
        if frames := _set_given(command, R_WK_translation=R_WK_translation, R_WK_rotation=R_WK_rotation):
            command._check_frames(frames)
        if _set_given(command, regions=regions):
            command._check_regions()
        return command

    def task_rotation(self) -> np.ndarray:
        """R_t of Eq. 23 (6x6, Drake order): columns are the task axes expressed in W (do not modify)."""
        return self._task_rotation

    def desired_rotation(self) -> np.ndarray:
        """R_WD as a 3x3 matrix (do not modify)."""
        return self._R_WD

    def desired_position(self) -> np.ndarray:
        """p_WD [m] (do not modify)."""
        return self._p_WD

    def desired_velocity(self) -> np.ndarray:
        """V_WD as ``[w; v]`` (do not modify)."""
        return self._V_WD

    def desired_acceleration(self) -> np.ndarray:
        """A_WD as ``[alpha; a]`` (do not modify)."""
        return self._A_WD

    def blended(self) -> list[tuple["GuideCommand", float]]:
        """The commands to mix and their weights (one command, weight 1, when not blending)."""
        if self.blend_from is None or self.blend >= 1.0:
            return [(self, 1.0)]
        return [(self, self.blend), (self.blend_from, 1.0 - self.blend)]

    def smallest_damping(self) -> tuple[float, float]:
        """The smallest rotational and translational damping over ``damping`` and ``damping_negative``
        (the least the virtual robot dissipates per unit of speed squared); kept once computed (moved
        copies share the gains)."""
        smallest = self.__dict__.get("_smallest_damping")
        if smallest is None:
            gains = [self.damping] + ([self.damping_negative] if self.damping_negative is not None else [])
            smallest = (
                min(float(g.rotational.min()) for g in gains),
                min(float(g.translational.min()) for g in gains),
            )
            object.__setattr__(self, "_smallest_damping", smallest)
        return smallest

    def virtual_force_gains(self) -> np.ndarray:
        """A of Eq. 25 in Drake order (D when not given)."""
        return (self.virtual_force_scaling or self.damping).vector()
