"""Differential kinematics: the bounded generalized inverse and the joint-limit velocity bounds."""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dgesvd, dpotrf, dpotrs


class DampedInverse(NamedTuple):
    """A generalized inverse ``J^#`` of J, built by :func:`damped_inverse`; ``damped`` tells whether any
    direction was damped (J near a singularity)."""

    pinv: np.ndarray
    jacobian: np.ndarray
    damped: bool

    def null_space(self) -> np.ndarray:
        """``N = I - J^# J`` (n x n); by the SVD, ``I - V diag(sigma^2 / (sigma^2 + lambda^2)) V^T``."""
        return np.eye(self.jacobian.shape[1]) - self.pinv @ self.jacobian


def damped_inverse(
    J: np.ndarray, singular_value_threshold: float = 0.05, max_damping: float = 0.05
) -> DampedInverse:
    """Singular-value-filtered damped least squares inverse of ``J`` (m x n, m <= n).

    With ``J = U diag(sigma) V^T``: ``J^# = V diag(sigma_i / (sigma_i^2 + lambda_i^2)) U^T`` where
    ``lambda_i^2 = max_damping^2 (1 - (sigma_i / singular_value_threshold)^2)`` for ``sigma_i`` below the
    threshold and 0 above it (Maciejewski & Klein, 1988; Chiaverini, 1997). Away from singularities this is
    the exact Moore-Penrose inverse; near one, each damped direction's gain is bounded by
    ``1 / (2 max_damping)``, so ``|J^# x| <= |x| / (2 max_damping)`` whatever the configuration. Rows of
    zeros (deselected task directions) get sigma = 0 and drop out. Units: J maps rad/s to [rad/s; m/s],
    so the threshold and damping carry the units of J's entries (m for the translational rows).

    Computation: all sigma_i exceed the threshold t exactly when ``J J^T - t^2 I`` is positive definite,
    which a Cholesky factorization tells; then ``J^# = J^T (J J^T)^-1`` from a second one (the common case,
    half the cost of an SVD; with sigma_i >= t the normal equations lose at most a factor
    ``(sigma_max / t)^2`` of precision). Otherwise the SVD gives the damped form.
    """
    if not (singular_value_threshold > 0 and max_damping > 0):
        raise ValueError(
            f"singular_value_threshold and max_damping must be positive, got "
            f"{singular_value_threshold!r} and {max_damping!r}"
        )
    gram = J @ J.T
    _, shifted = dpotrf(gram - singular_value_threshold**2 * np.eye(len(gram)))
    if shifted == 0:  # every sigma_i > t: no damping
        factor, info = dpotrf(gram)
        if info == 0:
            solution, info = dpotrs(factor, J)
            if info == 0:
                return DampedInverse(solution.T, J, False)
    U, sigma, V_t, info = dgesvd(J, full_matrices=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"the SVD of J did not converge (LAPACK info {info})")
    ratio = np.minimum(sigma / singular_value_threshold, 1.0)
    damping_sq = max_damping**2 * (1.0 - ratio**2)
    gain = sigma / (sigma**2 + damping_sq)
    return DampedInverse((V_t.T * gain) @ U.T, J, bool(np.any(damping_sq > 0)))


@dataclass(frozen=True)
class JointLimits:
    """Joint position bounds [rad], speed bounds [rad/s] and the limit-approach gain [1/s].

    Near a position limit the speed towards it is capped at ``position_gain * distance`` (a velocity
    damper, Faverjon & Tournassoud 1987): the joint slows exponentially with time constant
    ``1 / position_gain`` and never crosses the limit; a discrete controller of period h needs
    ``position_gain * h <= 1`` for that, which the controllers check.
    """

    lower: np.ndarray
    upper: np.ndarray
    speed: np.ndarray
    position_gain: float = 10.0

    def __post_init__(self):
        for name in ("lower", "upper", "speed"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.ndim != 1 or not np.all(np.isfinite(value)):
                raise ValueError(f"JointLimits.{name} must be a finite vector, got {value!r}")
            object.__setattr__(self, name, value)
        if not (self.lower.shape == self.upper.shape == self.speed.shape):
            raise ValueError(
                f"JointLimits sizes differ: lower {self.lower.shape}, upper {self.upper.shape}, "
                f"speed {self.speed.shape}"
            )
        if np.any(self.lower >= self.upper):
            raise ValueError(f"JointLimits.lower must be below upper, got {self.lower!r} and {self.upper!r}")
        if np.any(self.speed <= 0):
            raise ValueError(f"JointLimits.speed must be positive, got {self.speed!r}")
        if not (np.isfinite(self.position_gain) and self.position_gain > 0):
            raise ValueError(f"JointLimits.position_gain must be positive, got {self.position_gain!r}")
        # Precomputed for the 1 kHz path.
        object.__setattr__(self, "_k_lower", self.position_gain * self.lower)
        object.__setattr__(self, "_k_upper", self.position_gain * self.upper)
        object.__setattr__(self, "_inverse_speed", 1.0 / self.speed)

    def velocity_bounds(
        self, q: np.ndarray, speed: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The admissible joint velocity interval at q: speed limits and the position-limit damper.

        ``speed`` replaces the speed limits for this call (for bounds that change with the state, as the
        path-velocity bound does). For q within the limits (which the damper keeps it),
        ``-speed <= lo <= 0 <= hi <= speed``.
        """
        speed = self.speed if speed is None else speed
        kq = self.position_gain * q
        return np.maximum(self._k_lower - kq, -speed), np.minimum(self._k_upper - kq, speed)

    def limit_velocity(self, q: np.ndarray, qdot: np.ndarray, speed: np.ndarray | None = None) -> np.ndarray:
        """The commanded joint velocity made admissible.

        First the whole vector is scaled by ``1 / max(1, max_i |qdot_i| / speed_i)``, which keeps the
        direction (and so the task-space path) and meets every speed limit; then each joint is clipped to
        its position-limit damper bound, which only acts on joints near a limit. ``speed`` replaces the
        speed limits for this call.
        """
        inverse_speed = self._inverse_speed if speed is None else 1.0 / speed
        scale = np.abs(qdot * inverse_speed).max()
        if scale > 1.0:
            qdot = qdot / scale
        lo, hi = self.velocity_bounds(q, speed)
        return np.minimum(np.maximum(qdot, lo), hi)
