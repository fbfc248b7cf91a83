"""AdmittanceVirtualRobot: step responses against the closed forms of Eq. 13, 17 and 20, rotated task
frames, singularities, joint limits, fail-safe behaviour and bad input."""

import logging

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.robot import models
from vg_drake.robot.kinematics import damped_inverse
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

from .conftest import lwr4_jacobian, simulate_virtual_robot

Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
M, D, K = 1.0, 20.0, 200.0  # kg, N s/m, N/m: K/D = 10 1/s, so 1 kHz sampling is fine against 1 %
ROT_D, ROT_K = 2.0, 50.0  # N m s/rad, N m/rad


def tool_pose(q) -> RigidTransform:
    return models.tool_pose("lwr4", q)


def command_at(X_WD, mass=None, damping=None, stiffness=None, **kwargs) -> GuideCommand:
    return GuideCommand(
        X_WD=X_WD,
        mass=mass or AxisGains(M, 0.05),
        damping=damping or AxisGains(D, ROT_D),
        stiffness=stiffness or AxisGains(K, ROT_K),
        **kwargs,
    )


def run(config, command, wrench_W, duration, q0=Q0, samples=50):
    """Simulates the virtual robot under a constant wrench; returns times, poses, desired states, robot."""
    result = simulate_virtual_robot(config, command, wrench_W, duration, q0=q0, samples=samples)
    return result.times, result.poses, result.states, result.robot


def second_order_step(m, b, k, force, t):
    """x(t) of m x'' + b x' + k x = force from rest, by the roots of m s^2 + b s + k."""
    roots = np.roots([m, b, k]).astype(complex)
    if np.isclose(roots[0], roots[1]):
        r = roots[0].real
        return (force / k * (1 - np.exp(r * t) + r * t * np.exp(r * t))).real
    r1, r2 = roots
    return (force / k * (1 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2))).real


def first_order_step(d, k, force, t):
    return force / k * (1 - np.exp(-k * t / d))


# The law's own step responses: the joint-acceleration bound (a safety limit a force step reaches; tested
# in tests/test_faults.py) is off.
LAW = {"wrench_frame": "world", "joint_acceleration_limit": [np.inf] * 7}
CONFIGS = {
    "velocity-continuous": VirtualRobotConfig(level="velocity", time_step=0.0, **LAW),
    "velocity-1kHz": VirtualRobotConfig(level="velocity", time_step=0.001, **LAW),
}


def test_ports_and_sizes():
    """Named ports with the documented sizes; desired_state starts at q0 with zero velocity."""
    robot = AdmittanceVirtualRobot(q0=Q0, command=command_at(tool_pose(Q0)))
    assert robot.GetInputPort("measured_wrench").size() == 6
    robot.GetInputPort("guide_command")
    assert robot.GetOutputPort("desired_state").size() == 14
    assert robot.GetOutputPort("V_WV").size() == 6
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    np.testing.assert_allclose(robot.GetOutputPort("desired_state").Eval(context), np.r_[Q0, np.zeros(7)])
    np.testing.assert_allclose(
        robot.GetOutputPort("X_WV").Eval(context).GetAsMatrix4(), tool_pose(Q0).GetAsMatrix4()
    )


def test_jacobian_inverse_output_is_the_damped_inverse_at_the_virtual_configuration():
    """J_pinv (the path proxy's Eq. 41 input) is J^# of the tool Jacobian at q_v, computed independently
    here from the station-side Jacobian helper; far from singularities that is the pseudo-inverse."""
    robot = AdmittanceVirtualRobot(q0=Q0, command=command_at(tool_pose(Q0)))
    context = robot.CreateDefaultContext()
    J_pinv = robot.GetOutputPort("J_pinv").Eval(context).reshape(7, 6)
    J = lwr4_jacobian(Q0)
    np.testing.assert_allclose(J_pinv, damped_inverse(J).pinv, atol=1e-12)
    np.testing.assert_allclose(J_pinv, np.linalg.pinv(J), atol=1e-9)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_velocity_level_step_is_first_order(name):
    """Eq. 17: a 10 N step along W x gives x(t) = F/K (1 - exp(-K t / D)) within 1 % of F/K, sampled
    along the whole response; the other axes do not move (< 0.1 % of F/K, < 1e-4 rad)."""
    X0 = tool_pose(Q0)
    F = 10.0
    times, poses, _, _ = run(CONFIGS[name], command_at(X0), [0, 0, 0, F, 0, 0], duration=0.5)
    displacement = np.array([X.translation() - X0.translation() for X in poses])
    np.testing.assert_allclose(displacement[:, 0], first_order_step(D, K, F, times), atol=0.01 * F / K)
    assert np.max(np.abs(displacement[:, 1:])) < 1e-3 * F / K
    for X in poses:
        assert X.rotation().multiply(X0.rotation().inverse()).ToAngleAxis().angle() < 1e-4


def test_velocity_level_with_force_filter_follows_eq_20():
    """Eq. 20: with the force filter, M x'' + (D + M K / D) x' + K x = F within 1 % of F/K."""
    X0 = tool_pose(Q0)
    F = 10.0
    config = VirtualRobotConfig(level="velocity", time_step=0.0, force_filter=True, wrench_frame="world")
    times, poses, _, _ = run(config, command_at(X0), [0, 0, 0, 0, F, 0], duration=0.6)
    y = np.array([X.translation()[1] - X0.translation()[1] for X in poses])
    expected = second_order_step(M, D + M * K / D, K, F, times)
    np.testing.assert_allclose(y, expected, atol=0.01 * F / K)
    # The filter is really acting: the unfiltered first-order response differs by far more than 1 %.
    assert np.max(np.abs(first_order_step(D, K, F, times) - expected)) > 0.1 * F / K


@pytest.mark.parametrize("time_step", [0.0, 0.001])
def test_acceleration_level_step_is_second_order(time_step):
    """Eq. 13: at the acceleration level a step along W z gives M z'' + D z' + K z = F within 1 % of F/K."""
    X0 = tool_pose(Q0)
    F = -8.0
    config = VirtualRobotConfig(level="acceleration", time_step=time_step, wrench_frame="world")
    times, poses, _, _ = run(config, command_at(X0), [0, 0, 0, 0, 0, F], duration=0.8)
    z = np.array([X.translation()[2] - X0.translation()[2] for X in poses])
    np.testing.assert_allclose(z, second_order_step(M, D, K, F, times), atol=0.01 * abs(F / K))
    lateral = np.array([X.translation()[:2] - X0.translation()[:2] for X in poses])
    assert np.max(np.abs(lateral)) < 1e-3 * abs(F / K)


def test_rotational_step_is_first_order_about_the_torque_axis():
    """The rotational analogue of Eq. 17: a torque about W z turns the tool by tau/K_r (1 - exp(-K_r t/D_r))
    about W z only, while its position holds."""
    X0 = tool_pose(Q0)
    tau = 0.5
    times, poses, _, _ = run(CONFIGS["velocity-continuous"], command_at(X0), [0, 0, tau, 0, 0, 0], 0.4)
    for t, X in zip(times, poses, strict=True):
        angle_axis = X.rotation().multiply(X0.rotation().inverse()).ToAngleAxis()
        rotation_vector = angle_axis.angle() * angle_axis.axis()
        expected = first_order_step(ROT_D, ROT_K, tau, t)
        np.testing.assert_allclose(rotation_vector, [0, 0, expected], atol=0.01 * tau / ROT_K)
        np.testing.assert_allclose(X.translation(), X0.translation(), atol=1e-5)


def test_anisotropic_damping_acts_along_rotated_task_axes():
    """With R_p = Rz(30 deg), D = (10, 40, 20) N s/m and K = 0 on positions, a push F in W moves the tool
    at the constant velocity R_p D^-1 R_p^T F (not along F)."""
    X0 = tool_pose(Q0)
    R_p = RotationMatrix.MakeZRotation(np.radians(30.0))
    damping = AxisGains(translational=[10.0, 40.0, 20.0], rotational=ROT_D)
    command = command_at(X0, damping=damping, stiffness=AxisGains(0.0, ROT_K), R_WK_translation=R_p)
    F = np.array([2.0, 0.0, 0.0])  # 0.16 m/s: well below any joint speed limit
    times, poses, _, _ = run(CONFIGS["velocity-continuous"], command, np.r_[0, 0, 0, F], duration=0.2)
    velocity = R_p.matrix() @ np.diag(1 / damping.translational) @ R_p.matrix().T @ F
    for t, X in zip(times, poses, strict=True):
        np.testing.assert_allclose(X.translation() - X0.translation(), velocity * t, atol=1e-6)
    assert abs(velocity[1]) > 0.1 * np.linalg.norm(velocity)  # the rotation matters


def test_wrench_in_sensor_frame_equals_world_wrench():
    """The sensor-frame input F_S_S is mapped to F_T_W: the same push gives the same first command."""
    X0 = tool_pose(Q0)
    F_T_W = np.array([0.1, -0.2, 0.05, 5.0, 3.0, -4.0])
    R_WS = X0.rotation().matrix()  # S is parallel to T
    p_ST_S = np.array([0.0, 0.0, 0.1095])
    f_S = R_WS.T @ F_T_W[3:]
    F_S_S = np.r_[R_WS.T @ F_T_W[:3] + np.cross(p_ST_S, f_S), f_S]
    velocities = []
    for frame, wrench in [("world", F_T_W), ("sensor", F_S_S)]:
        robot = AdmittanceVirtualRobot(
            VirtualRobotConfig(time_step=0.0, wrench_frame=frame), q0=Q0, command=command_at(X0)
        )
        context = robot.CreateDefaultContext()
        robot.GetInputPort("measured_wrench").FixValue(context, wrench)
        velocities.append(robot.GetOutputPort("V_WV").Eval(context).copy())
    np.testing.assert_allclose(velocities[1], velocities[0], atol=1e-12)
    np.testing.assert_allclose(velocities[0], np.r_[F_T_W[:3] / ROT_D, F_T_W[3:] / D], rtol=1e-9)


def test_push_through_singularity_stays_bounded():
    """Pulling the tool outwards to full stretch (a boundary singularity): every commanded joint speed stays
    within its limit, nothing is NaN, and the tool stays within the arm's reach."""
    q_near_stretch = np.array([0.0, 0.3, 0.0, -0.25, 0.0, -0.05, 0.0])
    X0 = tool_pose(q_near_stretch)
    pull = X0.translation() - np.array([0, 0, 0.3105])
    pull = 60.0 * pull / np.linalg.norm(pull)
    config = VirtualRobotConfig(level="velocity", time_step=0.001, wrench_frame="world")
    command = command_at(X0, stiffness=AxisGains(0.0, ROT_K))
    _, poses, states, robot = run(config, command, np.r_[0, 0, 0, pull], duration=2.0, q0=q_near_stretch)
    assert np.all(np.isfinite(states))
    speeds = np.abs(states[7:])
    assert np.all(speeds <= robot.joint_limits.speed[:, None] + 1e-9)
    reach = 0.400 + 0.390 + 0.078 + 0.1095
    for X in poses:
        assert np.linalg.norm(X.translation() - [0, 0, 0.3105]) <= reach + 1e-6
    # It did reach the singular stretch: the elbow is (almost) straight.
    assert abs(states[3, -1]) < 0.05


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_commands_never_exceed_speed_or_position_limits(level):
    """A huge push drives joints against their limits: speeds never exceed the (1 rad/s) bound and
    positions never leave [lower, upper]."""
    config = VirtualRobotConfig(
        level=level, time_step=0.001, wrench_frame="world", joint_speed_limit=[1.0] * 7
    )
    X0 = tool_pose(Q0)
    command = command_at(X0, stiffness=AxisGains(0.0, 0.0), damping=AxisGains(2.0, 0.05))
    _, _, states, robot = run(config, command, [3.0, 0, 2.0, 0, 400.0, -300.0], duration=3.0)
    assert np.all(np.abs(states[7:]) <= 1.0 + 1e-9)
    limits = robot.joint_limits
    assert np.all(states[:7] >= limits.lower[:, None] - 1e-9)
    assert np.all(states[:7] <= limits.upper[:, None] + 1e-9)
    assert np.max(np.abs(states[7:])) > 0.99  # the bound was reached, so it was tested


def test_non_finite_wrench_holds_and_warns(caplog):
    """A NaN wrench commands zero joint velocity and logs a warning naming the cause."""
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(time_step=0.0), q0=Q0, command=command_at(tool_pose(Q0))
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.full(6, np.nan))
    with caplog.at_level(logging.WARNING):
        state = robot.GetOutputPort("desired_state").Eval(context)
    np.testing.assert_array_equal(state[7:], np.zeros(7))
    assert "not finite" in caplog.text


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(mass=AxisGains(0.0, 0.1)), "mass must be positive"),
        (dict(mass=AxisGains(-1.0, 0.1)), "mass must be positive"),
        (dict(damping=AxisGains(-1.0, 1.0)), "damping must be non-negative"),
        (dict(stiffness=AxisGains([1.0, -2.0, 1.0], 1.0)), "stiffness must be non-negative"),
        (
            dict(R_WK_translation=np.diag([1.0, 1.0, 2.0])),
            "R_WK_translation must be a proper rotation",
        ),
    ],
)
def test_bad_guide_command_is_rejected(kwargs, message):
    """Bad gains or task rotations raise ValueError naming the field and showing the value."""
    with pytest.raises(ValueError, match=message):
        command_at(RigidTransform(), **kwargs)


@pytest.mark.parametrize(
    "make, message",
    [
        (
            lambda: AxisGains([1.0, 2.0], 1.0),
            r"translational must be three finite numbers, got \[1.0, 2.0\]",
        ),
        (lambda: AxisGains(np.nan, 1.0), "translational must be three finite numbers, got nan"),
        (lambda: GuideCommand(X_WD=RigidTransform([np.nan, 0, 0])), "X_WD must be a finite"),
    ],
)
def test_bad_gain_values_are_rejected(make, message):
    """Wrong sizes and non-finite values raise ValueError showing the value."""
    with pytest.raises(ValueError, match=message):
        make()


@pytest.mark.parametrize(
    "config, kwargs, message",
    [
        (VirtualRobotConfig(level="jerk"), {}, "level must be one of .*'jerk'"),
        (VirtualRobotConfig(arm="ur5"), {}, "arm must be one of .*'ur5'"),
        (VirtualRobotConfig(time_step=-0.001), {}, "time_step must be >= 0, got -0.001"),
        (VirtualRobotConfig(level="acceleration", force_filter=True), {}, "velocity level only"),
        (
            VirtualRobotConfig(joint_speed_limit=[1.0] * 6),
            {},
            "joint_speed_limit must have 7 entries",
        ),
        (
            VirtualRobotConfig(time_step=0.01, joint_limit_gain=200.0),
            {},
            "joint_limit_gain \\* time_step",
        ),
        (VirtualRobotConfig(max_damping=0.0), {}, "max_damping must be positive, got 0.0"),
        (VirtualRobotConfig(wrench_frame="tool"), {}, "wrench_frame must be one of .*'tool'"),
        (VirtualRobotConfig(), {"q0": np.zeros(6)}, "q0 must be 7 finite joint positions"),
        (VirtualRobotConfig(), {"q0": np.r_[np.nan, np.zeros(6)]}, "q0 must be 7 finite"),
        (
            VirtualRobotConfig(),
            {"q0": np.r_[3.1, np.zeros(6)]},
            "q0 must lie within the joint limits",
        ),
        (VirtualRobotConfig(), {"command": "hold"}, "command must be a GuideCommand, got 'hold'"),
        (
            VirtualRobotConfig(),
            {"command": command_at(RigidTransform(), damping=AxisGains(0.0, 1.0))},
            "damping must be positive",
        ),
    ],
)
def test_bad_configuration_is_rejected(config, kwargs, message):
    """Each bad constructor argument raises ValueError naming the argument and the value."""
    arguments = {"q0": Q0, "command": command_at(RigidTransform())} | kwargs
    with pytest.raises(ValueError, match=message):
        AdmittanceVirtualRobot(config, **arguments)


def test_a_bad_input_command_is_rejected_after_good_ones():
    """The check of an input command is skipped only for the very gain objects that passed before: moved
    copies of a good command pass, a command with new, zero damping raises, naming the field."""
    X0 = tool_pose(Q0)
    good = command_at(X0)
    robot = AdmittanceVirtualRobot(VirtualRobotConfig(time_step=0.0), q0=Q0, command=good)
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    for dz in (0.0, 0.01):
        moved = good.moved(RigidTransform(X0.rotation(), X0.translation() + np.array([0.0, 0.0, dz])))
        robot.GetInputPort("guide_command").FixValue(context, moved)
        robot.GetOutputPort("V_WV").Eval(context)
    robot.GetInputPort("guide_command").FixValue(context, command_at(X0, damping=AxisGains(0.0, 1.0)))
    with pytest.raises(ValueError, match="damping must be positive"):
        robot.GetOutputPort("V_WV").Eval(context)


def test_guide_command_input_overrides_default():
    """A connected guide_command replaces the constructor's command (here: a shifted desired pose)."""
    X0 = tool_pose(Q0)
    robot = AdmittanceVirtualRobot(VirtualRobotConfig(time_step=0.0), q0=Q0, command=command_at(X0))
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    shifted = RigidTransform(X0.rotation(), X0.translation() + np.array([0.0, 0.0, 0.01]))
    robot.GetInputPort("guide_command").FixValue(context, command_at(shifted))
    # Eq. 15 with F = 0: v = D^-1 K e_x, so 0.01 m * K / D upward.
    np.testing.assert_allclose(
        robot.GetOutputPort("V_WV").Eval(context), [0, 0, 0, 0, 0, 0.01 * K / D], atol=1e-9
    )
