"""The approach task's guide policy (paper Sec. 3.2): two zones, written with the framework's guide library.

- "approach" (off the path, Sec. 3.2.2): the approach guide towards p_0 (Eq. 50-52, 54: the preferred
  directions of Fig. 4, the orientation arriving as the path's) with the three walls of Fig. 5 (Eq. 53),
  each a dead-zone spring standing ``wall_margin_m`` inside its plane.
- "track" (on the path, Sec. 3.2.1): stiff tracking of the path proxy's pose, velocity and acceleration
  (Eq. 49), entered within ``capture_radius_m`` of p_0 and kept to the end.

With ``guides: none`` both zones are free motion with the orientation held at the path's start.
"""

import numpy as np
from pydrake.math import RigidTransform

from vg_drake.guides import (
    AxisGains,
    GuideCommand,
    ProxyState,
    ZonePolicy,
    approach_guide,
    follow_proxy,
    free_motion,
    plane_wall,
    towards_target,
)
from vg_drake.paths import RbfPath
from vg_drake.tasks.approach.scenario import ApproachScenario, unit

APPROACH, TRACK = 0, 1


class ApproachPolicy(ZonePolicy):
    """Approach p_0 within the three walls, then track the path with the proxy."""

    zone_names = ("approach", "track")
    initial_zone = APPROACH

    def __init__(self, scenario: ApproachScenario, path: RbfPath, q_opt: np.ndarray):
        super().__init__()
        zones, admittance = scenario.zones, scenario.admittance
        self.path, self.capture_radius_m = path, zones.capture_radius_m
        self.blend_time_s, self.switch_energy_max_J = zones.blend_time_s, zones.switch_energy_max_J
        start = path.point(0.0).X_WP
        self.p_0 = start.translation()
        D, R_D, cutoff = admittance.damping, admittance.rotational_damping, admittance.filter_cutoff_per_s
        mass = AxisGains(D / cutoff, R_D / cutoff)
        inwards = [zones.wall_margin_m * unit(wall.normal_W, "normal_W") for wall in scenario.walls]
        self.walls = tuple(
            plane_wall(np.asarray(wall.point_W) - shift, wall.normal_W, zones.wall_stiffness)
            for wall, shift in zip(scenario.walls, inwards, strict=True)
        )
        self._approach = approach_guide(
            start,
            damping_towards=zones.damping_towards,
            damping_across=zones.damping_across,
            damping_away=zones.damping_away,
            rotational_damping=R_D,
            mass=mass,
            orientation_stiffness=admittance.rotational_stiffness,
            orientation_gain_rad_per_m=zones.orientation_gain_rad_per_m,
            q_opt=q_opt,
            regions=self.walls,
        )
        K, K_rot = admittance.stiffness, admittance.rotational_stiffness
        self._track = GuideCommand(
            X_WD=start, stiffness=AxisGains(K, K_rot), damping=AxisGains(D, R_D), mass=mass
        )
        self._free = free_motion(start, AxisGains(D, R_D), K_rot, mass) if scenario.guides == "none" else None

    def templates(self) -> dict[str, GuideCommand]:
        return {"free": self._free} if self._free else {"approach": self._approach, "track": self._track}

    def reads_proxy(self, zone: int) -> bool:
        return zone == TRACK and self._free is None

    def on_path(self, zone: int) -> bool:
        return zone == TRACK

    def next_zone(self, zone: int, p_WT: np.ndarray, s=0.0, proxy=None, wrench=None) -> int:
        near = np.linalg.norm(np.asarray(p_WT) - self.p_0) < self.capture_radius_m
        return TRACK if zone == TRACK or near else APPROACH

    def command(
        self, zone: int, X_WT: RigidTransform, s=0.0, proxy: ProxyState | None = None
    ) -> GuideCommand:
        if self._free is not None:
            return self._free
        if zone == APPROACH:
            return towards_target(self._approach, X_WT.translation())
        return follow_proxy(self._track, proxy) if proxy is not None else self._track
