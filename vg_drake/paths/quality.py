"""How well an RbfPath reproduces a known curve: the analytic reference curves of the fit-quality table
and the deviation measure (used by the tests and by ``benchmarks/path_fit_quality.py``)."""

from collections.abc import Callable

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from scipy.spatial import cKDTree

from vg_drake.paths.rbf_path import RbfPath, tangent_frame_quaternions
from vg_drake.robot.spatial import rotation_matrix_log

Curve = Callable[[np.ndarray], np.ndarray]

# Curves of u in [0, 1], planar ones in the W x-y plane (normal W z); orientation: the tangent frame.
REFERENCE_CURVES: dict[str, Curve] = {
    # 0.9 turns of a 0.2 m circle: the tangent frame turns by 324 deg.
    "circle": lambda u: np.c_[0.2 * np.cos(1.8 * np.pi * u), 0.2 * np.sin(1.8 * np.pi * u), 0 * u],
    # 1.8 turns of a 0.1 m helix rising 0.09 m per turn.
    "helix": lambda u: np.c_[
        0.1 * np.cos(3.6 * np.pi * u), 0.1 * np.sin(3.6 * np.pi * u), 0.05 * 1.8 * np.pi * u
    ],
    # A planar wiggle whose curvature grows along it (1 to 3 cycles per unit of u).
    "wiggle": lambda u: np.c_[0.5 * u, 0.03 * np.sin(2 * np.pi * (u + u**2)), 0 * u],
}
REFERENCE_NORMAL = np.array([0.0, 0.0, 1.0])


def reference_samples(curve: Curve, count: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """``count`` evenly spaced samples of the curve (in u) and their tangent-frame quaternions."""
    points = curve(np.linspace(0.0, 1.0, count))
    return points, tangent_frame_quaternions(points, REFERENCE_NORMAL)


def fit_deviation(path: RbfPath, curve: Curve, trim: float = 0.0) -> tuple[float, float]:
    """The largest position error [m] (distance from 2000 points of the path to a 2e5-point sampling of the
    curve) and orientation error [rad] (angle to the curve's tangent frame at the nearest point, at 200 of
    them), leaving out ``trim`` of the path's length at each end."""
    truth = curve(np.linspace(0.0, 1.0, 200001))
    s = np.linspace(trim * path.length, (1.0 - trim) * path.length, 2000)
    distances, nearest = cKDTree(truth).query(path.positions(s))
    frames = tangent_frame_quaternions(truth[::20], REFERENCE_NORMAL)
    worst_angle = 0.0
    for k in range(0, len(s), 10):
        R_true = RotationMatrix(Quaternion(frames[min(nearest[k] // 20, len(frames) - 1)])).matrix()
        R_fit = path.point(s[k]).X_WP.rotation().matrix()
        worst_angle = max(worst_angle, float(np.linalg.norm(rotation_matrix_log(R_fit @ R_true.T))))
    return float(distances.max()), worst_angle
