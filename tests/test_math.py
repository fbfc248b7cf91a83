"""Pure math: SE(3) errors, wrench shifts, the damped inverse, joint-limit bounds, the admittance laws,
the force filter and the tool-load wrench; against Drake, closed forms and finite differences."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialForce

from vg_drake.guides.admittance import (
    acceleration_level_command,
    force_filter_rate,
    force_filter_step,
    velocity_level_command,
)
from vg_drake.robot.kinematics import JointLimits, damped_inverse
from vg_drake.robot.spatial import (
    block_rotation,
    pose_error,
    rotation_error,
    rotation_matrix_log,
    shift_wrench,
)
from vg_drake.robot.tool_load import ToolInertia, tool_load_wrench_S

RNG = np.random.default_rng(3)


def random_rotation() -> RotationMatrix:
    q = RNG.normal(size=4)
    return RotationMatrix(
        AngleAxis(2 * np.arccos(min(1.0, abs(q[0]) / np.linalg.norm(q))), q[1:] / np.linalg.norm(q[1:]))
    )


def test_rotation_error_is_the_rotation_vector_from_b_to_d():
    """2 log(Q_d Q^-1) equals angle*axis of R_d R^T (Drake's AngleAxis), for random pairs."""
    for _ in range(50):
        R_WB, R_WD = random_rotation(), random_rotation()
        angle_axis = R_WD.multiply(R_WB.inverse()).ToAngleAxis()
        np.testing.assert_allclose(
            rotation_error(R_WD, R_WB), angle_axis.angle() * angle_axis.axis(), atol=1e-9
        )


@pytest.mark.parametrize("angle", [1e-7, 0.3, 2.0, np.pi - 1e-3, np.pi - 1e-9, np.pi])
@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, -2, 0.5]])
def test_rotation_matrix_log_on_every_branch(angle, axis):
    """The matrix log returns angle*axis (up to the sign ambiguity at pi) on all four Shepperd branches."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    R = RotationMatrix(AngleAxis(angle, axis)).matrix()
    vector = rotation_matrix_log(R)
    assert np.linalg.norm(vector) == pytest.approx(angle, abs=1e-9)
    if angle < np.pi - 1e-6:
        np.testing.assert_allclose(vector, angle * axis, atol=1e-9)
    else:
        np.testing.assert_allclose(np.abs(vector @ axis), angle, atol=1e-6)
    np.testing.assert_allclose(
        RotationMatrix(AngleAxis(np.linalg.norm(vector), vector / np.linalg.norm(vector))).matrix(),
        R,
        atol=1e-8,
    )


def test_rotation_error_takes_the_short_way_and_small_angles():
    """A 270 deg turn is reported as -90 deg; a 1e-9 rad turn is reported exactly."""
    R_270 = RotationMatrix.MakeZRotation(1.5 * np.pi)
    np.testing.assert_allclose(rotation_error(R_270, RotationMatrix()), [0, 0, -np.pi / 2], atol=1e-12)
    R_tiny = RotationMatrix.MakeXRotation(1e-9)
    np.testing.assert_allclose(rotation_error(R_tiny, RotationMatrix()), [1e-9, 0, 0], rtol=1e-6)


def test_rotation_error_derivative_is_angular_velocity_error():
    """Finite differences: d/dt e_rot = -w for a body turning at w away from a fixed goal (at e = 0)."""
    w = np.array([0.3, -0.7, 0.2])
    R_WD = random_rotation()
    h = 1e-6

    def error_at(t):
        return rotation_error(
            R_WD,
            RotationMatrix(AngleAxis(np.linalg.norm(w) * t, w / np.linalg.norm(w))).multiply(R_WD),
        )

    np.testing.assert_allclose((error_at(h) - error_at(-h)) / (2 * h), -w, atol=1e-6)


def test_pose_error_is_drake_ordered():
    """e_x = [rotation error; p_d - p]."""
    X_WB = RigidTransform(RotationMatrix.MakeYRotation(0.2), [0.1, 0.2, 0.3])
    X_WD = RigidTransform(RotationMatrix(), [0.4, 0.2, 0.0])
    np.testing.assert_allclose(pose_error(X_WD, X_WB), [0, -0.2, 0, 0.3, 0.0, -0.3], atol=1e-12)


def test_shift_wrench_matches_drake():
    """shift_wrench equals SpatialForce.Shift."""
    F = RNG.normal(size=6)
    p = RNG.normal(size=3)
    np.testing.assert_allclose(shift_wrench(F, p), SpatialForce(F).Shift(p).get_coeffs(), atol=1e-14)


def test_block_rotation_layout():
    """R_t = diag(R_o, R_p) in Drake order."""
    R_o, R_p = random_rotation().matrix(), random_rotation().matrix()
    R_t = block_rotation(R_o, R_p)
    np.testing.assert_array_equal(R_t[:3, :3], R_o)
    np.testing.assert_array_equal(R_t[3:, 3:], R_p)
    np.testing.assert_array_equal(R_t[:3, 3:], np.zeros((3, 3)))


def test_damped_inverse_is_exact_away_from_singularities():
    """Above the threshold the inverse is Moore-Penrose and N projects onto the null space of J."""
    J = RNG.normal(size=(6, 7))
    inverse = damped_inverse(J, singular_value_threshold=1e-3)
    assert np.min(np.linalg.svd(J, compute_uv=False)) > 1e-3 and not inverse.damped
    np.testing.assert_allclose(inverse.pinv, np.linalg.pinv(J), atol=1e-10)
    np.testing.assert_allclose(J @ inverse.null_space(), np.zeros((6, 7)), atol=1e-10)
    N = inverse.null_space()
    np.testing.assert_allclose(N @ N, N, atol=1e-10)


def test_damped_inverse_just_above_the_threshold_is_moore_penrose():
    """sigma_min 0.1 % above the threshold (the Cholesky path's worst conditioning): still J's pseudo-inverse,
    to 1e-10, and undamped; 0.1 % below it the SVD path damps."""
    U, s, Vt = np.linalg.svd(RNG.normal(size=(6, 7)))
    for factor, damped in ((1.001, False), (0.999, True)):
        s_mod = s.copy()
        s_mod[-1] = 0.05 * factor
        J = (U * s_mod) @ Vt[:6]
        inverse = damped_inverse(J, singular_value_threshold=0.05, max_damping=0.05)
        assert inverse.damped == damped
        if not damped:
            np.testing.assert_allclose(inverse.pinv, np.linalg.pinv(J), atol=1e-10)


def test_damped_inverse_is_bounded_at_singularities():
    """Rank-deficient and nearly singular J: |J^#| <= 1 / (2 max_damping), no blow-up."""
    J = RNG.normal(size=(6, 7))
    U, s, Vt = np.linalg.svd(J)
    for smallest in [0.0, 1e-9, 1e-4, 0.02]:
        s_mod = s.copy()
        s_mod[-1] = smallest
        J_near = (U * s_mod) @ Vt[:6]
        inverse = damped_inverse(J_near, singular_value_threshold=0.05, max_damping=0.05)
        assert np.linalg.norm(inverse.pinv, 2) <= 1 / (2 * 0.05) + 1e-9
        assert np.all(np.isfinite(inverse.pinv))


def test_damped_inverse_is_continuous_through_the_threshold():
    """The gain sigma / (sigma^2 + lambda^2) is continuous at the threshold: no jump when damping starts."""
    J = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 0.05])
    J = np.hstack([J, np.zeros((6, 1))])
    below = damped_inverse(J * np.r_[np.ones(5), 1 - 1e-9][:, None])
    above = damped_inverse(J * np.r_[np.ones(5), 1 + 1e-9][:, None])
    np.testing.assert_allclose(below.pinv, above.pinv, atol=1e-6)


LIMITS = JointLimits(lower=-np.ones(3), upper=np.ones(3), speed=np.array([1.0, 2.0, 0.5]), position_gain=10.0)


def test_limit_velocity_scales_uniformly_to_the_speed_limits():
    """An over-fast command is scaled as a whole: direction kept, the binding joint at its limit."""
    qdot = np.array([1.0, 1.0, 1.0])
    limited = LIMITS.limit_velocity(np.zeros(3), qdot)
    np.testing.assert_allclose(limited, qdot * 0.5)
    np.testing.assert_allclose(np.cross(limited, qdot), 0.0, atol=1e-15)


def test_limit_velocity_damps_the_approach_to_a_position_limit():
    """At 0.05 rad from the upper limit the speed towards it is capped at 10 * 0.05 = 0.5 rad/s, away from it
    not; stepping at 1 kHz never crosses the limit."""
    q = np.array([0.95, 0.0, 0.0])
    limited = LIMITS.limit_velocity(q, np.array([0.9, 0.0, 0.0]))
    np.testing.assert_allclose(limited, [0.5, 0.0, 0.0])
    np.testing.assert_allclose(LIMITS.limit_velocity(q, np.array([-0.9, 0, 0])), [-0.9, 0, 0])
    for _ in range(4000):  # 4 s: the slowest joint (0.5 rad/s) needs 2 s plus the damped approach
        q = q + 0.001 * LIMITS.limit_velocity(q, np.array([5.0, 5.0, 5.0]))
    assert np.all(q <= LIMITS.upper)
    np.testing.assert_allclose(q, LIMITS.upper, atol=1e-6)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(lower=np.ones(3)), "lower must be below upper"),
        (dict(speed=np.array([1.0, 0.0, 1.0])), "speed must be positive"),
        (dict(speed=np.ones(2)), "sizes differ"),
        (dict(upper=np.array([1.0, np.inf, 1.0])), "upper must be a finite vector"),
        (dict(position_gain=-1.0), "position_gain must be positive, got -1.0"),
    ],
)
def test_bad_joint_limits_are_rejected(kwargs, message):
    """Inconsistent limits raise ValueError naming the field."""
    arguments = dict(lower=-np.ones(3), upper=np.ones(3), speed=np.ones(3)) | kwargs
    with pytest.raises(ValueError, match=message):
        JointLimits(**arguments)


def test_velocity_level_command_by_hand():
    """Eq. 48 per task axis in a task frame turned 90 deg about z: x_K = y_W, y_K = -x_W."""
    R = RotationMatrix.MakeZRotation(np.pi / 2).matrix()
    R_t = block_rotation(np.eye(3), R)
    drive = np.array([0, 0, 0, -2.0, 3.0, 0.0])  # W: -2 N along x (= +2 along y_K), 3 N along y (= x_K)
    damping = np.array([1, 1, 1, 10.0, 20.0, 30.0])
    t_v = velocity_level_command(np.zeros(6), drive, R_t, damping)
    np.testing.assert_allclose(t_v, [0, 0, 0, 3.0 / 10.0, 2.0 / 20.0, 0.0], atol=1e-15)


def test_direction_dependent_damping_by_hand():
    """Eq. 50: the damping of an axis is b1 when its drive is positive, b2 when negative."""
    b1, b2 = np.full(6, 5.0), np.full(6, 50.0)
    drive = np.array([0, 0, 0, 0.0, 0.0, 10.0])
    towards = velocity_level_command(np.zeros(6), drive, np.eye(6), b1, b2)
    away = velocity_level_command(np.zeros(6), -drive, np.eye(6), b1, b2)
    assert towards[5] == pytest.approx(10.0 / 5.0)
    assert away[5] == pytest.approx(-10.0 / 50.0)
    # At the acceleration level the sign of the motion (relative to v_d) chooses: e_v = v_d - v.
    moving_up = acceleration_level_command(
        -np.r_[0, 0, 0, 0, 0, 0.1], np.zeros(6), np.zeros(6), np.eye(6), np.ones(6), b1, b2
    )
    moving_down = acceleration_level_command(
        np.r_[0, 0, 0, 0, 0, 0.1], np.zeros(6), np.zeros(6), np.eye(6), np.ones(6), b1, b2
    )
    assert moving_up[5] == pytest.approx(-5.0 * 0.1)
    assert moving_down[5] == pytest.approx(50.0 * 0.1)


def test_acceleration_level_command_by_hand():
    """Eq. 27 on one axis: a = a_d + (D e_v + drive) / M."""
    e = np.zeros(6)
    t_a = acceleration_level_command(
        e_v=e + np.r_[0, 0, 0, 0, 0, -0.1],
        A_WD=e + np.r_[0, 0, 0, 0, 0, 1.0],
        drive=e + np.r_[0, 0, 0, 0, 0, 100 * 0.02 + 4.0],
        R_t=np.eye(6),
        mass=np.full(6, 2.0),
        damping=np.full(6, 20.0),
    )
    np.testing.assert_allclose(t_a[5], 1.0 + (20 * -0.1 + 100 * 0.02 + 4.0) / 2.0)
    np.testing.assert_allclose(t_a[:5], 0.0)


def test_force_filter_step_is_the_exact_solution_of_its_ode():
    """n exact steps of Eq. 18 reach F (1 - exp(-n h D/M)); the rate is the ODE's right-hand side."""
    R_t = block_rotation(random_rotation().matrix(), random_rotation().matrix())
    mass, damping = np.full(6, 0.05), np.full(6, 20.0)
    F = RNG.normal(size=6)
    F_hat = np.zeros(6)
    for _ in range(5):
        F_hat = force_filter_step(F, F_hat, R_t, mass, damping, 0.001)
    np.testing.assert_allclose(F_hat, F * (1 - np.exp(-5 * 0.001 * 400.0)), atol=1e-12)
    np.testing.assert_allclose(force_filter_rate(F, np.zeros(6), R_t, mass, damping), 400.0 * F, atol=1e-12)


def test_tool_load_gyroscopic_term_matches_finite_difference_of_angular_momentum():
    """The inertial torque I alpha + w x I w equals d/dt (R I R^T w) by central differences."""
    I_S = np.diag([3e-4, 2e-4, 5e-5]) + 1e-5
    tool = ToolInertia(mass=0.3, p_SCm_S=np.zeros(3), I_Cm_S=I_S)
    R0, w, alpha = (
        random_rotation().matrix(),
        np.array([1.0, -2.0, 0.5]),
        np.array([3.0, 1.0, -2.0]),
    )

    def momentum(t):
        angle_axis = AngleAxis(np.linalg.norm(w) * t + 0 * t, w / np.linalg.norm(w))
        R = RotationMatrix(angle_axis).matrix() @ R0
        return R @ I_S @ R.T @ (w + alpha * t)

    h = 1e-6
    dH = (momentum(h) - momentum(-h)) / (2 * h)
    # No gravity, no linear acceleration: F_load = -[I alpha + w x I w; 0] at Cm = S.
    load = tool_load_wrench_S(tool, R0, np.zeros(3), w, alpha, np.zeros(3))
    np.testing.assert_allclose(R0 @ load[:3], -dH, atol=1e-8)


def test_tool_load_weight_and_its_moment():
    """Static load: f = R^T m g, tau = p_SCm x f, in S."""
    tool = ToolInertia(mass=0.3, p_SCm_S=np.array([0.0, 0.0, 0.05]), I_Cm_S=np.eye(3) * 1e-4)
    R_WS = RotationMatrix.MakeYRotation(np.pi / 2).matrix()  # S z along W x
    load = tool_load_wrench_S(tool, R_WS, np.array([0, 0, -9.81]))
    f_S = R_WS.T @ np.array([0, 0, -0.3 * 9.81])
    np.testing.assert_allclose(load, np.r_[np.cross([0, 0, 0.05], f_S), f_S], atol=1e-14)
    assert abs(load[1]) > 0.1  # a real moment about S y
