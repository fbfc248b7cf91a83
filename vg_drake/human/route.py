"""The route a simulated hand means to take: legs end to end, each a straight line or a stretch of a path,
parametrized by the route's length sigma [m].

A task builds its route from :class:`Leg`\\ s (Buzz-Wire: reach p_A, insert, forward along the wire, back,
remove, retreat); the operator's law (:mod:`vg_drake.human.law`) follows it through the compiled
:func:`route_at`. Each leg has the width the hand must keep to: a line's target at its end (the operator
reaches it in Fitts' time), a path leg's tunnel (the operator steers through it at the steering law's speed;
:mod:`vg_drake.human.motor`).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vg_drake.jit import kernel
from vg_drake.paths.rbf_path import RbfPath, position_and_tangent_into

LINE, PATH = 0, 1
TARGET_WIDTH_M = 0.02  # a line's target width by default: a point in free space, reached to within 2 cm
CURVATURE_STEP_M = 0.001  # the spacing of the route's curvature table [m]


@dataclass(frozen=True)
class Leg:
    """One leg of a route: ``kind`` LINE from point ``start`` to point ``end`` [m, in W], or PATH along the
    route's path from s = ``start`` to s = ``end`` [m] (either way); ``width`` [m] is what the hand must keep
    to: a line's target width at its end, a path leg's tunnel width (inf: nothing to steer through). Build
    with :meth:`line` or :meth:`along_path`."""

    name: str
    kind: int
    start: np.ndarray
    end: np.ndarray
    width: float = math.inf

    @staticmethod
    def line(name: str, start, end, width: float = TARGET_WIDTH_M) -> "Leg":
        start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        for label, point in (("start", start), ("end", end)):
            if point.shape != (3,) or not np.all(np.isfinite(point)):
                raise ValueError(f"leg {name!r}: {label} must be three finite numbers [m], got {point!r}")
        if not (math.isfinite(width) and width > 0):
            raise ValueError(f"leg {name!r}: width must be a positive number of metres, got {width!r}")
        return Leg(name, LINE, start, end, float(width))

    @staticmethod
    def along_path(name: str, s_start: float, s_end: float, width: float = math.inf) -> "Leg":
        for label, s in (("s_start", s_start), ("s_end", s_end)):
            if not math.isfinite(s):
                raise ValueError(f"leg {name!r}: {label} must be finite, got {s!r}")
        if not width > 0:
            raise ValueError(f"leg {name!r}: width must be positive (inf: no tunnel), got {width!r}")
        return Leg(name, PATH, np.full(3, float(s_start)), np.full(3, float(s_end)), float(width))

    def length(self) -> float:
        return float(
            np.linalg.norm(self.end - self.start) if self.kind == LINE else abs(self.end[0] - self.start[0])
        )


class Route:
    """Legs end to end (``legs``, at least one), over one ``path`` for the PATH legs (None if there are none).

    Packed for the kernels (:meth:`packed`): ``kinds`` (LINE or PATH per leg), ``starts`` (legs + 1 route
    lengths [m]), ``ends`` legs x 6: a line's start and end points [m], a path leg's start and end s in the
    first entry of each half; then the path's packed RBF (:meth:`RbfPath.packed`) and its length."""

    def __init__(self, legs: Sequence[Leg], path: RbfPath | None = None):
        legs = list(legs)
        if not legs:
            raise ValueError("a route needs at least one leg, got none")
        for leg in legs:
            if leg.kind == PATH:
                if path is None:
                    raise ValueError(f"leg {leg.name!r} runs along a path, but the route has no path")
                for s in (leg.start[0], leg.end[0]):
                    if not 0.0 <= s <= path.length:
                        raise ValueError(f"leg {leg.name!r}: s = {s!r} is off the path [0, {path.length!r}]")
        self.path = path
        self.legs = tuple(legs)
        self.names = tuple(leg.name for leg in legs)
        self._kinds = np.array([leg.kind for leg in legs], dtype=np.int64)
        self._ends = np.array([np.r_[leg.start, leg.end] for leg in legs])
        self._starts = np.array([0.0, *np.cumsum([leg.length() for leg in legs]).tolist()])
        self.length = float(self._starts[-1])
        # A route without a path packs a stand-in of the same types (the kernels never read it).
        self._path_arrays = (
            (*path.packed(), path.length)
            if path is not None
            else (np.zeros(1), np.ones(1), np.zeros((1, 7)), 0.0)
        )
        self._turns = self._turn_sizes()
        self.widths = np.array([leg.width for leg in legs])
        self._curvature = self._curvature_table()

    def _turn_sizes(self) -> np.ndarray:
        """Per leg, ``|t_out - t_in| = 2 sin(theta / 2)`` of the corner at its end (theta the angle the route
        turns there: 0 straight on, 2 at a reversal), and 2 where a line leg meets the corner (a reach ends
        at rest, so the next leg starts from it); 0 after the last leg."""
        turns = np.zeros(len(self.legs))
        for i in range(len(self.legs) - 1):
            if LINE in (self.legs[i].kind, self.legs[i + 1].kind):
                turns[i] = 2.0
                continue
            corner = float(self._starts[i + 1])
            _, arriving = self.at(corner - 1e-9)
            _, leaving = self.at(corner)
            turns[i] = float(np.linalg.norm(leaving - arriving))
        return turns

    def _curvature_table(self) -> np.ndarray:
        """The route's curvature [1/m] every :data:`CURVATURE_STEP_M` of sigma (0 on lines, the path's on
        path legs)."""
        sigmas = np.arange(0.0, self.length + CURVATURE_STEP_M, CURVATURE_STEP_M)
        table = np.zeros(len(sigmas))
        for k, sigma in enumerate(np.minimum(sigmas, self.length)):
            leg = self.leg_index(sigma)
            if self.legs[leg].kind == PATH:
                local = sigma - self._starts[leg]
                table[k] = self.path.curvature(leg_path_parameter(self._ends, leg, local, self.path.length))
        return table

    def curvature(self, sigma: float) -> float:
        """The route's curvature at sigma [1/m], from its table (:func:`route_curvature`)."""
        return route_curvature(self._curvature, CURVATURE_STEP_M, float(sigma))

    def profile(self) -> tuple:
        """What the operator's law takes of the route beside :meth:`packed`: (widths per leg [m], the
        curvature table [1/m], its step [m])."""
        return (self.widths, self._curvature, CURVATURE_STEP_M)

    def turn_sizes(self) -> np.ndarray:
        """What :func:`corner_speed_bound` takes: per leg, ``2 sin(theta / 2)`` of the turn at its end."""
        return self._turns

    def packed(self) -> tuple:
        """What :func:`route_at` takes after sigma: (kinds, starts, ends, centres, inverse widths, weights,
        path length)."""
        return (self._kinds, self._starts, self._ends, *self._path_arrays)

    def leg_index(self, sigma: float) -> int:
        """The index of the leg holding sigma (clamped to the legs)."""
        return route_leg(self._starts, float(sigma))

    def at(self, sigma: float) -> tuple[np.ndarray, np.ndarray]:
        """The route point and its unit tangent at sigma (clamped to the route)."""
        point, tangent = np.empty(3), np.empty(3)
        route_at(float(sigma), *self.packed(), point, tangent)
        return point, tangent


@kernel
def route_leg(starts, sigma) -> int:
    """The leg holding sigma: the last whose start is <= sigma, clamped to the legs."""
    leg = 0
    for i in range(1, len(starts) - 1):
        if starts[i] <= sigma:
            leg = i
    return leg


@kernel
def route_at(sigma, kinds, starts, ends, centers, inverse_widths, weights, length, point, tangent) -> None:
    """The route point and unit tangent at sigma (clamped to the route) into ``point`` and ``tangent``: on a
    line ``a + (sigma - start) (b - a) / |b - a|``, on the path its p(s) and p'(s) / |p'(s)| at
    ``s = a +- (sigma - start)`` (the sign of the leg's direction)."""
    sigma = min(max(sigma, 0.0), starts[-1])
    leg = route_leg(starts, sigma)
    local = sigma - starts[leg]
    if kinds[leg] == LINE:
        d = ends[leg, 3:] - ends[leg, :3]
        scale = max(math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1e-12)
        for i in range(3):
            tangent[i] = d[i] / scale
            point[i] = ends[leg, i] + local * tangent[i]
        return
    s = leg_path_parameter(ends, leg, local, length)
    position_and_tangent_into(centers, inverse_widths, weights, s, point, tangent)
    sign = 1.0 if ends[leg, 3] >= ends[leg, 0] else -1.0
    for i in range(3):
        tangent[i] *= sign


@kernel
def leg_path_parameter(ends, leg, local, length) -> float:
    """The path's s ``local`` metres into the path leg ``leg``: ``a +- local`` from its start s = a (the sign
    of its direction), clamped to the path [0, length]."""
    a, b = ends[leg, 0], ends[leg, 3]
    sign = 1.0 if b >= a else -1.0
    return min(max(a + sign * local, 0.0), length)


@kernel
def route_curvature(table, step, sigma) -> float:
    """The curvature at sigma from the table of :meth:`Route.profile`, linearly interpolated (clamped)."""
    x = min(max(sigma / step, 0.0), len(table) - 1.0)
    k = min(int(x), len(table) - 2)
    if k < 0:
        return table[0]
    w = x - k
    return (1.0 - w) * table[k] + w * table[k + 1]


@kernel
def corner_speed_bound(sigma, starts, turns, speed_scale, acceleration) -> float:
    """The fastest the intended point may move at sigma [m/s] for a hand whose intended velocity turns
    within its motor lag tau_m and changes at most at ``acceleration`` a [m/s^2]: through a corner that turns
    the route by theta, ``v_c = a tau_m / (2 sin(theta / 2))`` (``speed_scale`` = a tau_m [m/s]; the change
    of velocity, ``2 v sin(theta / 2)`` within tau_m, is then a), and at a distance d from it
    ``sqrt(v_c^2 + 2 a d)`` (slowing into the corner and speeding up out of it at a). Inf away from corners
    that need it (``turns``: :meth:`Route.turn_sizes`)."""
    leg = route_leg(starts, sigma)
    bound = math.inf
    for corner in (leg - 1, leg):  # the corner this leg started at, and the one it ends at
        if corner < 0 or corner >= len(turns) or turns[corner] <= 1e-9:
            continue
        v_c = speed_scale / turns[corner]
        d = abs(starts[corner + 1] - sigma)
        bound = min(bound, math.sqrt(v_c * v_c + 2.0 * acceleration * d))
    return bound
