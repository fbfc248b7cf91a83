"""Paths in SE(3) encoded with normalized radial basis functions (paper Eq. 29-36).

``f(s) = Phi(s) w`` (Eq. 35) with ``Phi_i = Psi_i / sum_j Psi_j`` (Eq. 34) and
``Psi_i = exp(-(s - c_i)^2 / (2 h_i))`` (Eq. 33); the weights are the least-squares solution of Eq. 36.

- Kernels: ``num_kernels`` centres spread evenly on [0, s_max] as in the paper, plus two more at the same
  spacing beyond each end. Without them the normalized basis flattens near the ends (|dp/ds| fell 12 %
  short of 1 there on a circle); with them the fit is as good at the ends as inside. Widths are
  ``h = (width_factor * spacing)^2``.
- Positions are three RBF components. Orientations are the four components of the unit quaternion,
  fitted after making the samples' signs continuous and normalized on evaluation: every evaluation is a
  unit quaternion, and unlike a logarithm taken relative to one fixed reference (singular once the path
  turns more than pi away from it, as a curly wire's tangent frame does) it has no singular orientation.
- The parameter is the arc length s [m]. A first fit uses the normalized chord length of the samples
  (one or several demonstrations, each mapped to [0, 1]). Its arc length is integrated on a dense grid
  (trapezoids on 200 points per kernel). The first fit, resampled at known arc lengths, is then fitted
  again with s as parameter, so ``|dp/ds| = 1`` up to the refit error, which :meth:`RbfPath.speed_error`
  reports.
- J_s (Eq. 30) is ``[w_s; p']`` in Drake order (rotational first): the angular rate per unit s,
  ``w_s = 2 vec(q' q*)``, and the tangent p'. ``dJ_s/ds`` is its analytic derivative, so that
  ``V = J_s s_dot`` and ``A = J_s s_ddot + dJ_s/ds s_dot^2`` (Eq. 30-31).
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.robot.spatial import norm

_ARC_SAMPLES_PER_KERNEL = 200
_REFIT_SAMPLES_PER_KERNEL = 20
# Kernels added beyond each end (see the module doc).
END_KERNELS = 2


@dataclass(frozen=True)
class PathPoint:
    """The path at one s: pose X_WP, J_s = [w_s; p'] and dJ_s/ds (Drake order, per metre of s)."""

    s: float
    X_WP: RigidTransform
    J_s: np.ndarray
    dJ_s: np.ndarray


@dataclass(frozen=True)
class Projection:
    """The closest path point to a query: its s, the distance [m] and whether the global search ran."""

    s: float
    distance_m: float
    global_search: bool


def _kernels(length: float, num_kernels: int, width_factor: float) -> tuple[np.ndarray, np.ndarray]:
    """num_kernels centres evenly on [0, length], END_KERNELS more at the same spacing beyond each end."""
    spacing = length / (num_kernels - 1)
    margin = END_KERNELS * spacing
    centers = np.linspace(-margin, length + margin, num_kernels + 2 * END_KERNELS)
    return centers, np.full(len(centers), (width_factor * spacing) ** 2)


def _basis(s: np.ndarray, centers: np.ndarray, widths: np.ndarray, derivatives: int = 0):
    """Phi (k x m) and, on request, its first and second derivatives in s (Eq. 33-34)."""
    d = s[:, None] - centers[None, :]
    # Shift the exponents by their row maximum: the normalization cancels it and nothing underflows.
    exponent = -(d**2) / (2.0 * widths)
    psi = np.exp(exponent - exponent.max(axis=1, keepdims=True))
    total = psi.sum(axis=1, keepdims=True)
    phi = psi / total
    if derivatives == 0:
        return (phi,)
    dpsi = -d / widths * psi
    dtotal = dpsi.sum(axis=1, keepdims=True)
    dphi = (dpsi - phi * dtotal) / total
    if derivatives == 1:
        return phi, dphi
    ddpsi = (d**2 / widths**2 - 1.0 / widths) * psi
    ddtotal = ddpsi.sum(axis=1, keepdims=True)
    ddphi = (ddpsi - 2.0 * dphi * dtotal - phi * ddtotal) / total
    return phi, dphi, ddphi


def _fit(parameter: np.ndarray, values: np.ndarray, centers, widths) -> np.ndarray:
    """Eq. 36 by a least-squares solve (better conditioned than forming (Phi^T Phi)^-1)."""
    (phi,) = _basis(parameter, centers, widths)
    weights, *_ = np.linalg.lstsq(phi, values, rcond=None)
    return weights


def _continuous_quaternions(quaternions: np.ndarray, name: str) -> np.ndarray:
    q = np.asarray(quaternions, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or not np.all(np.isfinite(q)):
        raise ValueError(f"{name} must be rows of four finite numbers [w, x, y, z], got shape {q.shape}")
    norms = np.linalg.norm(q, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        worst = int(np.argmax(np.abs(norms - 1.0)))
        raise ValueError(f"{name} must be unit quaternions, row {worst} has norm {norms[worst]!r}")
    q = q.copy()
    for k in range(1, len(q)):
        if q[k] @ q[k - 1] < 0.0:
            q[k] = -q[k]
    return q


def tangent_frame_quaternions(positions: np.ndarray, normal_W: np.ndarray) -> np.ndarray:
    """Unit quaternions [w, x, y, z] of frames whose x axis is the sampled tangent and whose z axis is
    ``normal_W`` made orthogonal to it (a planar wire's plane normal): the ring frame of Buzz-Wire."""
    p = np.asarray(positions, dtype=float)
    tangents = np.gradient(p, axis=0, edge_order=2)
    normal = np.asarray(normal_W, dtype=float)
    rows = []
    for t in tangents:
        x = t / np.linalg.norm(t)
        z = normal - (normal @ x) * x
        norm = np.linalg.norm(z)
        if norm < 1e-9:
            raise ValueError(f"normal_W {normal_W!r} is parallel to the path tangent {x!r}")
        z /= norm
        R = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
        q = R.ToQuaternion()
        rows.append([q.w(), q.x(), q.y(), q.z()])
    return np.array(rows)


@dataclass(frozen=True)
class RbfPath:
    """A path ``{p, Q} = f(s)``, s in [0, length] metres of arc (Eq. 29-36). Build it with :meth:`fit` or
    :meth:`from_csv`; evaluate with :meth:`point`, project with :meth:`project`."""

    centers: np.ndarray
    widths: np.ndarray
    position_weights: np.ndarray
    quaternion_weights: np.ndarray
    length: float

    @staticmethod
    def fit(
        positions,
        quaternions=None,
        *,
        parameter=None,
        num_kernels: int = 40,
        width_factor: float = 1.0,
    ) -> "RbfPath":
        """Fits a path to one demonstration (an r x 3 array of positions [m] and optional r x 4 unit
        quaternions [w, x, y, z]) or to several (lists of such arrays; each is parametrized by its own
        normalized chord length, so they need not have the same number of samples).

        ``parameter`` optionally gives each sample's path parameter (one strictly increasing array per
        demonstration, e.g. time stamps) for the first fit instead of the chord length.
        Without quaternions the orientation is constant (identity). ``num_kernels`` is m of Eq. 32 (two
        more kernels sit beyond each end) and ``h = (width_factor * spacing)^2``.
        """
        demos = _per_demonstration("positions", positions, None)
        quaternion_demos = _per_demonstration("quaternions", quaternions, len(demos))
        parameter_demos = _per_demonstration("parameter", parameter, len(demos))
        if not (isinstance(num_kernels, int) and num_kernels >= 3):
            raise ValueError(f"num_kernels must be an integer >= 3, got {num_kernels!r}")
        if not (np.isfinite(width_factor) and width_factor > 0):
            raise ValueError(
                f"width_factor must be positive (zero widths have no kernels), got {width_factor!r}"
            )
        taus, points, rotations = [], [], []
        for index, (p, q, u) in enumerate(zip(demos, quaternion_demos, parameter_demos, strict=True)):
            p = np.asarray(p, dtype=float)
            if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p)):
                raise ValueError(
                    f"positions[{index}] must be rows of three finite numbers, got shape {p.shape}"
                )
            if len(p) < num_kernels + 2 * END_KERNELS:
                kernels = num_kernels + 2 * END_KERNELS
                raise ValueError(
                    f"positions[{index}] has {len(p)} samples, fewer than the {kernels} kernels of "
                    f"num_kernels={num_kernels}: Eq. 36 would be under-determined"
                )
            if u is None:
                u = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
                if np.any(np.diff(u) <= 0):
                    raise ValueError(f"positions[{index}] repeats a sample: the chord length must increase")
            else:
                u = np.asarray(u, dtype=float)
                if u.shape != (len(p),) or not np.all(np.isfinite(u)):
                    raise ValueError(
                        f"parameter[{index}] must be {len(p)} finite values, got shape {u.shape}"
                    )
                steps = np.diff(u)
                if np.any(steps <= 0):
                    k = int(np.argmax(steps <= 0))
                    raise ValueError(
                        f"parameter[{index}] must increase strictly; it goes from {float(u[k])!r} to "
                        f"{float(u[k + 1])!r} at sample {k}"
                    )
            taus.append((u - u[0]) / (u[-1] - u[0]))
            points.append(p)
            if q is None:
                rotations.append(np.tile([1.0, 0.0, 0.0, 0.0], (len(p), 1)))
            else:
                q = _continuous_quaternions(q, f"quaternions[{index}]")
                if len(q) != len(p):
                    raise ValueError(f"quaternions[{index}] has {len(q)} rows for {len(p)} positions")
                if rotations and q[0] @ rotations[0][0] < 0:
                    q = -q
                rotations.append(q)
        tau = np.concatenate(taus)
        centers_tau, widths_tau = _kernels(1.0, num_kernels, width_factor)
        w_p = _fit(tau, np.concatenate(points), centers_tau, widths_tau)
        w_q = _fit(tau, np.concatenate(rotations), centers_tau, widths_tau)
        # Arc length of the first fit, then the refit in s.
        dense = np.linspace(0.0, 1.0, _ARC_SAMPLES_PER_KERNEL * num_kernels)
        _, dphi = _basis(dense, centers_tau, widths_tau, derivatives=1)
        speed = np.linalg.norm(dphi @ w_p, axis=1)
        arc = np.r_[0.0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(dense))]
        length = float(arc[-1])
        s_samples = np.linspace(0.0, length, _REFIT_SAMPLES_PER_KERNEL * num_kernels)
        tau_samples = np.interp(s_samples, arc, dense)
        (phi_tau,) = _basis(tau_samples, centers_tau, widths_tau)
        centers, widths = _kernels(length, num_kernels, width_factor)
        return RbfPath(
            centers=centers,
            widths=widths,
            position_weights=_fit(s_samples, phi_tau @ w_p, centers, widths),
            quaternion_weights=_fit(s_samples, phi_tau @ w_q, centers, widths),
            length=length,
        )

    @staticmethod
    def from_csv(file, *, num_kernels: int = 40, width_factor: float = 1.0, plane_normal_W=None) -> "RbfPath":
        """Reads ``x, y, z`` [m] and optionally ``qw, qx, qy, qz`` columns (a header line names them).

        Without quaternion columns and with ``plane_normal_W``, the orientation is the tangent frame of
        :func:`tangent_frame_quaternions`; without either, it is constant.
        """
        with Path(file).open(newline="") as stream:
            rows = list(csv.DictReader(stream))
        if not rows:
            raise ValueError(f"{file}: no samples")
        columns = set(rows[0])
        missing = {"x", "y", "z"} - columns
        if missing:
            raise ValueError(f"{file}: missing column(s) {sorted(missing)}; found {sorted(columns)}")
        try:
            positions = np.array([[float(row[k]) for k in "xyz"] for row in rows])
            quaternions = (
                np.array([[float(row[k]) for k in ("qw", "qx", "qy", "qz")] for row in rows])
                if {"qw", "qx", "qy", "qz"} <= columns
                else None
            )
        except (TypeError, ValueError) as error:
            raise ValueError(f"{file}: a value is not a number ({error})") from error
        if quaternions is None and plane_normal_W is not None:
            quaternions = tangent_frame_quaternions(positions, plane_normal_W)
        return RbfPath.fit(positions, quaternions, num_kernels=num_kernels, width_factor=width_factor)

    # -- evaluation -------------------------------------------------------------------------------------

    def _check(self, s: float) -> float:
        s = float(s)
        if not (-1e-9 <= s <= self.length + 1e-9):
            raise ValueError(f"s must lie on the path, in [0, {self.length!r}] m, got {s!r}")
        return min(max(s, 0.0), self.length)

    def positions(self, s: np.ndarray) -> np.ndarray:
        """p(s) for an array of s (k x 3)."""
        (phi,) = _basis(np.asarray(s, dtype=float), self.centers, self.widths)
        return phi @ self.position_weights

    def __post_init__(self):
        # Evaluation at one s works on the stacked weights [position | quaternion] (m x 7), and the last
        # point asked for is kept: a control tick asks several systems for the same s.
        object.__setattr__(self, "_weights", np.hstack([self.position_weights, self.quaternion_weights]))
        object.__setattr__(self, "_inverse_widths", 1.0 / self.widths)
        object.__setattr__(self, "_last_point", None)

    def _derivatives_at(self, s: float) -> np.ndarray:
        """Rows f(s), f'(s), f''(s) of f = Phi w for the stacked weights (3 x 7): Eq. 33-35 and their
        derivatives, with the normalization applied to the weighted sums (fewer array operations than
        forming Phi, dPhi and ddPhi as :func:`_basis` does for many s)."""
        a = self._inverse_widths
        d = s - self.centers
        exponent = -0.5 * a * d * d
        psi = np.exp(exponent - exponent.max())
        ad = a * d
        raw = np.array([psi, -ad * psi, (ad * ad - a) * psi])
        sums = raw.sum(axis=1)
        weighted = raw @ self._weights
        total, dtotal, ddtotal = sums
        f = weighted[0] / total
        df = (weighted[1] - f * dtotal) / total
        ddf = (weighted[2] - 2.0 * df * dtotal - f * ddtotal) / total
        return np.array([f, df, ddf])

    def point(self, s: float) -> PathPoint:
        """Pose, J_s and dJ_s/ds at s (Eq. 29-31)."""
        s = self._check(s)
        last = self._last_point
        if last is not None and last.s == s:
            return last
        f = self._derivatives_at(s)
        p, dp, ddp = f[:, :3]
        q, w_s, dw_s = _normalized_quaternion_rates(*f[:, 3:].tolist())
        X_WP = RigidTransform(Quaternion(*q), p)  # (four floats: a list argument converts ten times slower)
        point = PathPoint(s=s, X_WP=X_WP, J_s=np.concatenate([w_s, dp]), dJ_s=np.concatenate([dw_s, ddp]))
        object.__setattr__(self, "_last_point", point)
        return point

    def position_and_tangent(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """p(s) and the unit tangent p'(s) / |p'(s)|: what a point on the wire needs without its frame (about
        a third of :meth:`point`'s cost)."""
        f = self._derivatives_at(self._check(s))
        dp = f[1, :3]
        return f[0, :3], dp / norm(dp)

    def speed_error(self, samples: int = 2000) -> float:
        """max over s of | |dp/ds| - 1 |: how far the refit is from an exact arc-length parametrization."""
        s = np.linspace(0.0, self.length, samples)
        _, dphi = _basis(s, self.centers, self.widths, derivatives=1)
        return float(np.max(np.abs(np.linalg.norm(dphi @ self.position_weights, axis=1) - 1.0)))

    # -- closest point --------------------------------------------------------------------------------

    def project(
        self,
        p_W: np.ndarray,
        s_guess: float | None = None,
        *,
        lost_distance_m: float = 0.02,
        max_step_m: float | None = None,
        grid_m: float = 0.002,
    ) -> Projection:
        """The s minimizing ``|p(s) - p_W|``.

        With ``s_guess`` (the previous projection of a moving point) a Newton search on
        ``g(s) = (p(s) - p_W) . p'(s) = 0`` starts there with steps of at most ``max_step_m`` (default: a
        kernel spacing), so it stays on the branch it tracks where a curly path comes back near itself. If
        it ends farther than ``lost_distance_m`` from p_W, or without ``s_guess``, a global search on a
        ``grid_m`` grid picks the nearest sample, which Newton then refines.
        """
        p_W = np.asarray(p_W, dtype=float)
        if p_W.shape != (3,) or not np.all(np.isfinite(p_W)):
            raise ValueError(f"p_W must be three finite coordinates [m], got {p_W!r}")
        step = max_step_m if max_step_m is not None else self.centers[1] - self.centers[0]
        if s_guess is not None:
            s = self._newton(p_W, self._check(s_guess), step)
            distance = norm(self._derivatives_at(s)[0, :3] - p_W)
            if distance <= lost_distance_m:
                return Projection(s, distance, False)
        grid = np.linspace(0.0, self.length, max(2, math.ceil(self.length / grid_m) + 1))
        distances = np.linalg.norm(self.positions(grid) - p_W, axis=1)
        s = self._newton(p_W, float(grid[int(np.argmin(distances))]), grid[1] - grid[0])
        return Projection(s, norm(self._derivatives_at(s)[0, :3] - p_W), True)

    def _newton(self, p_W: np.ndarray, s: float, max_step: float, iterations: int = 30) -> float:
        for _ in range(iterations):
            p, dp, ddp = self._derivatives_at(s)[:, :3]
            r = p - p_W
            gradient = r @ dp
            curvature = dp @ dp + r @ ddp
            # Where the distance is locally concave, Newton would climb: step downhill instead.
            delta = -gradient / curvature if curvature > 1e-9 else -math.copysign(max_step, gradient)
            delta = max(-max_step, min(max_step, delta))
            s_next = min(max(s + delta, 0.0), self.length)
            if abs(s_next - s) < 1e-12:
                return s_next
            s = s_next
        return s


def _per_demonstration(name: str, value, count: int | None) -> list:
    """``value`` as one entry per demonstration: a list or tuple as given, one array as a list of one, None
    as ``count`` Nones; ``count`` (when given) is the number of demonstrations it must match."""
    if value is None:
        return [None] * count
    entries = list(value) if isinstance(value, list | tuple) else [value]
    if count is not None and len(entries) != count:
        raise ValueError(
            f"{name} must give one array per demonstration: {count} expected, got {len(entries)}"
        )
    return entries


def _normalized_quaternion_rates(g, dg, ddg) -> tuple[list, list, list]:
    """For the fitted quaternion components g(s) and their derivatives (sequences [w, x, y, z]): the unit
    quaternion q = g / |g|, the angular rate per unit s w_s = 2 vec(q' q*) and its derivative
    dw_s = 2 vec(q'' q* + q' q'*), in plain floats (a control tick calls this; NumPy's per-call cost on
    4-vectors is most of the time)."""
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2] + g[3] * g[3]
    n = math.sqrt(gg)
    gdg = g[0] * dg[0] + g[1] * dg[1] + g[2] * dg[2] + g[3] * dg[3]
    dgdg = dg[0] * dg[0] + dg[1] * dg[1] + dg[2] * dg[2] + dg[3] * dg[3]
    gddg = g[0] * ddg[0] + g[1] * ddg[1] + g[2] * ddg[2] + g[3] * ddg[3]
    n3 = n * gg
    c1, c2 = gdg / n3, (dgdg + gddg) / n3 - 3.0 * gdg * gdg / (n3 * gg)
    q = [gi / n for gi in g]
    dq = [dgi / n - gi * c1 for gi, dgi in zip(g, dg, strict=True)]
    ddq = [ddgi / n - 2.0 * dgi * c1 - gi * c2 for gi, dgi, ddgi in zip(g, dg, ddg, strict=True)]
    w_s = [2.0 * v for v in _vector_part_times_conjugate(dq, q)]
    first, second = _vector_part_times_conjugate(ddq, q), _vector_part_times_conjugate(dq, dq)
    dw_s = [2.0 * (a + b) for a, b in zip(first, second, strict=True)]
    return q, w_s, dw_s


def _vector_part_times_conjugate(a, b) -> list:
    """The vector part of the quaternion product a b* ([w, x, y, z] sequences, plain floats)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    # a b* = (aw, av) (bw, -bv): vector part -aw bv + bw av - av x bv.
    return [
        -aw * bx + bw * ax - (ay * bz - az * by),
        -aw * by + bw * ay - (az * bx - ax * bz),
        -aw * bz + bw * az - (ax * by - ay * bx),
    ]
