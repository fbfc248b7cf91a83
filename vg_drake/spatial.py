"""SE(3) helpers shared by the controllers, in Drake's spatial-vector order.

Every 6-vector here is ``[rotational; translational]``: ``[w; v]`` for velocities, ``[tau; f]`` for wrenches.
The paper writes translation first; its Eq. 9 error ``[p_d - p; 2 log(Q_d * Q^-1)]`` is returned here as
``[2 log(Q_d * Q^-1); p_d - p]``.
"""

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix


def rotation_error(R_WD: RotationMatrix, R_WB: RotationMatrix) -> np.ndarray:
    """The orientation error ``2 log(Q_d * Q^-1)`` of Eq. 9, expressed in W [rad].

    Taken the short way (the quaternion of ``R_WD R_WB^T`` with non-negative scalar part), so the norm is
    the rotation angle in [0, pi] and the vector is the axis that turns B onto D.
    """
    q = R_WD.multiply(R_WB.inverse()).ToQuaternion()
    w, xyz = q.w(), np.array([q.x(), q.y(), q.z()])
    if w < 0.0:
        w, xyz = -w, -xyz
    s = np.linalg.norm(xyz)
    if s < 1e-12:
        # log(Q) -> xyz / w for a small rotation; 2 log(Q) then is 2 xyz / w.
        return 2.0 * xyz / w
    return 2.0 * np.arctan2(s, w) * xyz / s


def pose_error(X_WD: RigidTransform, X_WB: RigidTransform) -> np.ndarray:
    """The pose error e_x of Eq. 9 in Drake order, ``[2 log(Q_d Q^-1); p_d - p]``, expressed in W."""
    return np.concatenate(
        [rotation_error(X_WD.rotation(), X_WB.rotation()), X_WD.translation() - X_WB.translation()]
    )


def block_rotation(R_rotational: np.ndarray, R_translational: np.ndarray) -> np.ndarray:
    """The 6x6 block-diagonal R_t of Eq. 23 in Drake order, ``diag(R_o, R_p)``."""
    R = np.zeros((6, 6))
    R[:3, :3] = R_rotational
    R[3:, 3:] = R_translational
    return R


def shift_wrench(F_Bp: np.ndarray, p_BpBq: np.ndarray) -> np.ndarray:
    """Moves the point of application of a wrench ``[tau; f]`` from Bp to Bq (same expressed-in frame):
    ``tau_Bq = tau_Bp - p_BpBq x f``."""
    return np.concatenate([F_Bp[:3] - np.cross(p_BpBq, F_Bp[3:]), F_Bp[3:]])


def quaternion_wxyz(R: RotationMatrix) -> np.ndarray:
    """``[w, x, y, z]`` of a rotation, with ``w >= 0``."""
    q: Quaternion = R.ToQuaternion()
    wxyz = np.array([q.w(), q.x(), q.y(), q.z()])
    return wxyz if wxyz[0] >= 0 else -wxyz
