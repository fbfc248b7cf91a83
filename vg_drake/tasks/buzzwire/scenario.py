"""The Buzz-Wire scenario (paper Sec. 4) as documented dataclasses, read from YAML with Drake's
``yaml_load_typed``. The dataclasses' defaults are the paper's values and the built-in scenario: each
default is written once, here or in the block's own config (``AdmittanceSettings``, ``OperatorConfig``,
``DriverConfig``); ``vg-drake scenario buzzwire`` prints the whole scenario as YAML, a file to start from.

The wire is planar. Its CSV gives points in the wire frame F (x along the wire's start tangent, y across,
z the plane normal); ``WireConfig`` places F in the world. The ring frame on the wire has its x axis
along the tangent and its z axis along ``stem_direction_W`` (the ring hangs from the stem).
"""

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.diagrams.lcm_cell import DriverConfig
from vg_drake.diagrams.task_scenario import TaskScenario
from vg_drake.human.config import OperatorConfig
from vg_drake.paths.rbf_path import END_KERNELS, RbfPath, tangent_frame_quaternions
from vg_drake.scenarios import load_overlay, resolve
from vg_drake.validation import require_positive_numbers

GUIDE_MODES = ("none", "admittance", "proxy")
WIRE_REACH_M = 1.0  # the LWR 4+ and the iiwa14 reach about 0.8 m from their base, with the ring tool 0.9
# The default for a cell (vg-drake controller / robot-sim): the default scenario at 5 ms, gains stable there.
CELL_SCENARIO = "package://vg_drake/buzzwire/cell.yaml"


def _vector3(owner: str, name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{owner}.{name} must be three finite numbers, got {value!r}")
    return array


def read_points_csv(file: str) -> np.ndarray:
    """The ``x,y,z`` rows [m] of a CSV with a header line; raises ValueError naming the file and the row
    (1-based, the header is row 1) of the first line that is not three finite numbers."""
    points = []
    with open(resolve(file)) as stream:
        for row, line in enumerate(stream, start=1):
            if row == 1 or not line.strip():
                continue
            cells = line.strip().split(",")
            try:
                values = [float(cell) for cell in cells]
            except ValueError:
                values = []
            if len(values) != 3 or not all(math.isfinite(v) for v in values):
                raise ValueError(
                    f"wire.csv {file!r} row {row}: expected three numbers x,y,z, got {line.strip()!r}"
                )
            points.append(values)
    return np.array(points, dtype=float).reshape(-1, 3)


@dataclass
class WireConfig:
    """The wire and the ring.

    Attributes:
        csv: points of the wire in its frame F [m] (``x,y,z`` columns, z = 0), file or package URL.
        start_W: where F's origin, the wire's start p_0, sits in W [m].
        yaw_rad: F's x axis is W x (made perpendicular to ``normal_W``; W y if they are parallel) turned by
            this about ``normal_W``; F z is ``normal_W`` [rad].
        normal_W: the wire plane's normal in W (unit length after normalization).
        stem_direction_W: the ring frame's z axis on the wire (its stem), perpendicular to the tangent.
        wire_radius_m: radius of the wire [m].
        ring_inner_radius_m: inner radius of the ring [m]; the clearance is ring - wire.
        num_kernels: RBF kernels of the path (Eq. 32).
    """

    csv: str = "package://vg_drake/buzzwire/wire_default.csv"
    start_W: list[float] = field(default_factory=lambda: [0.55, -0.2, 0.35])
    yaw_rad: float = math.pi / 2
    normal_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    stem_direction_W: list[float] = field(default_factory=lambda: [0.0, 0.0, -1.0])
    wire_radius_m: float = 0.0015
    ring_inner_radius_m: float = 0.008
    num_kernels: int = 40

    def validate(self) -> None:
        if not resolve(self.csv).is_file():
            raise ValueError(f"wire.csv {self.csv!r} is not a file")
        read_points_csv(self.csv)
        _vector3("wire", "start_W", self.start_W)
        normal = _vector3("wire", "normal_W", self.normal_W)
        _vector3("wire", "stem_direction_W", self.stem_direction_W)
        if np.linalg.norm(normal) < 1e-9:
            raise ValueError(f"wire.normal_W must not be zero, got {self.normal_W!r}")
        if not math.isfinite(self.yaw_rad):
            raise ValueError(f"wire.yaw_rad must be finite, got {self.yaw_rad!r}")
        require_positive_numbers(self, "wire", "wire_radius_m", "ring_inner_radius_m")
        if self.clearance_m() <= 0:
            raise ValueError(
                f"wire clearance must be positive: ring_inner_radius_m={self.ring_inner_radius_m!r} "
                f"<= wire_radius_m={self.wire_radius_m!r}"
            )
        if not (isinstance(self.num_kernels, int) and self.num_kernels >= 3):
            raise ValueError(f"wire.num_kernels must be an integer >= 3, got {self.num_kernels!r}")
        _check_fit(self)

    def points_W(self) -> np.ndarray:
        """The wire's points in W [m], checked: enough for its kernels, no point repeating the one before
        (each named by its CSV row), all within the arms' reach of their base at W's origin (a wire in
        millimetres is far beyond it)."""
        points_F = read_points_csv(self.csv)
        if len(points_F) < self.num_kernels + 2 * END_KERNELS:
            raise ValueError(
                f"wire.csv {self.csv!r} has {len(points_F)} points, too few for "
                f"num_kernels={self.num_kernels} (at least {self.num_kernels + 2 * END_KERNELS})"
            )
        steps = np.linalg.norm(np.diff(points_F, axis=0), axis=1)
        if np.any(steps < 1e-9):
            row = int(np.argmax(steps < 1e-9)) + 3  # (the header is row 1, the first point row 2)
            raise ValueError(f"wire.csv {self.csv!r} row {row} repeats the point of row {row - 1}")
        X_WF = self.X_WF()
        points_W = (X_WF.rotation().matrix() @ points_F.T).T + X_WF.translation()
        farthest = float(np.linalg.norm(points_W, axis=1).max())
        if farthest > WIRE_REACH_M:
            raise ValueError(
                f"wire.csv {self.csv!r}: the wire reaches {farthest:.3g} m from the arm's base (W's origin), "
                f"beyond the {WIRE_REACH_M:g} m the arms reach: its points must be in metres, the wire near "
                "wire.start_W"
            )
        return points_W

    def clearance_m(self) -> float:
        """How far the ring centre may leave the wire's axis before they touch [m]."""
        return self.ring_inner_radius_m - self.wire_radius_m

    def X_WF(self) -> RigidTransform:
        """The wire frame F in W."""
        z = np.asarray(self.normal_W, dtype=float)
        z = z / np.linalg.norm(z)
        reference = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x0 = reference - (reference @ z) * z
        x0 /= np.linalg.norm(x0)
        R_plane = RotationMatrix(np.column_stack([x0, np.cross(z, x0), z]))
        R_WF = R_plane.multiply(RotationMatrix.MakeZRotation(self.yaw_rad))
        return RigidTransform(R_WF, np.asarray(self.start_W, dtype=float))

    def make_path(self) -> RbfPath:
        """The wire as an RbfPath in W, with the ring frame as its orientation."""
        points_W = self.points_W()
        quaternions = tangent_frame_quaternions(points_W, self.stem_direction_W)
        return RbfPath.fit(points_W, quaternions, num_kernels=self.num_kernels)


def _check_fit(wire: "WireConfig") -> None:
    """Fits the wire's path once per wire (its CSV's content and the fields that place and fit it), so a
    wire that cannot be fitted fails validation naming its CSV; a study's runs on one wire fit it once."""
    signature = (
        resolve(wire.csv).read_bytes(),
        tuple(wire.start_W),
        tuple(wire.normal_W),
        tuple(wire.stem_direction_W),
        wire.yaw_rad,
        wire.num_kernels,
    )
    if signature in _FITTED:
        return
    wire.points_W()
    try:
        wire.make_path()
    except ValueError as error:
        raise ValueError(f"wire.csv {wire.csv!r} cannot be fitted as a path: {error}") from None
    _FITTED.add(signature)


_FITTED: set = set()


@dataclass
class ZoneConfig:
    """The Buzz-Wire zones (Sec. 4) and how the guide switches between them.

    Attributes:
        approach_distance_m: zone B is within this of p_0, and p_A = p_0 - this * t_0 (paper: 0.02 m).
        hysteresis_m: a zone boundary is crossed only this far past it, both ways [m].
        blend_time_s: after a switch the old command fades into the new one over this time [s] (at most:
            see ``switch_energy_max_J``).
        switch_energy_max_J: the capacity of the energy tank the blends draw on [J]: the zone switches put
            into the guide springs no more than the virtual damping has dissipated plus this (see
            GuideSelector).
        orientation_gain_rad_per_m: k_phi of zone A's orientation dead-zones, d = k_phi |p_d - p| [rad/m].
        roll_gain_rad_per_m: k_alpha of the on-wire roll dead-zone, a = k_alpha s [rad/m].
        approach_stiffness: zone B's K = this * diag(0, 1, 1, 1, 1, 1) [N/m, N m/rad] (paper: 100).
        wall_stiffness: the zone-A wall's spring [N/m].
        approach_damping_towards / approach_damping_away: zone A's damping along the direction to p_A
            (Eq. 50: b1 towards, b2 away) [N s/m]; across it the admittance damping holds.
        on_wire_force_limit_N: on the wire (zone C) each component of the admitted force along the wire
            frame's axes is bounded to this [N] (``GuideCommand.force_limit``), so that no push, a hand's or
            a faulty sensor's, holds the ring farther than this / K from the wire's axis (nor past its far
            end, where the tangent is held too); ``.inf`` for the paper's law, which a push of K times the
            clearance takes off the wire. Must leave the ring within its clearance:
            ``on_wire_force_limit_N / admittance.stiffness < ring_inner_radius_m - wire_radius_m``. The
            default, 5 N, is D times the 0.25 m/s path-speed bound: no faster push along the wire is of use.
        on_wire_torque_limit_N_m: the same for the admitted torque [N m] (a force at the sensor is a
            torque at the ring: 100 N of drift 10 cm away would wind the arm to its joint limits); the
            Buzz-Wire hand steers the ring's position only. ``.inf`` for the paper's law.
        on_wire_path_speed_limit: on the wire the ring's own path rate is held to the local Eq. 42 bound
            (``GuideCommand.path_speed_limit``: the bound the proxy keeps, at the ring's own projection in
            both modes), not only the proxy's; False for the paper's law, where only the proxy is bounded
            and the hand can push the ring past it.
    """

    approach_distance_m: float = 0.02
    hysteresis_m: float = 0.003
    blend_time_s: float = 0.15
    switch_energy_max_J: float = 0.005
    orientation_gain_rad_per_m: float = 5.0
    roll_gain_rad_per_m: float = 2.0
    approach_stiffness: float = 100.0
    wall_stiffness: float = 2000.0
    approach_damping_towards: float = 14.0
    approach_damping_away: float = 30.0
    on_wire_force_limit_N: float = 5.0
    on_wire_torque_limit_N_m: float = 0.5
    on_wire_path_speed_limit: bool = True

    def validate(self) -> None:
        require_positive_numbers(
            self,
            "zones",
            "approach_distance_m",
            "blend_time_s",
            "switch_energy_max_J",
            "orientation_gain_rad_per_m",
            "roll_gain_rad_per_m",
            "approach_stiffness",
            "wall_stiffness",
            "approach_damping_towards",
            "approach_damping_away",
        )
        if not (0 <= self.hysteresis_m < self.approach_distance_m):
            raise ValueError(
                f"zones.hysteresis_m must be in [0, approach_distance_m), got {self.hysteresis_m!r}"
            )
        for name in ("on_wire_force_limit_N", "on_wire_torque_limit_N_m"):
            limit = getattr(self, name)
            if not (isinstance(limit, int | float) and not isinstance(limit, bool) and limit > 0):
                raise ValueError(f"zones.{name} must be positive (.inf: none), got {limit!r}")
        if not isinstance(self.on_wire_path_speed_limit, bool):
            raise ValueError(
                f"zones.on_wire_path_speed_limit must be true or false, got {self.on_wire_path_speed_limit!r}"
            )


@dataclass
class BuzzWireOperatorConfig(OperatorConfig):
    """The simulated operator (:class:`vg_drake.human.config.OperatorConfig`) and where it starts.

    Attributes:
        start_offset_m: where the operator starts the ring, from p_A, along the plane normal (towards the
            arm) and towards the arm's base [m].
    """

    start_offset_m: list[float] = field(default_factory=lambda: [0.06, 0.05])

    def validate(self, owner: str = "operator") -> None:
        super().validate(owner)
        if len(self.start_offset_m) != 2 or not np.all(np.isfinite(self.start_offset_m)):
            raise ValueError(
                f"{owner}.start_offset_m must be two finite numbers, got {self.start_offset_m!r}"
            )


@dataclass
class BuzzWireScenario(TaskScenario):
    """One Buzz-Wire run: the framework's shared fields (:class:`~vg_drake.diagrams.TaskScenario`: guides,
    duration_s, arm, control_period_s, admittance, operator) and the wire, the zones and the cell's driver.

    Attributes:
        guides: "none" (free motion; the ring's orientation kept along the wire), "admittance" (zones A, B,
            C with the on-wire task-frame guide) or "proxy" (zones A, B and the path proxy on the wire).
        control_period_s: on a cell, the arm's status period: ``vg-drake robot-sim`` publishes at it,
            ``vg-drake controller`` runs at it.
        wire, zones, operator, driver: see their classes (driver: only the LCM commands).
    """

    GUIDE_MODES: ClassVar[tuple[str, ...]] = GUIDE_MODES

    guides: str = "proxy"
    operator: BuzzWireOperatorConfig = field(default_factory=BuzzWireOperatorConfig)
    wire: WireConfig = field(default_factory=WireConfig)
    zones: ZoneConfig = field(default_factory=ZoneConfig)
    driver: DriverConfig = field(default_factory=DriverConfig)

    def validate(self) -> None:
        """Raises ValueError naming the first bad field and its value."""
        super().validate()
        self.wire.validate()
        self.zones.validate()
        self._check_on_wire_force_limit()
        self.driver.validate()
        self.driver.check_period(self.control_period_s)

    def _check_on_wire_force_limit(self) -> None:
        limit, stiffness = self.zones.on_wire_force_limit_N, self.admittance.stiffness
        clearance = self.wire.clearance_m()
        if math.isfinite(limit) and limit / stiffness >= clearance:
            raise ValueError(
                f"zones.on_wire_force_limit_N={limit!r} lets the on-wire guide (K = admittance.stiffness = "
                f"{stiffness!r} N/m) hold the ring {1e3 * limit / stiffness:.1f} mm off the wire, past its "
                f"{1e3 * clearance:.1f} mm clearance: lower it below {clearance * stiffness:.3g} N (.inf for "
                "the paper's unbounded law)"
            )


def load_scenario(file: str | None = None, **overrides) -> BuzzWireScenario:
    """Reads a scenario YAML as an overlay on the default scenario (the dataclasses' defaults, the paper's
    values) and validates it.

    ``file`` may give any subset of the fields; the rest keep the default's values. An unknown key is an
    error naming it. A relative ``wire.csv`` in the file is taken from the file's folder. ``overrides``
    replace top-level fields (``guides="none"``); :func:`vg_drake.scenarios.apply_setting` changes nested
    ones.
    """
    scenario = load_overlay(BuzzWireScenario, None, file, **overrides)
    csv = scenario.wire.csv
    if file is not None and not csv.startswith("package://") and not Path(csv).is_absolute():
        scenario.wire.csv = str((resolve(file).parent / csv).resolve())
    scenario.validate()
    return scenario
