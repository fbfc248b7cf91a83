"""Shipped arm models: forward kinematics against an independent DH table, limits, offline loading."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from vg_drake.robot.models import ARM_URLS, add_arm_with_tool, models_dir

# Standard (distal) DH tables of the LWR/iiwa family: T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), a_i = 0.
ALPHA = np.array([-1, 1, 1, -1, -1, 1, 0]) * np.pi / 2
DH_D = {
    "lwr4": np.array([0.3105, 0.0, 0.400, 0.0, 0.390, 0.0, 0.078]),
    "iiwa14": np.array([0.360, 0.0, 0.420, 0.0, 0.400, 0.0, 0.126]),
}


def dh_frames(q: np.ndarray, d: np.ndarray) -> list[np.ndarray]:
    """Homogeneous transforms of DH frames 1..7 in the base frame."""
    frames, T = [], np.eye(4)
    for qi, di, ai in zip(q, d, ALPHA, strict=True):
        cq, sq, ca, sa = np.cos(qi), np.sin(qi), np.cos(ai), np.sin(ai)
        T = T @ np.array(
            [
                [cq, -sq * ca, sq * sa, 0.0],
                [sq, cq * ca, -cq * sa, 0.0],
                [0, sa, ca, di],
                [0, 0, 0, 1],
            ]
        )
        frames.append(T)
    return frames


@pytest.fixture(params=sorted(ARM_URLS))
def arm(request):
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, request.param)
    plant.Finalize()
    return request.param, plant, model


def test_models_resolve_offline():
    """The package folder holds package.xml and every model file the helper names."""
    root = models_dir()
    assert (root / "package.xml").is_file()
    for url in [*ARM_URLS.values(), "package://vg_drake/tools/ring_tool.urdf"]:
        assert (root / url.removeprefix("package://vg_drake/")).is_file()


def test_forward_kinematics_matches_dh_table(arm):
    """Flange pose and the wrist/elbow/shoulder centres equal the DH table's at random configurations."""
    name, plant, model = arm
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(7)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    for _ in range(20):
        q = rng.uniform(lower, upper)
        plant.SetPositions(context, q)
        frames = dh_frames(q, DH_D[name])
        X_WF = model.flange.CalcPoseInWorld(context)
        np.testing.assert_allclose(X_WF.GetAsMatrix4(), frames[6], atol=1e-12)
        for dh_index, link in [(0, "link_2"), (2, "link_4"), (4, "link_6")]:
            p = plant.GetFrameByName(link, model.arm).CalcPoseInWorld(context).translation()
            np.testing.assert_allclose(p, frames[dh_index][:3, 3], atol=1e-12)


def test_tool_frame_sits_at_ring_centre(arm):
    """T is 0.1095 m out along the flange z axis with axes parallel to S."""
    _, plant, model = arm
    context = plant.CreateDefaultContext()
    X_ST = model.tool_frame.CalcPose(context, model.sensor)
    np.testing.assert_allclose(X_ST.translation(), [0, 0, 0.1095], atol=1e-15)
    np.testing.assert_allclose(X_ST.rotation().matrix(), np.eye(3), atol=1e-15)


def test_limits_are_the_published_ones(arm):
    """Position, speed and torque limits equal the KUKA data sheets (deg, deg/s, N m)."""
    name, plant, _ = arm
    expected = {
        "lwr4": (
            [170, 120, 170, 120, 170, 120, 170],
            [110, 110, 128, 128, 204, 184, 184],
            [176, 176, 100, 100, 100, 38, 38],
        ),
        "iiwa14": (
            [170, 120, 170, 120, 170, 120, 175],
            [85, 85, 100, 75, 130, 135, 135],
            [320, 320, 176, 176, 110, 40, 40],
        ),
    }[name]
    np.testing.assert_allclose(np.degrees(plant.GetPositionUpperLimits()), expected[0], atol=1e-4)
    np.testing.assert_allclose(np.degrees(plant.GetPositionLowerLimits()), -np.array(expected[0]), atol=1e-4)
    np.testing.assert_allclose(np.degrees(plant.GetVelocityUpperLimits()), expected[1], atol=1e-4)
    np.testing.assert_allclose(plant.GetEffortUpperLimits(), expected[2])


def test_unknown_arm_is_rejected():
    """An unknown arm name raises ValueError naming the argument and the value."""
    with pytest.raises(ValueError, match=r"arm must be one of .*'ur5'"):
        add_arm_with_tool(MultibodyPlant(0.0), "ur5")
