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
from scipy.interpolate import CubicSpline

from vg_drake.jit import copy_into, kernel, read_only
from vg_drake.layout import Layout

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


def _periodic_kernels(length: float, num_kernels: int, width_factor: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed path's kernels: num_kernels centres evenly on [0, length) and their images one period
    before and after (3 num_kernels in all, the images' weights tied to the centres'), so that the
    normalized sum is periodic on [0, length) where a closed path is evaluated."""
    spacing = length / num_kernels
    base = np.arange(num_kernels) * spacing
    centers = np.concatenate([base - length, base, base + length])
    return centers, np.full(len(centers), (width_factor * spacing) ** 2)


def _tiled(weights: np.ndarray, sign: float) -> np.ndarray:
    """A closed path's weights for its kernels with images (:func:`_periodic_kernels`): the images carry
    ``sign`` times the centres' weights (-1: an antiperiodic quaternion, ``q(s + L) = -q(s)``)."""
    return np.concatenate([sign * weights, weights, sign * weights])


def _fit_periodic(parameter: np.ndarray, values: np.ndarray, centers, widths, sign: float) -> np.ndarray:
    """Eq. 36 for a closed path: the weights of the centres, with the images' tied to them (``sign``)."""
    (phi,) = _basis(parameter, centers, widths)
    m = len(centers) // 3
    folded = sign * phi[:, :m] + phi[:, m : 2 * m] + sign * phi[:, 2 * m :]
    weights, *_ = np.linalg.lstsq(folded, values, rcond=None)
    return weights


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
    scale = float(np.linalg.norm(tangents, axis=1).max(initial=0.0))
    rows = []
    for sample, t in enumerate(tangents):
        if not np.linalg.norm(t) > 1e-6 * scale:
            raise ValueError(
                f"the path turns back on itself at sample {sample} (point {p[sample]!r}): its tangent "
                "vanishes there, so no frame can follow it"
            )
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
    :meth:`from_csv`; evaluate with :meth:`point`, project with :meth:`project`.

    A ``closed`` path (a lap: ``fit(..., closed=True)``) is periodic: it is evaluated at any s, as at
    ``s mod length``, so a proxy running on it keeps an unwrapped s that counts the laps (``s // length``)
    and has no ends to brake at."""

    centers: np.ndarray
    widths: np.ndarray
    position_weights: np.ndarray
    quaternion_weights: np.ndarray
    length: float
    closed: bool = False

    @staticmethod
    def fit(
        positions,
        quaternions=None,
        *,
        parameter=None,
        num_kernels: int = 40,
        width_factor: float = 1.0,
        closed: bool = False,
    ) -> "RbfPath":
        """Fits a path to one demonstration (an r x 3 array of positions [m] and optional r x 4 unit
        quaternions [w, x, y, z]) or to several (lists of such arrays; each is parametrized by its own
        normalized chord length, so they need not have the same number of samples).

        ``parameter`` optionally gives each sample's path parameter (one strictly increasing array per
        demonstration, e.g. time stamps) for the first fit instead of the chord length.
        Without quaternions the orientation is constant (identity). ``num_kernels`` is m of Eq. 32 (two
        more kernels sit beyond each end) and ``h = (width_factor * spacing)^2``.

        ``closed``: the demonstration is a loop (one demonstration, its last sample followed by its first;
        a last sample equal to the first is dropped): the path is periodic, its length the loop's, with
        num_kernels kernels around it and no ends (see the class doc). Its orientation may turn once around
        the loop's normal (a planar loop's tangent frame does): then the quaternion is fitted antiperiodic.
        """
        if closed:
            return _fit_closed(positions, quaternions, num_kernels, width_factor)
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
            taus.append(_normalized_parameter(index, p, u, num_kernels))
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
        dense, arc = _arc_table(centers_tau, widths_tau, w_p, num_kernels)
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
    def through_waypoints(
        waypoints, normal_W, *, samples: int = 200, num_kernels: int = 20, width_factor: float = 1.0
    ) -> "RbfPath":
        """A smooth path through ``waypoints`` (three or more [x, y, z] rows [m]): a cubic spline in their
        chord length, sampled ``samples`` times and fitted (:meth:`fit`), its orientation the tangent frame
        whose z axis is ``normal_W`` made orthogonal to the tangent (:func:`tangent_frame_quaternions`)."""
        points = np.asarray(waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 3 or not np.all(np.isfinite(points)):
            raise ValueError(f"waypoints must be three or more rows of [x, y, z], got {waypoints!r}")
        chord = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
        if np.any(np.diff(chord) <= 0):
            raise ValueError(f"waypoints must not repeat a point, got {waypoints!r}")
        positions = CubicSpline(chord, points, bc_type="natural")(np.linspace(0.0, chord[-1], samples))
        quaternions = tangent_frame_quaternions(positions, normal_W)
        return RbfPath.fit(positions, quaternions, num_kernels=num_kernels, width_factor=width_factor)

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
        if self.closed and math.isfinite(s):
            return s % self.length
        if not (-1e-9 <= s <= self.length + 1e-9):
            raise ValueError(f"s must lie on the path, in [0, {self.length!r}] m, got {s!r}")
        return min(max(s, 0.0), self.length)

    def positions(self, s: np.ndarray) -> np.ndarray:
        """p(s) for an array of s (k x 3)."""
        s = np.asarray(s, dtype=float)
        (phi,) = _basis(s % self.length if self.closed else s, self.centers, self.widths)
        return phi @ self.position_weights

    def __post_init__(self):
        # Evaluation at one s works on the stacked weights [position | quaternion] (m x 7), and the last
        # point asked for is kept: a control tick asks several systems for the same s.
        object.__setattr__(
            self,
            "_weights",
            np.ascontiguousarray(np.hstack([self.position_weights, self.quaternion_weights])),
        )
        object.__setattr__(self, "_inverse_widths", 1.0 / self.widths)
        object.__setattr__(self, "_last_point", None)
        object.__setattr__(self, "_search_grids", {})  # grid_m -> (s samples, p(s)): see _search_grid

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What the compiled evaluation takes: the centres, the inverse widths and the stacked weights
        ``[position | quaternion]`` (m x 7)."""
        return self.centers, self._inverse_widths, self._weights

    def _derivatives_at(self, s: float) -> np.ndarray:
        """Rows f(s), f'(s), f''(s) of f = Phi w for the stacked weights (3 x 7): :func:`rbf_derivatives`."""
        return rbf_derivatives(self.centers, self._inverse_widths, self._weights, s)

    def packed_point(self, s: float, out: np.ndarray) -> np.ndarray:
        """The packed point at s (layout ``POINT``) into ``out``: for the 1 kHz path."""
        path_point_into(self.centers, self._inverse_widths, self._weights, self._check(s), out)
        return out

    def point(self, s: float) -> PathPoint:
        """Pose, J_s and dJ_s/ds at s (Eq. 29-31)."""
        s = self._check(s)
        last = self._last_point
        if last is not None and last.s == s:
            return last
        packed = np.empty(POINT_SIZE)
        path_point_into(self.centers, self._inverse_widths, self._weights, s, packed)
        point = unpack_point(s, packed)
        object.__setattr__(self, "_last_point", point)
        return point

    def position_and_tangent(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """p(s) and the unit tangent p'(s) / |p'(s)| (:func:`position_and_tangent_into`): what a point on
        the wire needs without its frame."""
        point, tangent = np.empty(3), np.empty(3)
        position_and_tangent_into(
            self.centers, self._inverse_widths, self._weights, self._check(s), point, tangent
        )
        return point, tangent

    def curvature(self, s: float) -> float:
        """The curvature of the path's position at s, ``|p' x p''| / |p'|^3`` [1/m]."""
        f = self._derivatives_at(self._check(s))
        d1, d2 = f[1, :3], f[2, :3]
        return float(np.linalg.norm(np.cross(d1, d2)) / np.linalg.norm(d1) ** 3)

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
        p_W = read_only(np.asarray(p_W, dtype=float))  # (one specialization of the kernel: vg_drake.jit)
        if p_W.shape != (3,) or not all(math.isfinite(x) for x in p_W):
            raise ValueError(f"p_W must be three finite coordinates [m], got {p_W!r}")
        step = max_step_m if max_step_m is not None else self.centers[1] - self.centers[0]
        guess = -1.0 if s_guess is None else self._check(s_guess)  # (-1: none)
        grid, positions = self._search_grid(grid_m)
        s, distance, searched = project_point(
            self.centers,
            self._inverse_widths,
            self._weights,
            p_W,
            guess,
            step,
            lost_distance_m,
            grid,
            positions,
            self.length,
            self.closed,
        )
        return Projection(s, distance, searched)

    def _search_grid(self, grid_m: float) -> tuple[np.ndarray, np.ndarray]:
        """The global search's samples: s on a ``grid_m`` grid over the path and p(s), computed once per grid
        (a ring off the wire is searched for at every sample: the path's RBF sum over the grid cost most of
        a projection)."""
        cached = self._search_grids.get(grid_m)
        if cached is None:
            grid = np.linspace(0.0, self.length, max(2, math.ceil(self.length / grid_m) + 1))
            cached = self._search_grids[grid_m] = (grid, self.positions(grid))
        return cached


def _arc_table(centers, widths, position_weights, num_kernels: int) -> tuple[np.ndarray, np.ndarray]:
    """A first fit's arc length (trapezoids of |dp/dtau|) on a dense grid of its parameter tau in [0, 1]:
    the grid and the arc length at each of its points."""
    dense = np.linspace(0.0, 1.0, _ARC_SAMPLES_PER_KERNEL * num_kernels)
    _, dphi = _basis(dense, centers, widths, derivatives=1)
    speed = np.linalg.norm(dphi @ position_weights, axis=1)
    return dense, np.r_[0.0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(dense))]


def _fit_closed(positions, quaternions, num_kernels: int, width_factor: float) -> RbfPath:
    """:meth:`RbfPath.fit` of a loop (``closed=True``): chord-length parameter around the loop, a periodic
    fit in it, the loop's arc length, and the periodic refit in s."""
    p = np.asarray(positions, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4 or not np.all(np.isfinite(p)):
        raise ValueError(f"a closed path needs four or more rows of three finite numbers, got {p.shape}")
    q = None if quaternions is None else _continuous_quaternions(quaternions, "quaternions")
    if q is not None and len(q) != len(p):
        raise ValueError(f"quaternions has {len(q)} rows for {len(p)} positions")
    if np.linalg.norm(p[-1] - p[0]) < 1e-9:
        p, q = p[:-1], (None if q is None else q[:-1])
    steps = np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1)
    if np.any(steps <= 0):
        raise ValueError(
            f"positions[{int(np.argmin(steps))}] repeats a sample: the chord length must increase"
        )
    tau = np.r_[0.0, np.cumsum(steps)[:-1]] / steps.sum()
    if q is None:
        q = np.tile([1.0, 0.0, 0.0, 0.0], (len(p), 1))
    sign = -1.0 if q[-1] @ q[0] < 0 else 1.0  # a frame that turns once about the loop's normal flips q
    centers_tau, widths_tau = _periodic_kernels(1.0, num_kernels, width_factor)
    w_p = _tiled(_fit_periodic(tau, p, centers_tau, widths_tau, 1.0), 1.0)
    w_q = _tiled(_fit_periodic(tau, q, centers_tau, widths_tau, sign), sign)
    dense, arc = _arc_table(centers_tau, widths_tau, w_p, num_kernels)
    length = float(arc[-1])
    s_samples = np.linspace(0.0, length, _REFIT_SAMPLES_PER_KERNEL * num_kernels, endpoint=False)
    (phi_tau,) = _basis(np.interp(s_samples, arc, dense), centers_tau, widths_tau)
    centers, widths = _periodic_kernels(length, num_kernels, width_factor)
    return RbfPath(
        centers=centers,
        widths=widths,
        position_weights=_tiled(_fit_periodic(s_samples, phi_tau @ w_p, centers, widths, 1.0), 1.0),
        quaternion_weights=_tiled(_fit_periodic(s_samples, phi_tau @ w_q, centers, widths, sign), sign),
        length=length,
        closed=True,
    )


def _normalized_parameter(index: int, p: np.ndarray, u, num_kernels: int) -> np.ndarray:
    """Demonstration ``index``'s path parameter normalized to [0, 1]: its chord length, or the given ``u``
    (one strictly increasing value per sample); ValueError naming the demonstration and the sample."""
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
            raise ValueError(f"parameter[{index}] must be {len(p)} finite values, got shape {u.shape}")
        steps = np.diff(u)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0))
            raise ValueError(
                f"parameter[{index}] must increase strictly; it goes from {float(u[k])!r} to "
                f"{float(u[k + 1])!r} at sample {k}"
            )
    return (u - u[0]) / (u[-1] - u[0])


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


# A packed path point (Eq. 29-31), Drake order.
POINT = Layout(
    "path point",
    [
        ("quaternion", 4, "the path frame's unit quaternion [w, x, y, z]"),
        ("p_WP", 3, "p(s) [m]"),
        ("J_s", 6, "the path Jacobian [w_s; p'] (Eq. 30) [rad/m; -]"),
        ("dJ_s", 6, "its derivative dJ_s/ds (Eq. 31) [rad/m^2; 1/m]"),
        ("R_WP", 9, "the path frame's rotation, row-major"),
    ],
)
POINT_SIZE = POINT.size
POINT_Q, POINT_P, POINT_J, POINT_DJ, POINT_R = (POINT.offset(f) for f in POINT.offsets)
_Q, _P, _J, _DJ = (POINT.slice(f) for f in ("quaternion", "p_WP", "J_s", "dJ_s"))


def unpack_point(s: float, packed: np.ndarray) -> PathPoint:
    """The PathPoint of a packed path point at s."""
    w, x, y, z = packed[_Q].tolist()  # (four floats: a list argument converts ten times slower)
    return PathPoint(
        s=s,
        X_WP=RigidTransform(Quaternion(w, x, y, z), packed[_P]),
        J_s=packed[_J].copy(),
        dJ_s=packed[_DJ].copy(),
    )


@kernel
def rbf_derivatives(centers, inverse_widths, weights, s):
    """Rows f(s), f'(s), f''(s) of f = Phi w (Eq. 33-35 and their derivatives) for the weights (m x k),
    with the normalization applied to the weighted sums. The exponents are shifted by their maximum: the
    normalization cancels it and nothing underflows."""
    m, k = weights.shape
    exponent = np.empty(m)
    largest = -np.inf
    for i in range(m):
        d = s - centers[i]
        exponent[i] = -0.5 * inverse_widths[i] * d * d
        largest = max(largest, exponent[i])
    sums = np.zeros(3)
    weighted = np.zeros((3, k))
    for i in range(m):
        psi = np.exp(exponent[i] - largest)
        ad = inverse_widths[i] * (s - centers[i])
        raw0, raw1, raw2 = psi, -ad * psi, (ad * ad - inverse_widths[i]) * psi
        sums[0] += raw0
        sums[1] += raw1
        sums[2] += raw2
        for j in range(k):
            weighted[0, j] += raw0 * weights[i, j]
            weighted[1, j] += raw1 * weights[i, j]
            weighted[2, j] += raw2 * weights[i, j]
    total, dtotal, ddtotal = sums[0], sums[1], sums[2]
    f = np.empty((3, k))
    for j in range(k):
        f[0, j] = weighted[0, j] / total
        f[1, j] = (weighted[1, j] - f[0, j] * dtotal) / total
        f[2, j] = (weighted[2, j] - 2.0 * f[1, j] * dtotal - f[0, j] * ddtotal) / total
    return f


@kernel
def _vector_part_times_conjugate(a, b, scale, out, offset):
    """``out[offset:offset+3] += scale * vec(a b*)`` for quaternions [w, x, y, z]: a b* = (aw, av)(bw, -bv)
    has the vector part ``-aw bv + bw av - av x bv``."""
    aw, ax, ay, az = a[0], a[1], a[2], a[3]
    bw, bx, by, bz = b[0], b[1], b[2], b[3]
    out[offset] += scale * (-aw * bx + bw * ax - (ay * bz - az * by))
    out[offset + 1] += scale * (-aw * by + bw * ay - (az * bx - ax * bz))
    out[offset + 2] += scale * (-aw * bz + bw * az - (ax * by - ay * bx))


@kernel
def path_point_into(centers, inverse_widths, weights, s, out):
    """The packed path point at s (Eq. 29-31; layout ``POINT``): the fitted quaternion g(s)
    normalized, q = g / |g|, the angular rate per unit s ``w_s = 2 vec(q' q*)``, its derivative
    ``dw_s = 2 vec(q'' q* + q' q'*)``, and p, p', p''."""
    f = rbf_derivatives(centers, inverse_widths, weights, s)
    g, dg, ddg = f[0, 3:], f[1, 3:], f[2, 3:]
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2] + g[3] * g[3]
    n = np.sqrt(gg)
    gdg = g[0] * dg[0] + g[1] * dg[1] + g[2] * dg[2] + g[3] * dg[3]
    dgdg = dg[0] * dg[0] + dg[1] * dg[1] + dg[2] * dg[2] + dg[3] * dg[3]
    gddg = g[0] * ddg[0] + g[1] * ddg[1] + g[2] * ddg[2] + g[3] * ddg[3]
    n3 = n * gg
    c1, c2 = gdg / n3, (dgdg + gddg) / n3 - 3.0 * gdg * gdg / (n3 * gg)
    q, dq, ddq = np.empty(4), np.empty(4), np.empty(4)
    for i in range(4):
        q[i] = g[i] / n
        dq[i] = dg[i] / n - g[i] * c1
        ddq[i] = ddg[i] / n - 2.0 * dg[i] * c1 - g[i] * c2
    out[:] = 0.0
    copy_into(out, POINT_Q, q)
    for i in range(3):
        out[POINT_P + i] = f[0, i]
        out[POINT_J + 3 + i] = f[1, i]
        out[POINT_DJ + 3 + i] = f[2, i]
    _vector_part_times_conjugate(dq, q, 2.0, out, POINT_J)
    _vector_part_times_conjugate(ddq, q, 2.0, out, POINT_DJ)
    _vector_part_times_conjugate(dq, dq, 2.0, out, POINT_DJ)
    quaternion_to_rotation(q, out[POINT_R : POINT_R + 9].reshape((3, 3)))


@kernel
def quaternion_to_rotation(quaternion, R) -> None:
    """R (3x3) of a quaternion [w, x, y, z] scaled to unit norm, by the formula of Drake's
    ``RotationMatrix(Quaternion)`` (so the two agree to the last bit or two)."""
    w, x, y, z = quaternion[0], quaternion[1], quaternion[2], quaternion[3]
    scale = 2.0 / (w * w + x * x + y * y + z * z)
    sx, sy, sz = scale * x, scale * y, scale * z
    swx, swy, swz = sx * w, sy * w, sz * w
    sxx, sxy, sxz = sx * x, sy * x, sz * x
    syy, syz, szz = sy * y, sz * y, sz * z
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - syy - szz, sxy - swz, sxz + swy
    R[1, 0], R[1, 1], R[1, 2] = sxy + swz, 1.0 - sxx - szz, syz - swx
    R[2, 0], R[2, 1], R[2, 2] = sxz - swy, syz + swx, 1.0 - sxx - syy


@kernel
def position_and_tangent_into(centers, inverse_widths, weights, s, point, tangent) -> None:
    """p(s) into ``point`` and the unit tangent p'(s) / |p'(s)| into ``tangent``."""
    f = rbf_derivatives(centers, inverse_widths, weights, s)
    speed = math.sqrt(f[1, 0] * f[1, 0] + f[1, 1] * f[1, 1] + f[1, 2] * f[1, 2])
    for i in range(3):
        point[i] = f[0, i]
        tangent[i] = f[1, i] / speed


@kernel
def closest_point_newton(centers, inverse_widths, weights, p_W, s, max_step, length):
    """Newton's method on ``g(s) = (p(s) - p_W) . p'(s) = 0`` from s, steps of at most ``max_step``, s kept
    in [0, length] (30 iterations at most); where the distance is locally concave, Newton would climb, so
    it steps downhill instead."""
    for _ in range(30):
        f = rbf_derivatives(centers, inverse_widths, weights, s)
        gradient, curvature = 0.0, 0.0
        for i in range(3):
            r = f[0, i] - p_W[i]
            gradient += r * f[1, i]
            curvature += f[1, i] * f[1, i] + r * f[2, i]
        delta = -gradient / curvature if curvature > 1e-9 else -math.copysign(max_step, gradient)
        delta = max(-max_step, min(max_step, delta))
        s_next = min(max(s + delta, 0.0), length)
        if abs(s_next - s) < 1e-12:
            return s_next
        s = s_next
    return s


@kernel
def _distance_to(centers, inverse_widths, weights, p_W, s) -> float:
    """|p(s) - p_W|."""
    f = rbf_derivatives(centers, inverse_widths, weights, s)
    d0, d1, d2 = f[0, 0] - p_W[0], f[0, 1] - p_W[1], f[0, 2] - p_W[2]
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@kernel
def _newton_on_path(centers, inverse_widths, weights, p_W, s, max_step, length, closed) -> float:
    """:func:`closest_point_newton` from s; on a closed path one that stops at the seam goes on past it
    (from the other side), and the nearer of the two is kept (s taken modulo the length)."""
    found = closest_point_newton(centers, inverse_widths, weights, p_W, s, max_step, length)
    if closed and (found <= 0.0 or found >= length):
        other = closest_point_newton(centers, inverse_widths, weights, p_W, length - found, max_step, length)
        if _distance_to(centers, inverse_widths, weights, p_W, other) < _distance_to(
            centers, inverse_widths, weights, p_W, found
        ):
            found = other
    return found % length if closed else found


@kernel
def project_point(
    centers,
    inverse_widths,
    weights,
    p_W,
    s_guess,
    max_step,
    lost_distance,
    grid,
    grid_positions,
    length,
    closed,
):
    """:meth:`RbfPath.project` as one kernel: (s, distance, whether the global search ran). Newton from
    ``s_guess`` (none when negative) with steps of at most ``max_step``; if it ends farther than
    ``lost_distance``, or without a guess, the nearest of the grid's samples (``grid`` and its positions
    ``grid_positions``, k x 3) starts a Newton search with the grid's spacing as its step."""
    if s_guess >= 0.0:
        s = _newton_on_path(centers, inverse_widths, weights, p_W, s_guess, max_step, length, closed)
        distance = _distance_to(centers, inverse_widths, weights, p_W, s)
        if distance <= lost_distance:
            return s, distance, False
    nearest, best = 0, math.inf
    for k in range(grid.shape[0]):
        d0 = grid_positions[k, 0] - p_W[0]
        d1 = grid_positions[k, 1] - p_W[1]
        d2 = grid_positions[k, 2] - p_W[2]
        distance = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if distance < best:
            nearest, best = k, distance
    s = _newton_on_path(
        centers, inverse_widths, weights, p_W, grid[nearest], grid[1] - grid[0], length, closed
    )
    return s, _distance_to(centers, inverse_widths, weights, p_W, s), True
