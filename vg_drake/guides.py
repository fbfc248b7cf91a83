"""The guide command: every parameter one control step of the unified framework needs (right of Eq. 48).

A virtual guide, from free motion to a forbidden region, is one choice of these values; a
:class:`GuideCommand` may change at every control step. Gains are given per task axis as named
translational and rotational triples (:class:`AxisGains`), never as bare 6-vectors, and act in the task
frame K whose rotation is ``R_WK_translation`` (the paper's R_p) and ``R_WK_rotation`` (R_o), Eq. 23.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from vg_drake.spatial import block_rotation


def _triple(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape == ():
        array = np.full(3, float(array))
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be three finite numbers, got {value!r}")
    return array


@dataclass(frozen=True)
class AxisGains:
    """A gain per task axis: ``translational`` along K's x, y, z and ``rotational`` about them.

    A scalar stands for the same value on all three axes. Units depend on the gain: mass [kg] / [kg m^2],
    damping [N s/m] / [N m s/rad], stiffness [N/m] / [N m/rad].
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
        values = self.vector()
        bad = values <= 0 if positive else values < 0
        if np.any(bad):
            sign = "positive" if positive else "non-negative"
            raise ValueError(f"{name} must be {sign} on every axis, got {self!r}")


# Paper values (Sec. 4): D = 20 N s/m, K = 2000 N/m, force-filter cut-off D/M = 400 1/s. The rotational
# values are ours (the paper gives none): stiff enough to hold the ring's orientation against a hand torque
# of 0.1 N m to within 2 mrad, with the same D/M ratio.
PAPER_DAMPING = AxisGains(translational=20.0, rotational=2.0)
PAPER_STIFFNESS = AxisGains(translational=2000.0, rotational=50.0)
PAPER_MASS = AxisGains(translational=20.0 / 400.0, rotational=2.0 / 400.0)


def _rotation(name: str, value) -> RotationMatrix:
    R = value if isinstance(value, RotationMatrix) else None
    matrix = R.matrix() if R is not None else np.asarray(value, dtype=float)
    if (
        matrix.shape != (3, 3)
        or not np.all(np.isfinite(matrix))
        or not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9)
        or np.linalg.det(matrix) < 0
    ):
        raise ValueError(f"{name} must be a proper rotation matrix, got {value!r}")
    return R if R is not None else RotationMatrix(matrix)


@dataclass(frozen=True)
class GuideCommand:
    """The unified guide parameters for one control step (paper Eq. 11, 15, 21-23, 48).

    Desired motion of the tool frame T: ``X_WD`` pose [m], ``V_WD`` spatial velocity [rad/s; m/s] and
    ``A_WD`` spatial acceleration [rad/s^2; m/s^2], all in W. Task frame K: ``R_WK_translation`` (R_p) and
    ``R_WK_rotation`` (R_o) map task-axis gains to W (Eq. 21-23). Admittance gains per task axis: ``mass``
    (M, used by the acceleration level and the force filter), ``damping`` (D) and ``stiffness`` (K).
    """

    X_WD: RigidTransform
    V_WD: SpatialVelocity = field(default_factory=SpatialVelocity.Zero)
    A_WD: SpatialAcceleration = field(default_factory=SpatialAcceleration.Zero)
    R_WK_translation: RotationMatrix = field(default_factory=RotationMatrix)
    R_WK_rotation: RotationMatrix = field(default_factory=RotationMatrix)
    mass: AxisGains = PAPER_MASS
    damping: AxisGains = PAPER_DAMPING
    stiffness: AxisGains = PAPER_STIFFNESS

    def __post_init__(self):
        if not isinstance(self.X_WD, RigidTransform) or not np.all(np.isfinite(self.X_WD.GetAsMatrix34())):
            raise ValueError(f"X_WD must be a finite RigidTransform, got {self.X_WD!r}")
        for name in ("V_WD", "A_WD"):
            value = getattr(self, name)
            if not np.all(np.isfinite(value.get_coeffs())):
                raise ValueError(f"{name} must be finite, got {value!r}")
        for name in ("R_WK_translation", "R_WK_rotation"):
            object.__setattr__(self, name, _rotation(name, getattr(self, name)))
        self.mass.require("mass", positive=True)
        self.damping.require("damping", positive=False)
        self.stiffness.require("stiffness", positive=False)
        object.__setattr__(
            self,
            "_task_rotation",
            block_rotation(self.R_WK_rotation.matrix(), self.R_WK_translation.matrix()),
        )
        object.__setattr__(self, "_R_WD", self.X_WD.rotation().matrix())
        object.__setattr__(self, "_p_WD", self.X_WD.translation())
        object.__setattr__(self, "_V_WD", self.V_WD.get_coeffs().copy())
        object.__setattr__(self, "_A_WD", self.A_WD.get_coeffs().copy())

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

    def task_rotation(self) -> np.ndarray:
        """R_t of Eq. 23 (6x6, Drake order): columns are the task axes expressed in W (do not modify)."""
        return self._task_rotation
