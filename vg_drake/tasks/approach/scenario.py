"""The approach task's scenario (paper Sec. 3.2, Figs. 4-5): a path, the workspace's three walls, the guides'
gains, and the framework's own configs (admittance, operator); read from YAML as an overlay on
``models/approach/default.yaml``."""

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from vg_drake.diagrams import TaskScenario
from vg_drake.scenarios import load_overlay
from vg_drake.validation import require_positive_numbers

DEFAULT_SCENARIO = "package://vg_drake/approach/default.yaml"
GUIDE_MODES = ("none", "guided")


@dataclass
class Wall:
    """A plane of Fig. 5: through ``point_W`` [m]; ``normal_W`` points into the forbidden side."""

    point_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    normal_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])


@dataclass
class ApproachZones:
    """The zones' guides of Sec. 3.2.

    Attributes:
        capture_radius_m: the tool is on the path once within this of its start p_0 [m].
        damping_towards, damping_across, damping_away: Eq. 50's b1 < b0 < b2 [N s/m]: the damping along the
            direction to p_0 when moving towards it, across it, and away from it.
        orientation_gain_rad_per_m: kappa of Eq. 52's orientation dead-zone [rad/m].
        wall_stiffness: K of each wall (Eq. 53) [N/m].
        wall_margin_m: the guide's walls stand this far inside the planes, so a push of up to
            ``wall_margin_m * wall_stiffness`` [N] leaves the tool inside them [m].
        blend_time_s, switch_energy_max_J: the switch onto the path (GuideSelector).
    """

    capture_radius_m: float = 0.01
    damping_towards: float = 10.0
    damping_across: float = 20.0
    damping_away: float = 40.0
    orientation_gain_rad_per_m: float = 5.0
    wall_stiffness: float = 5000.0
    wall_margin_m: float = 0.003
    blend_time_s: float = 0.15
    switch_energy_max_J: float = 0.005

    def validate(self) -> None:
        names = [name for name in self.__dataclass_fields__]
        require_positive_numbers(self, "zones", *names)
        if not self.damping_towards < self.damping_across < self.damping_away:
            raise ValueError(
                "zones: Eq. 50 needs damping_towards < damping_across < damping_away, got "
                f"{self.damping_towards!r}, {self.damping_across!r}, {self.damping_away!r}"
            )


@dataclass
class ApproachScenario(TaskScenario):
    """One approach-then-track run: the framework's shared fields (:class:`~vg_drake.diagrams.TaskScenario`)
    and the path, the walls and the zones' guides.

    Attributes:
        guides: "guided" (the guides of Sec. 3.2) or "none" (free motion, the orientation held at the path's
            start: the zones are still tracked, for the metrics).
        path_points_W: the path's waypoints [m] (at least three), from its start p_0; the path is a smooth
            curve through them, the tool's x axis along it, its z axis along ``stem_direction_W``.
        stem_direction_W: see ``path_points_W``. start_W: where the operator starts the tool [m].
        walls: the three planes bounding the allowed workspace (Fig. 5). zones: see its class.
    """

    GUIDE_MODES: ClassVar[tuple[str, ...]] = GUIDE_MODES

    guides: str = "guided"
    duration_s: float = 12.0
    path_points_W: list[list[float]] = field(default_factory=list)
    stem_direction_W: list[float] = field(default_factory=lambda: [0.0, 0.0, -1.0])
    start_W: list[float] = field(default_factory=list)
    walls: list[Wall] = field(default_factory=list)
    zones: ApproachZones = field(default_factory=ApproachZones)

    def validate(self) -> None:
        """Raises ValueError naming the first bad field and its value."""
        super().validate()
        points = np.asarray(self.path_points_W, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 3 or not np.isfinite(points).all():
            raise ValueError(
                f"path_points_W must be three or more [x, y, z] points, got {self.path_points_W!r}"
            )
        if len(self.walls) != 3:
            raise ValueError(f"walls must be the three planes of Fig. 5, got {len(self.walls)}")
        for name, point in [("start_W", self.start_W), ("path_points_W[0]", points[0])]:
            for k, wall in enumerate(self.walls):
                inside = (np.asarray(point) - wall.point_W) @ unit(wall.normal_W, f"walls[{k}].normal_W")
                if not inside < -self.zones.wall_margin_m:
                    raise ValueError(f"{name} {list(point)!r} is not inside walls[{k}] (by the wall margin)")
        self.zones.validate()


def unit(vector, name: str) -> np.ndarray:
    """``vector`` normalized; ValueError naming it if it is not three finite numbers of non-zero length."""
    v = np.asarray(vector, dtype=float)
    if v.shape != (3,) or not np.isfinite(v).all() or np.linalg.norm(v) < 1e-9:
        raise ValueError(f"{name} must be a non-zero [x, y, z], got {vector!r}")
    return v / np.linalg.norm(v)


def load_scenario(file: str | None = None, **overrides) -> ApproachScenario:
    """A scenario YAML as an overlay on the built-in one (any subset of the fields), validated."""
    scenario = load_overlay(ApproachScenario, DEFAULT_SCENARIO, file, **overrides)
    scenario.validate()
    return scenario
