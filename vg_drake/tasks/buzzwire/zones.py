"""The Buzz-Wire guide policy (paper Sec. 4): which zone the ring is in, and the GuideCommand of each zone.

Zones, with p_0 the wire's start, t_0 its start tangent, r = ``approach_distance_m``, h the hysteresis:

- A, far away: ``|p - p_0| >= r``. A wall in the wire's plane through p_A = p_0 - r t_0 keeps the tool on
  the robot's side (dead-zone [0, inf] along the plane normal); no position spring, damping lower towards
  p_A than away from it (Eq. 50, task z pointing at p_A); orientation free within
  ``+-k_phi |p_A - p|`` on each axis (Eq. 52), S = positions with the secondary posture task (Eq. 51, 54).
- B, approach: ``|p - p_0| < r``: motion along the line p_A -> p_0 only,
  ``K = K_B diag(0, 1, 1, 1, 1, 1)`` in a task frame whose x axis is t_0, the orientation of p_0 held.
- C, on the wire (entered when the ring passes p_0 along t_0, left only backwards over the start):
  ``admittance``: the path-tangent guide at the ring's projection on the wire (task x along the tangent,
  no stiffness along it, K across); ``proxy``: stiff tracking of the path proxy's pose, velocity and
  acceleration. In both, the roll about the wire's axis is free within ``+-k_alpha s`` (zero at the start,
  so the ring has the required orientation where it enters and leaves).

Each boundary is crossed only h past it (A->B at r - h, B->A at r + h, B->C at h along t_0 past p_0, C->B
at h before it), so a ring hovering at a boundary does not chatter. ``guides="none"`` gives free motion in
every zone with the ring's orientation kept along the wire (the zones are still tracked, for the metrics).
"""

from dataclasses import replace
from enum import IntEnum

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.guides.command import (
    AxisBounds,
    AxisGains,
    DeadZoneRegion,
    GuideCommand,
    PathSpeedLimit,
)
from vg_drake.guides.library import approach_guide, plane_wall
from vg_drake.guides.packing import (
    A_WD,
    COMMAND_SIZE,
    P_WD,
    PATH_J_S,
    R_O,
    R_P,
    R_WD,
    REGION_LOWER,
    REGION_R_ROTATION,
    REGION_UPPER,
    STIFFNESS,
    V_WD,
    pack_command,
    region_offset,
    unpack_command,
)
from vg_drake.guides.policy import PackedProxy, ProxyState
from vg_drake.jit import kernel
from vg_drake.paths.rbf_path import POINT, POINT_SIZE, RbfPath
from vg_drake.robot.spatial import norm, rotation_with_axis_along
from vg_drake.systems.path_proxy import PathProxyConfig
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario

_INF = float("inf")
_POINT_P, _POINT_R, _POINT_J_S = POINT.slice("p_WP"), POINT.slice("R_WP"), POINT.slice("J_s")
# A backward push above this [N] at the wire's start takes the ring off the wire in proxy mode.
LEAVING_FORCE_N = 1.0


class Zone(IntEnum):
    A = 0
    B = 1
    C = 2


@kernel
def distance_and_along(p, origin, direction) -> tuple[float, float]:
    """``|p - origin|`` and ``(p - origin) . direction`` [m] (the zone rule's two measures of the ring's
    position from the wire's start, ``direction`` its unit tangent there)."""
    squared, along = 0.0, 0.0
    for k in range(3):
        d = p[k] - origin[k]
        squared += d * d
        along += d * direction[k]
    return np.sqrt(squared), along


class BuzzWirePolicy:
    """Zone logic and zone commands for one scenario and wire: the guide selector's
    :class:`~vg_drake.guides.policy.GuidePolicy`; pure (no Drake system)."""

    zone_names = tuple(zone.name for zone in Zone)
    initial_zone = Zone.A

    def __init__(self, scenario: BuzzWireScenario, path: RbfPath, q_opt: np.ndarray):
        self.scenario = scenario
        self.path = path
        self.blend_time_s = scenario.zones.blend_time_s
        self.switch_energy_max_J = scenario.zones.switch_energy_max_J
        start = path.point(0.0)
        self.p_0 = start.X_WP.translation()
        self.t_0 = start.J_s[3:] / np.linalg.norm(start.J_s[3:])
        self.R_0 = start.X_WP.rotation()
        zones, admittance = scenario.zones, scenario.admittance
        self.p_A = self.p_0 - zones.approach_distance_m * self.t_0
        normal = np.asarray(scenario.wire.normal_W, dtype=float)
        self.normal = normal / np.linalg.norm(normal)
        # The ring hangs from its stem, so the arm is on the side of the wire's plane the stem comes from.
        stem = np.asarray(scenario.wire.stem_direction_W, dtype=float)
        robot_side = -self.normal if stem @ self.normal > 0 else self.normal
        self.wall = plane_wall(self.p_A, -robot_side, stiffness=zones.wall_stiffness)
        D, R_D = admittance.damping, admittance.rotational_damping
        self.damping = AxisGains(D, R_D)
        self.mass = AxisGains(D / admittance.filter_cutoff_per_s, R_D / admittance.filter_cutoff_per_s)
        self._holds_path_rate = zones.on_wire_path_speed_limit
        self._build_templates(q_opt)
        self._pack_templates()

    def _build_templates(self, q_opt: np.ndarray) -> None:
        """The zones' commands that move with the ring or the path: built and checked once, then moved at
        every step (GuideCommand.moved)."""
        zones, admittance = self.scenario.zones, self.scenario.admittance
        D, R_D = admittance.damping, admittance.rotational_damping
        K, K_rot = admittance.stiffness, admittance.rotational_stiffness
        self._free_command = GuideCommand(
            X_WD=RigidTransform(self.R_0, self.p_0),
            stiffness=AxisGains(0.0, K_rot),
            damping=self.damping,
            mass=self.mass,
        )
        self._far_command = approach_guide(
            RigidTransform(self.R_0, self.p_A),
            damping_towards=zones.approach_damping_towards,
            damping_across=D,
            damping_away=zones.approach_damping_away,
            rotational_damping=R_D,
            mass=self.mass,
            orientation_stiffness=admittance.rotational_stiffness,
            orientation_gain_rad_per_m=zones.orientation_gain_rad_per_m,
            q_opt=q_opt,
            regions=(self.wall,),
        )
        roll_stiffness = AxisGains(0.0, [K_rot, 0.0, 0.0])
        self._roll_region = DeadZoneRegion(stiffness_upper=roll_stiffness, stiffness_lower=roll_stiffness)
        # On the wire both guides bound the admitted force on each axis of the path frame (x its tangent)
        # and, unless told not to, the ring's own path rate (Eq. 42, J_s written per tick).
        F_c = zones.on_wire_force_limit_N
        on_wire = {
            "force_limit": AxisBounds(translational=F_c, rotational=zones.on_wire_torque_limit_N_m)
            if np.isfinite(F_c) or np.isfinite(zones.on_wire_torque_limit_N_m)
            else None,
            "path_speed_limit": PathSpeedLimit(
                self.path.point(0.0).J_s,
                admittance.path_speed_max_m_per_s,
                PathProxyConfig.angular_speed_max,
                admittance.joint_speed_max_rad_per_s,
            )
            if zones.on_wire_path_speed_limit
            else None,
        }
        self._tangent_command = GuideCommand(
            X_WD=RigidTransform(self.R_0, self.p_0),
            stiffness=AxisGains([0.0, K, K], [0.0, K_rot, K_rot]),
            damping=self.damping,
            mass=self.mass,
            **on_wire,
        )
        self._proxy_command = GuideCommand(
            X_WD=RigidTransform(self.R_0, self.p_0),
            stiffness=AxisGains(K, [0.0, K_rot, K_rot]),
            damping=self.damping,
            mass=self.mass,
            **on_wire,
        )
        K_B = zones.approach_stiffness
        self._approach_command = GuideCommand(
            X_WD=RigidTransform(self.R_0, self.p_0),
            R_WK_translation=rotation_with_axis_along(self.t_0, 0),
            stiffness=AxisGains([0.0, K_B, K_B], K_B),
            damping=self.damping,
            mass=self.mass,
        )

    def _pack_templates(self) -> None:
        """The same templates packed (guides/packing.py), for command_into: a zone's command at a tick is
        its template with the moving fields written over; and each zone's smallest damping."""
        roll = self._roll_zone(self.R_0, 0.0)
        self._packed = {
            "none": pack_command(self._free_command),
            Zone.A: pack_command(self._far_command),
            Zone.B: pack_command(self._approach_command),
            "tangent": pack_command(replace(self._tangent_command, regions=(roll,))),
            "proxy": pack_command(replace(self._proxy_command, regions=(roll,))),
        }
        self._point = np.empty(POINT_SIZE)
        self._smallest_damping = [
            self.command(
                zone,
                RigidTransform(self.R_0, self.p_A),
                0.0,
                ProxyState(RigidTransform(self.R_0, self.p_0), np.zeros(6), np.zeros(6), 0.0),
            ).smallest_damping()
            for zone in Zone
        ]

    def templates(self) -> dict[str, GuideCommand]:
        """The zone commands' templates by name (their gains and regions: what a stability check needs)."""
        return {
            "free": self._free_command,
            "far": self._far_command,
            "approach": self._approach_command,
            "on-wire tangent": replace(self._tangent_command, regions=(self._roll_region,)),
            "on-wire proxy": replace(self._proxy_command, regions=(self._roll_region,)),
        }

    def uses_projection(self) -> bool:
        """Whether the commands need the ring's projection on the wire: the proxy guide tracks the proxy's
        s, but holds the ring's path rate at the ring's own s (where the bound is measured)."""
        return self.scenario.guides != "proxy" or self._holds_path_rate

    def reads_proxy(self, zone: int) -> bool:
        """In proxy mode zone C tracks the proxy, and its rule reads the proxy's s."""
        return zone == Zone.C and self.scenario.guides == "proxy"

    def on_path(self, zone: int) -> bool:
        """The path proxy runs on the wire (zone C)."""
        return zone == Zone.C

    # -- zones ---------------------------------------------------------------------------------------

    def next_zone(
        self,
        zone: int,
        p_WT: np.ndarray,
        s: float = 0.0,
        proxy: PackedProxy | None = None,
        wrench: np.ndarray | None = None,
    ) -> int:
        """The zone after this step, with hysteresis. In zone C the ring also leaves when the proxy is at
        the wire's start (``proxy``'s s within the hysteresis) and the hand's ``wrench`` F_T_W pushes it back
        along t_0 by more than LEAVING_FORCE_N (how it leaves in proxy mode, where the proxy holds it at
        s >= 0)."""
        r, h = self.scenario.zones.approach_distance_m, self.scenario.zones.hysteresis_m
        distance, along = distance_and_along(p_WT, self.p_0, self.t_0)
        leaving = (
            zone == Zone.C
            and proxy is not None
            and wrench is not None
            and proxy[4] <= h
            and float(wrench[3:] @ self.t_0) < -LEAVING_FORCE_N
        )
        if zone == Zone.A and distance < r - h:
            return Zone.B
        if zone == Zone.B:
            if distance > r + h:
                return Zone.A
            if along > h:
                return Zone.C
        if zone == Zone.C and distance < r and (along < -h or leaving):
            return Zone.B
        return zone

    # -- commands ------------------------------------------------------------------------------------

    def command(
        self, zone: Zone, X_WT: RigidTransform, s_projection: float, proxy: ProxyState | None = None
    ) -> GuideCommand:
        """The zone's command for the ring at X_WT, whose projection on the wire is at s_projection: what
        :meth:`command_into` packs, unpacked (one body for both forms)."""
        out = np.empty(COMMAND_SIZE)
        packed_proxy = proxy.packed() if proxy is not None else None
        self.command_into(zone, X_WT.translation(), s_projection, packed_proxy, out)
        return unpack_command(out, len(self._far_command.null_space.q_opt))

    def _roll_zone(self, R_WP: RotationMatrix, s: float) -> DeadZoneRegion:
        """The roll about the wire's axis (the ring frame's x) free within +-k_alpha s."""
        a = self.scenario.zones.roll_gain_rad_per_m * max(s, 0.0)
        return self._roll_region.moved(
            R_WR_rotation=R_WP,
            lower=AxisBounds.of_floats((-a, -_INF, -_INF), (-_INF, -_INF, -_INF)),
            upper=AxisBounds.of_floats((a, _INF, _INF), (_INF, _INF, _INF)),
        )

    def smallest_damping(self, zone: Zone | int) -> tuple[float, float]:
        """The smallest rotational and translational damping of ``zone``'s command (they do not move)."""
        return self._smallest_damping[zone]

    def command_into(
        self,
        zone: int,
        p_WT: np.ndarray,
        s_projection: float,
        proxy: PackedProxy | None,
        out: np.ndarray,
    ) -> None:
        """:meth:`command` packed (:func:`vg_drake.guides.packing.pack_command`) into ``out``, for the ring at
        ``p_WT``: the zone's packed template with its moving fields written over (what the 1 kHz selector
        runs). ``proxy`` is ``(R_WP, p_WP, V_WP, A_WP, s)`` of the path proxy (zone C in proxy mode)."""
        guides = self.scenario.guides
        if guides == "none":
            out[:] = self._packed["none"]
            point = self._point_at(s_projection)
            out[R_WD : R_WD + 9] = point[_POINT_R]
            return
        if zone == Zone.A:
            out[:] = self._packed[Zone.A]
            towards = self.p_A - p_WT
            if norm(towards) > 1e-6:
                out[R_P : R_P + 9] = rotation_with_axis_along(towards, 2).matrix().ravel()
            return
        if zone == Zone.B:
            out[:] = self._packed[Zone.B]
            return
        if guides == "proxy":
            if proxy is None:
                raise ValueError("guides='proxy' needs the path proxy's state on the wire")
            R_WP, p_WP, V_WP, A_WP, s = proxy
            out[:] = self._packed["proxy"]
            out[R_WD : R_WD + 9] = R_WP.ravel()
            out[P_WD : P_WD + 3] = p_WP
            out[V_WD : V_WD + 6] = V_WP
            out[A_WD : A_WD + 6] = A_WP
            out[R_O : R_O + 9] = out[R_P : R_P + 9] = R_WP.ravel()
            if self._holds_path_rate:
                out[PATH_J_S : PATH_J_S + 6] = self._point_at(s_projection)[_POINT_J_S]
        else:
            s = s_projection
            point = self._point_at(s)
            out[:] = self._packed["tangent"]
            out[R_WD : R_WD + 9] = point[_POINT_R]
            out[P_WD : P_WD + 3] = point[_POINT_P]
            out[R_O : R_O + 9] = out[R_P : R_P + 9] = point[_POINT_R]
            out[PATH_J_S : PATH_J_S + 6] = point[_POINT_J_S]
            if s >= self.path.length - 1e-9:  # past the wire's far end (its mount) the tangent is held too
                out[STIFFNESS + 3] = self.scenario.admittance.stiffness
        roll = region_offset(0)
        a = self.scenario.zones.roll_gain_rad_per_m * max(s, 0.0)
        out[roll + REGION_R_ROTATION : roll + REGION_R_ROTATION + 9] = out[R_O : R_O + 9]
        out[roll + REGION_LOWER] = -a
        out[roll + REGION_UPPER] = a

    def _point_at(self, s: float) -> np.ndarray:
        """The wire's packed point (POINT) at s, clamped to the wire, in the policy's one buffer."""
        return self.path.packed_point(min(max(s, 0.0), self.path.length), self._point)

    def blend(self, new: GuideCommand, old: GuideCommand, weight: float) -> GuideCommand:
        """``new`` mixed with ``old`` at blend weight ``weight`` in [0, 1] (1: ``new`` alone)."""
        if weight >= 1.0:
            return new
        return replace(new, blend_from=old, blend=max(0.0, weight))
