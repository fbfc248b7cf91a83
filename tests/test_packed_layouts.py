"""Every packed array has one layout table (vg_drake.layout.Layout): offsets and slices from it, packing by
name with clear errors, the layouts' sizes what their producers write, and no kernel reading a settings
array by a literal index."""

import re
from pathlib import Path

import numpy as np
import pytest

from vg_drake.guides.packing import COMMAND, COMMAND_SIZE, REGION, REGION_SIZE
from vg_drake.guides.unified_law import LAW_SETTINGS, VIRTUAL_TOOL, pack_settings
from vg_drake.human.law import OPERATOR_SETTINGS, OPERATOR_STATE, SEEN
from vg_drake.layout import Layout
from vg_drake.paths.proxy_law import PROXY_SETTINGS, PROXY_STATE
from vg_drake.paths.rbf_path import POINT, POINT_SIZE, RbfPath
from vg_drake.robot.chain import TOOL_MOTION
from vg_drake.systems.path_proxy import PROXY_STATE_SIZE
from vg_drake.systems.virtual_robot import TOOL_F, TOOL_J_PINV, TOOL_P, virtual_tool_size

PACKAGE = Path(__file__).resolve().parents[1] / "vg_drake"


def test_a_layout_gives_offsets_slices_and_packs_by_name():
    """Offsets run end to end; a slice covers its field; pack puts each value where its field is."""
    layout = Layout("example", [("a", 1, "-"), ("b", 3, "m"), ("c", 2, "s")])
    assert (layout.offset("a"), layout.offset("b"), layout.offset("c"), layout.size) == (0, 1, 4, 6)
    assert layout.slice("b") == slice(1, 4)
    np.testing.assert_array_equal(layout.pack(c=[5, 6], a=1, b=[2, 3, 4]), [1, 2, 3, 4, 5, 6])
    assert "| 1 | `b` | 3 | m |" in layout.table()


@pytest.mark.parametrize(
    "values, message",
    [
        (dict(a=1, b=[2, 3, 4]), r"missing fields \['c'\]"),
        (dict(a=1, b=[2, 3, 4], c=[5, 6], d=7), r"unknown fields \['d'\]"),
        (dict(a=1, b=[2, 3], c=[5, 6]), "b must hold 3 numbers, got 2"),
    ],
)
def test_packing_refuses_missing_unknown_and_mis_sized_fields(values, message):
    layout = Layout("example", [("a", 1, "-"), ("b", 3, "m"), ("c", 2, "s")])
    with pytest.raises(ValueError, match=message):
        layout.pack(**values)


def test_a_layout_names_each_field_once():
    with pytest.raises(ValueError, match="names field 'a' twice"):
        Layout("example", [("a", 1, "-"), ("a", 2, "-")])


def test_the_layouts_are_the_sizes_their_producers_write():
    """The path point, the proxy state, the virtual tool, the settings and the command are the sizes the
    kernels and systems use (a packed path point of a fitted circle has its rotation where POINT says)."""
    assert (POINT_SIZE, PROXY_STATE_SIZE, PROXY_STATE.size) == (POINT.size, 25, 25)
    assert virtual_tool_size(7) == VIRTUAL_TOOL.size + 42 and TOOL_J_PINV == slice(VIRTUAL_TOOL.size, None)
    assert TOOL_P == TOOL_MOTION.slice("p_WT") and TOOL_F == slice(18, 24)
    assert (COMMAND.size, REGION.size) == (COMMAND_SIZE, REGION_SIZE)
    assert (PROXY_SETTINGS.size, OPERATOR_SETTINGS.size, OPERATOR_STATE.size, SEEN.size) == (11, 15, 17, 9)
    settings = pack_settings(
        acceleration_level=True,
        continuous=False,
        force_filter=True,
        naive_redundancy=False,
        time_step=0.001,
        braking_time=0.05,
        singular_value_threshold=0.05,
        max_damping=0.05,
        self_motion_damping=1.0,
        joint_limit_gain=10.0,
        plausible_force=1000.0,
        plausible_torque=100.0,
        wrench_in_sensor_frame=True,
    )
    assert (
        settings.shape == (LAW_SETTINGS.size,) and settings[LAW_SETTINGS.offset("plausible_torque")] == 100.0
    )
    angle = np.linspace(0.0, np.pi, 200)
    circle = RbfPath.fit(np.column_stack([np.cos(angle), np.sin(angle), 0 * angle]), num_kernels=20)
    packed = circle.packed_point(0.5, np.empty(POINT_SIZE))
    np.testing.assert_allclose(
        packed[POINT.slice("R_WP")].reshape(3, 3), circle.point(0.5).X_WP.rotation().matrix()
    )
    np.testing.assert_allclose(packed[POINT.slice("p_WP")], circle.point(0.5).X_WP.translation())


def test_no_module_reads_a_settings_array_by_a_literal_index():
    """``settings[3]`` is what a layout table replaces: no source of the package has one."""
    offenders = [
        f"{path.relative_to(PACKAGE)}:{number}"
        for path in PACKAGE.rglob("*.py")
        for number, line in enumerate(path.read_text().splitlines(), start=1)
        if re.search(r"settings\[\d", line)
    ]
    assert not offenders, offenders


def test_a_packed_command_unpacks_to_a_command_that_packs_the_same():
    """unpack_command is pack_command's inverse on commands with every kind of field: damping on both sides
    (Eq. 50), a wall with its own origin, an orientation dead-zone with distance gains (Eq. 52), selection,
    a null-space task, a moving desired motion; the unpacked command's fields are the original's."""
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

    from vg_drake.guides import approach_guide, pack_command, plane_wall
    from vg_drake.guides.command import AxisGains, DeadZoneRegion
    from vg_drake.guides.packing import unpack_command

    wall = plane_wall(np.array([0.5, 0.0, 0.3]), np.array([0.0, 0.0, -1.0]), stiffness=3000.0)
    slab = DeadZoneRegion(
        stiffness_upper=AxisGains([0.0, 10.0, 0.0], 1.0),
        stiffness_lower=AxisGains([0.0, 20.0, 0.0], 0.0),
        origin_W=np.array([0.4, 0.1, 0.2]),
    )
    X_WD = RigidTransform(RotationMatrix.MakeXRotation(0.3), [0.5, -0.1, 0.35])
    command = approach_guide(
        X_WD,
        damping_towards=10.0,
        damping_across=20.0,
        damping_away=40.0,
        rotational_damping=2.0,
        mass=AxisGains(0.05, 0.005),
        orientation_stiffness=50.0,
        orientation_gain_rad_per_m=5.0,
        q_opt=np.linspace(-0.5, 0.5, 7),
        regions=(wall, slab),
    ).moved(X_WD, SpatialVelocity([0.1, 0, 0, 0, 0.02, 0]), SpatialAcceleration([0, 0, 0.3, 0.1, 0, 0]))
    packed = pack_command(command)
    unpacked = unpack_command(packed, 7)
    np.testing.assert_array_equal(pack_command(unpacked), packed)
    np.testing.assert_array_equal(unpacked.null_space.q_opt, command.null_space.q_opt)
    np.testing.assert_array_equal(unpacked.damping_negative.vector(), command.damping_negative.vector())
    np.testing.assert_array_equal(unpacked.regions[1].origin_W, slab.origin_W)
    np.testing.assert_array_equal(unpacked.regions[2].distance_gain.vector(), [5.0, 5.0, 5.0, 0, 0, 0])
    assert unpacked.selection == command.selection and len(unpacked.regions) == 3
    np.testing.assert_array_equal(unpacked.virtual_force_scaling.vector(), command.damping.vector())
