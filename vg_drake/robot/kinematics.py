"""Differential kinematics: the bounded generalized inverse and the joint-limit velocity bounds."""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vg_drake.jit import kernel


class DampedInverse(NamedTuple):
    """A generalized inverse ``J^#`` of J, built by :func:`damped_inverse`; ``damped`` tells whether any
    direction was damped (J near a singularity)."""

    pinv: np.ndarray
    jacobian: np.ndarray
    damped: bool

    def null_space(self) -> np.ndarray:
        """``N = I - J^# J`` (n x n); by the SVD, ``I - V diag(sigma^2 / (sigma^2 + lambda^2)) V^T``."""
        N = np.empty((self.jacobian.shape[1],) * 2)
        null_space_projector(self.pinv, self.jacobian, N)
        return N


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

    The law is the kernel :func:`damped_inverse_into`; this checks the arguments and returns its result.
    """
    if not (singular_value_threshold > 0 and max_damping > 0):
        raise ValueError(
            f"singular_value_threshold and max_damping must be positive, got "
            f"{singular_value_threshold!r} and {max_damping!r}"
        )
    J = np.ascontiguousarray(J, dtype=float)
    pinv = np.empty((J.shape[1], J.shape[0]))
    status = damped_inverse_into(J, singular_value_threshold, max_damping, pinv)
    if status < 0:
        raise np.linalg.LinAlgError("the SVD of J did not converge")
    return DampedInverse(pinv, J, bool(status))


@kernel
def _cholesky(A, L) -> bool:
    """The lower Cholesky factor of the symmetric m x m A into L; False if A is not positive definite."""
    m = A.shape[0]
    for j in range(m):
        total = A[j, j]
        for k in range(j):
            total -= L[j, k] * L[j, k]
        if not total > 0.0:  # also False for NaN
            return False
        L[j, j] = np.sqrt(total)
        for i in range(j + 1, m):
            total = A[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / L[j, j]
        for i in range(j):
            L[i, j] = 0.0
    return True


@kernel
def damped_inverse_into(J, singular_value_threshold, max_damping, pinv) -> int:
    """The damped inverse of :func:`damped_inverse` into ``pinv`` (n x m); returns 1 if any direction was
    damped, 0 if none, -1 if J is not finite (pinv is then NaN).

    All sigma_i exceed the threshold t exactly when ``J J^T - t^2 I`` is positive definite, which a
    Cholesky factorization tells; then ``J^# = J^T (J J^T)^-1`` from a second one (the common case, half
    the cost of an SVD; with sigma_i >= t the normal equations lose at most a factor
    ``(sigma_max / t)^2`` of precision). Otherwise the SVD gives the damped form.
    """
    m, n = J.shape
    gram = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            total = 0.0
            for k in range(n):
                total += J[i, k] * J[j, k]
            gram[i, j] = total
    L = np.empty((m, m))
    shifted = gram.copy()
    for i in range(m):
        shifted[i, i] -= singular_value_threshold * singular_value_threshold
    if _cholesky(shifted, L) and _cholesky(gram, L):
        # pinv^T = (L L^T)^-1 J, column by column of J: forward then back substitution.
        y = np.empty(m)
        for c in range(n):
            for i in range(m):
                total = J[i, c]
                for k in range(i):
                    total -= L[i, k] * y[k]
                y[i] = total / L[i, i]
            for i in range(m - 1, -1, -1):
                total = y[i]
                for k in range(i + 1, m):
                    total -= L[k, i] * pinv[c, k]
                pinv[c, i] = total / L[i, i]
        return 0
    for i in range(m):
        for k in range(n):
            if not np.isfinite(J[i, k]):
                pinv[:, :] = np.nan
                return -1
    U, sigma, V_t = np.linalg.svd(J, full_matrices=False)
    damped = 0
    for i in range(len(sigma)):
        ratio = min(sigma[i] / singular_value_threshold, 1.0)
        damping_sq = max_damping * max_damping * (1.0 - ratio * ratio)
        if damping_sq > 0.0:
            damped = 1
        gain = sigma[i] / (sigma[i] * sigma[i] + damping_sq)
        for c in range(n):
            V_t[i, c] *= gain
    for c in range(n):
        for r in range(m):
            total = 0.0
            for i in range(len(sigma)):
                total += V_t[i, c] * U[r, i]
            pinv[c, r] = total
    return damped


@kernel
def mat_vec(A, x, transpose):
    """``A x``, or ``A^T x`` with ``transpose``, written out (BLAS costs more than it saves on the 6 x 7 and
    smaller matrices of the 1 kHz laws)."""
    rows = A.shape[1] if transpose else A.shape[0]
    cols = A.shape[0] if transpose else A.shape[1]
    out = np.empty(rows)
    for i in range(rows):
        total = 0.0
        for k in range(cols):
            total += (A[k, i] if transpose else A[i, k]) * x[k]
        out[i] = total
    return out


@kernel
def mat_t_mat(A, B):
    """``A^T B``, written out."""
    out = np.empty((A.shape[1], B.shape[1]))
    for i in range(A.shape[1]):
        for j in range(B.shape[1]):
            total = 0.0
            for k in range(A.shape[0]):
                total += A[k, i] * B[k, j]
            out[i, j] = total
    return out


@kernel
def null_space_projector(pinv, J, N) -> None:
    """``N = I - J^# J`` (n x n) into N."""
    n, m = pinv.shape
    for i in range(n):
        for j in range(n):
            total = 1.0 if i == j else 0.0
            for k in range(m):
                total -= pinv[i, k] * J[k, j]
            N[i, j] = total


@kernel
def limit_velocity_into(q, qdot, lower, upper, speed, position_gain, out) -> None:
    """The admissible joint velocity of :meth:`JointLimits.limit_velocity` into ``out``: ``qdot`` scaled by
    ``1 / max(1, max_i |qdot_i| / speed_i)``, then clipped to ``[max(k (lower - q), -speed),
    min(k (upper - q), speed)]`` per joint (k = ``position_gain`` [1/s])."""
    scale = 0.0
    for i in range(len(q)):
        scale = max(scale, abs(qdot[i] / speed[i]))
    divisor = scale if scale > 1.0 else 1.0
    lo, hi = np.empty(len(q)), np.empty(len(q))
    velocity_bounds_into(q, lower, upper, speed, position_gain, lo, hi)
    for i in range(len(q)):
        out[i] = min(max(qdot[i] / divisor, lo[i]), hi[i])


@kernel
def velocity_bounds_into(q, lower, upper, speed, position_gain, lo, hi) -> None:
    """The admissible joint velocity interval of :meth:`JointLimits.velocity_bounds` into ``lo``, ``hi``."""
    for i in range(len(q)):
        lo[i] = max(position_gain * lower[i] - position_gain * q[i], -speed[i])
        hi[i] = min(position_gain * upper[i] - position_gain * q[i], speed[i])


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

    def velocity_bounds(
        self, q: np.ndarray, speed: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The admissible joint velocity interval at q: speed limits and the position-limit damper.

        ``speed`` replaces the speed limits for this call (for bounds that change with the state, as the
        path-velocity bound does). For q within the limits (which the damper keeps it),
        ``-speed <= lo <= 0 <= hi <= speed``.
        """
        speed = self.speed if speed is None else np.asarray(speed, dtype=float)
        lo, hi = np.empty(len(q)), np.empty(len(q))
        velocity_bounds_into(
            np.asarray(q, dtype=float), self.lower, self.upper, speed, self.position_gain, lo, hi
        )
        return lo, hi

    def limit_velocity(self, q: np.ndarray, qdot: np.ndarray, speed: np.ndarray | None = None) -> np.ndarray:
        """The commanded joint velocity made admissible.

        First the whole vector is scaled by ``1 / max(1, max_i |qdot_i| / speed_i)``, which keeps the
        direction (and so the task-space path) and meets every speed limit; then each joint is clipped to
        its position-limit damper bound, which only acts on joints near a limit. ``speed`` replaces the
        speed limits for this call.
        """
        speed = self.speed if speed is None else np.asarray(speed, dtype=float)
        out = np.empty(len(q))
        limit_velocity_into(
            np.asarray(q, dtype=float),
            np.asarray(qdot, dtype=float),
            self.lower,
            self.upper,
            speed,
            self.position_gain,
            out,
        )
        return out
