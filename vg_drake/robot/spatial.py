"""SE(3) helpers shared by the controllers, in Drake's spatial-vector order.

Every 6-vector here is ``[rotational; translational]``: ``[w; v]`` for velocities, ``[tau; f]`` for wrenches.
The paper writes translation first; its Eq. 9 error ``[p_d - p; 2 log(Q_d * Q^-1)]`` is returned here as
``[2 log(Q_d * Q^-1); p_d - p]``.
"""

import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.jit import kernel


def rotation_error(R_WD: RotationMatrix, R_WB: RotationMatrix) -> np.ndarray:
    """The orientation error ``2 log(Q_d * Q^-1)`` of Eq. 9, expressed in W [rad].

    Taken the short way (the quaternion of ``R_WD R_WB^T`` with non-negative scalar part), so the norm is
    the rotation angle in [0, pi] and the vector is the axis that turns B onto D.
    """
    return rotation_matrix_log(R_WD.matrix() @ R_WB.matrix().T)


@kernel
def rotation_matrix_log(R: np.ndarray) -> np.ndarray:
    """The rotation vector (angle * axis, angle in [0, pi]) of a 3x3 rotation matrix.

    Through the unit quaternion (Shepperd's method, which picks the best-conditioned of four formulas), so it
    is accurate at every angle, including near 0 and pi.
    """
    r00, r01, r02 = R[0, 0], R[0, 1], R[0, 2]
    r10, r11, r12 = R[1, 0], R[1, 1], R[1, 2]
    r20, r21, r22 = R[2, 0], R[2, 1], R[2, 2]
    trace = r00 + r11 + r22
    if trace >= max(r00, r11, r22):
        w = 0.5 * math.sqrt(max(1.0 + trace, 0.0))
        k = 0.25 / w
        x, y, z = (r21 - r12) * k, (r02 - r20) * k, (r10 - r01) * k
    elif r00 >= r11 and r00 >= r22:
        x = 0.5 * math.sqrt(max(1.0 + r00 - r11 - r22, 0.0))
        k = 0.25 / x
        w, y, z = (r21 - r12) * k, (r01 + r10) * k, (r02 + r20) * k
    elif r11 >= r22:
        y = 0.5 * math.sqrt(max(1.0 - r00 + r11 - r22, 0.0))
        k = 0.25 / y
        w, x, z = (r02 - r20) * k, (r01 + r10) * k, (r12 + r21) * k
    else:
        z = 0.5 * math.sqrt(max(1.0 - r00 - r11 + r22, 0.0))
        k = 0.25 / z
        w, x, y = (r10 - r01) * k, (r02 + r20) * k, (r12 + r21) * k
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    # 2 log(Q) = 2 atan2(s, w) / s * xyz, which tends to 2 xyz / w for a small rotation.
    scale = 2.0 * math.atan2(s, w) / s if s > 1e-12 else 2.0 / w
    return np.array((scale * x, scale * y, scale * z))


def pose_error(X_WD: RigidTransform, X_WB: RigidTransform) -> np.ndarray:
    """The pose error e_x of Eq. 9 in Drake order, ``[2 log(Q_d Q^-1); p_d - p]``, expressed in W."""
    return pose_error_from_parts(
        X_WD.rotation().matrix(), X_WD.translation(), X_WB.rotation().matrix(), X_WB.translation()
    )


@kernel
def pose_error_from_parts(
    R_WD: np.ndarray, p_WD: np.ndarray, R_WB: np.ndarray, p_WB: np.ndarray
) -> np.ndarray:
    """:func:`pose_error` from 3x3 rotation matrices and positions (the form the 1 kHz law keeps)."""
    R = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R[i, j] = R_WD[i, 0] * R_WB[j, 0] + R_WD[i, 1] * R_WB[j, 1] + R_WD[i, 2] * R_WB[j, 2]
    e_x = np.empty(6)
    w = rotation_matrix_log(R)
    for i in range(3):
        e_x[i] = w[i]
        e_x[3 + i] = p_WD[i] - p_WB[i]
    return e_x


def block_rotation(R_rotational: np.ndarray, R_translational: np.ndarray) -> np.ndarray:
    """The 6x6 block-diagonal R_t of Eq. 23 in Drake order, ``diag(R_o, R_p)``."""
    R = np.zeros((6, 6))
    R[:3, :3] = R_rotational
    R[3:, 3:] = R_translational
    return R


def norm(v: np.ndarray) -> float:
    """The Euclidean norm of a float vector: ``np.linalg.norm``'s value (the same ``sqrt(v . v)``) without
    its dispatch, for the per-tick paths."""
    return math.sqrt(v.dot(v))


@kernel
def all_finite(values: np.ndarray) -> bool:
    """Whether every entry of a vector is finite (a kernel: ``np.isfinite(x).all()`` costs ten calls' time
    at 1 kHz)."""
    for value in values:
        if not math.isfinite(value):
            return False
    return True


@kernel
def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` for 3-vectors (written out: ``np.cross`` costs ten times as much on single vectors)."""
    return np.array((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]))


@kernel
def shift_wrench(F_Bp: np.ndarray, p_BpBq: np.ndarray) -> np.ndarray:
    """Moves the point of application of a wrench ``[tau; f]`` from Bp to Bq (same expressed-in frame):
    ``tau_Bq = tau_Bp - p_BpBq x f``."""
    shifted = F_Bp.copy()
    moment = cross3(p_BpBq, F_Bp[3:])
    for i in range(3):  # (a loop, not a slice: vg_drake.jit.copy_into)
        shifted[i] -= moment[i]
    return shifted


@kernel
def sensor_wrench_in_world(
    F_S_S: np.ndarray, R_WT: np.ndarray, R_TS: np.ndarray, p_ST: np.ndarray
) -> np.ndarray:
    """F_T_W from a sensor reading F_S_S: the wrench shifted from S to the tool origin T
    (:func:`shift_wrench`, in S), then both halves re-expressed in W with ``R_WS = R_WT R_TS``."""
    F_T_S = shift_wrench(F_S_S, p_ST)
    tau = F_T_S[:3]
    F_T_W = np.empty(6)
    for i in range(3):
        R_i = np.empty(3)
        for j in range(3):
            R_i[j] = R_WT[i, 0] * R_TS[0, j] + R_WT[i, 1] * R_TS[1, j] + R_WT[i, 2] * R_TS[2, j]
        F_T_W[i] = R_i[0] * tau[0] + R_i[1] * tau[1] + R_i[2] * tau[2]
        F_T_W[3 + i] = R_i[0] * F_S_S[3] + R_i[1] * F_S_S[4] + R_i[2] * F_S_S[5]
    return F_T_W


def rotation_with_axis_along(direction: np.ndarray, axis: int) -> RotationMatrix:
    """A rotation R_WF whose ``axis`` (0 = x, 1 = y, 2 = z) points along ``direction`` (any length > 0).

    The other two axes complete a right-handed frame, as Drake's ``RotationMatrix.MakeFromOneVector`` picks
    them.
    """
    direction = np.asarray(direction, dtype=float)
    length = norm(direction) if direction.shape == (3,) else math.nan
    if not math.isfinite(length) or length < 1e-12:
        raise ValueError(f"direction must be a finite non-zero 3-vector, got {direction!r}")
    return RotationMatrix.MakeFromOneVector(direction / length, axis)
