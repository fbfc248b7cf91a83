"""Unified virtual guides (paper Sec. 2.1-2.2, 3.1-3.2.2): dead-zones and regions, walls, corners,
direction-dependent damping, distance-dependent orientation dead-zones, task-DOF selection with virtual
forces and the null-space task of Eq. 54, each against a hand computation or the physics it promises."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialAcceleration, SpatialVelocity

from vg_drake.guides.command import (
    POSITIONS_ONLY,
    AxisBounds,
    AxisGains,
    AxisSelection,
    DeadZoneRegion,
    GuideCommand,
    NullSpaceTask,
)
from vg_drake.guides.deadzone import dead_zone, region_term, stiffness_potential, stiffness_term
from vg_drake.guides.library import (
    box_region,
    free_motion,
    line_guide,
    orientation_cone,
    path_tangent_guide,
    plane_wall,
    point_attractor,
    slab_region,
)
from vg_drake.robot.kinematics import damped_inverse
from vg_drake.robot.models import tool_pose
from vg_drake.robot.spatial import rotation_error, rotation_with_axis_along
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

from .conftest import CommandSchedule, lwr4_jacobian, simulate_virtual_robot

Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
X0 = tool_pose("lwr4", Q0)
P0 = X0.translation()
D = 20.0  # N s/m
# These tests check the guide laws' own responses, steps included: the joint-acceleration bound (a safety
# limit that force steps and abrupt switches reach; tests/test_faults.py tests it) is off.
LAW = {"wrench_frame": "world", "joint_acceleration_limit": [np.inf] * 7}
CONTINUOUS = VirtualRobotConfig(level="velocity", time_step=0.0, **LAW)
DISCRETE = VirtualRobotConfig(level="velocity", time_step=0.001, **LAW)


def push(force_W):
    return np.r_[0.0, 0.0, 0.0, force_W]


def position_at(result, t):
    return result.poses[int(np.argmin(np.abs(result.times - t)))].translation()


# -- the dead-zone function and regions, alone ------------------------------------------------------------


def test_dead_zone_by_hand():
    """Eq. 45: K- below e_min, K+ above e_max, zero in between."""
    e = np.array([-0.2, 0.0, 0.3])
    z = dead_zone(
        e, k_upper=np.full(3, 10.0), k_lower=np.full(3, 30.0), lower=np.full(3, -0.1), upper=np.full(3, 0.1)
    )
    np.testing.assert_allclose(z, [30 * (-0.2 + 0.1), 0.0, 10 * (0.3 - 0.1)])


def test_dead_zone_with_infinite_bounds_is_zero_not_nan():
    """Infinite bounds put no wall on that side, even with zero stiffness (no inf * 0)."""
    z = dead_zone(
        np.array([5.0, -5.0]), np.zeros(2), np.array([1.0, 1.0]), np.full(2, -np.inf), np.full(2, np.inf)
    )
    np.testing.assert_array_equal(z, [0.0, 0.0])


def test_region_term_in_a_rotated_region_frame_by_hand():
    """Eq. 47: the error is expressed in R, dead-zoned per R axis and mapped back: a wall whose normal is W y
    (R = z along W y) pushes back along -W y only."""
    region = DeadZoneRegion(
        stiffness_upper=AxisGains(0.0, 0.0),
        stiffness_lower=AxisGains([0.0, 0.0, 100.0], 0.0),
        lower=AxisBounds([-np.inf, -np.inf, -0.1], -np.inf),
        R_WR_translation=rotation_with_axis_along([0.0, 1.0, 0.0], 2),
    )
    e_x = np.r_[0, 0, 0, 0.05, -0.3, 0.02]  # p is 0.3 m beyond p_d along W y: 0.2 m past the wall
    np.testing.assert_allclose(
        region_term(e_x, region, 0.0, np.zeros(3)), [0, 0, 0, 0, 100 * (-0.3 + 0.1), 0], atol=1e-12
    )


def test_stiffness_term_adds_the_plain_spring_and_every_region():
    """Eq. 46: u_s is the task-frame spring plus the region sum."""
    wall = plane_wall(P0 + np.array([0.01, 0, 0]), [1.0, 0.0, 0.0], stiffness=500.0)
    command = GuideCommand(X_WD=X0, stiffness=AxisGains([100.0, 0.0, 0.0], 0.0), regions=(wall, wall))
    p = P0 + np.array([0.03, 0.0, 0.0])
    e_x = np.r_[0, 0, 0, P0 - p]
    expected_x = 100.0 * (-0.03) + 2 * 500.0 * (-0.02)
    np.testing.assert_allclose(stiffness_term(e_x, command, p), [0, 0, 0, expected_x, 0, 0], atol=1e-12)


def test_distance_dependent_bounds_follow_eq_52():
    """Eq. 52: the orientation bounds are -/+ kappa ||p_d - p||: free at 0.1 rad when 5 cm away (kappa = 4),
    a spring on the excess when 1 cm away."""
    cone = orientation_cone(stiffness=50.0, distance_gain=4.0)
    e_rot = np.array([0.1, 0.0, 0.0])
    far = region_term(np.r_[e_rot, 0.05, 0, 0], cone, 0.05, np.zeros(3))
    near = region_term(np.r_[e_rot, 0.01, 0, 0], cone, 0.01, np.zeros(3))
    np.testing.assert_array_equal(far, np.zeros(6))
    np.testing.assert_allclose(near, [50.0 * (0.1 - 0.04), 0, 0, 0, 0, 0], atol=1e-12)


# -- walls and regions in closed loop ----------------------------------------------------------------------


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_plane_wall_is_felt_only_at_the_wall(level):
    """Inside the allowed region a 2 N push moves the tool at F/D (no spring felt; at the acceleration level
    after the M/D = 2.5 ms rise); at the wall the tool settles at the penetration F/K_wall (Eq. 17, 13)."""
    F, K_wall = 2.0, 2000.0
    wall = plane_wall(P0 + np.array([0.03, 0, 0]), [1.0, 0.0, 0.0], stiffness=K_wall)
    command = replace(free_motion(X0, damping=AxisGains(D, 2.0)), regions=(wall,))
    config = replace(CONTINUOUS, level=level)
    result = simulate_virtual_robot(config, command, push([F, 0, 0]), duration=1.0, q0=Q0, samples=100)
    tau = 0.0 if level == "velocity" else command.mass.translational[0] / D
    for t in result.times[result.times <= 0.25]:
        expected = F / D * (t - tau * (1 - np.exp(-t / tau))) if tau else F / D * t
        np.testing.assert_allclose(position_at(result, t) - P0, [expected, 0, 0], atol=1e-6)
    np.testing.assert_allclose(result.poses[-1].translation()[0] - (P0[0] + 0.03), F / K_wall, rtol=1e-3)


@pytest.mark.parametrize("direction, stiffness", [(+1.0, 2000.0), (-1.0, 500.0)])
def test_slab_uses_its_own_stiffness_on_each_side(direction, stiffness):
    """A slab |z - z_c| <= 1 cm with K- = 2000 N/m beyond the +z face and K+ = 500 N/m beyond the -z face:
    a push of 3 N settles at 3/2000 m or 3/500 m past the face it hits."""
    slab = slab_region(P0, [0.0, 0.0, 1.0], 0.01, stiffness_upper=500.0, stiffness_lower=2000.0)
    command = replace(free_motion(X0), regions=(slab,))
    result = simulate_virtual_robot(CONTINUOUS, command, push([0, 0, 3.0 * direction]), duration=1.0, q0=Q0)
    penetration = direction * (result.poses[-1].translation()[2] - P0[2]) - 0.01
    np.testing.assert_allclose(penetration, 3.0 / stiffness, rtol=1e-3)


def test_wall_in_a_rotated_region_frame_stops_the_normal_and_lets_the_tangent_slide():
    """A wall whose normal is turned 30 deg about W z: the push's normal part settles at F_n/K, its tangential
    part slides the tool along the wall at F_t/D."""
    normal = np.array([np.cos(np.pi / 6), np.sin(np.pi / 6), 0.0])
    tangent = np.array([-normal[1], normal[0], 0.0])
    wall = plane_wall(P0 + 0.01 * normal, normal, stiffness=3000.0)
    command = replace(free_motion(X0), regions=(wall,))
    force = 3.0 * normal + 1.0 * tangent
    result = simulate_virtual_robot(CONTINUOUS, command, push(force), duration=0.6, q0=Q0, samples=60)
    for t, X in zip(result.times, result.poses, strict=True):
        if t > 0.3:  # the wall was reached at 0.067 s and the penetration settled (D/K = 7 ms)
            offset = X.translation() - P0
            np.testing.assert_allclose(offset @ normal - 0.01, 3.0 / 3000.0, rtol=1e-3)
            np.testing.assert_allclose(offset @ tangent, 1.0 / D * t, atol=1e-5)


def test_three_walls_of_fig_5_stop_a_push_in_the_corner():
    """Walls A (normal W x) and B (normal W z), aligned, and C (normal (x + z)/sqrt 2) cutting their corner:
    a push into the A-C corner slides along C and stops where K_A n_A n_A^T (p - a_A) + K_C n_C n_C^T
    (p - a_C) balances the push (Eq. 53), with B untouched."""
    n_A, n_B = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    n_C = np.array([1.0, 0, 1.0]) / np.sqrt(2)
    a_A, a_B, a_C = P0 + np.array([0.02, 0, 0]), P0 + np.array([0, 0, 0.02]), P0 + np.array([0.015, 0, 0.015])
    K_A, K_B, K_C = 4000.0, 4000.0, 6000.0
    walls = (plane_wall(a_A, n_A, K_A), plane_wall(a_B, n_B, K_B), plane_wall(a_C, n_C, K_C))
    command = replace(free_motion(X0), regions=walls)
    F = np.array([6.0, 0.0, 2.0])
    # The 1 kHz controller: its fixed point is the exact equilibrium (a variable-step integrator wanders
    # around it by its error tolerance, about 1e-6 m here).
    result = simulate_virtual_robot(DISCRETE, command, push(F), duration=1.5, q0=Q0)
    # Equilibrium with A and C active, in the x-z plane: sum_i K_i n_i n_i^T (p - a_i) = F.
    A = K_A * np.outer(n_A, n_A) + K_C * np.outer(n_C, n_C)
    b = F + K_A * n_A * (n_A @ a_A) + K_C * n_C * (n_C @ a_C)
    xz = np.linalg.solve(A[np.ix_([0, 2], [0, 2])], b[[0, 2]])
    p_end = result.poses[-1].translation()
    np.testing.assert_allclose(p_end[[0, 2]], xz, atol=1e-9)
    assert n_A @ (p_end - a_A) > 0 and n_C @ (p_end - a_C) > 0  # both walls pressed
    assert n_B @ (p_end - a_B) < 0  # B not reached


def test_box_region_keeps_the_tool_inside():
    """A 2 cm box: a 4 N push along each axis stops 4/2000 m past the face it hits."""
    box = box_region(P0, RotationMatrix(), [0.01, 0.01, 0.01], stiffness=2000.0)
    command = replace(free_motion(X0), regions=(box,))
    for axis in range(3):
        force = np.zeros(3)
        force[axis] = -4.0
        result = simulate_virtual_robot(CONTINUOUS, command, push(force), duration=0.6, q0=Q0, samples=5)
        np.testing.assert_allclose(
            P0[axis] - result.poses[-1].translation()[axis], 0.01 + 4.0 / 2000.0, rtol=1e-3
        )


def test_line_guide_allows_motion_along_the_line_only():
    """Zone B (Sec. 4): K = 100 diag(0, 1, 1, 1, 1, 1) along p_A -> p_0: the push's component along the line
    moves the tool at F/D, the lateral component only deflects it by F/K."""
    p_to = P0 + np.array([-0.05, 0.02, 0.0])
    direction = (p_to - P0) / np.linalg.norm(p_to - P0)
    command = line_guide(P0, p_to, X0.rotation(), stiffness=100.0)
    lateral = np.array([-direction[1], direction[0], 0.0])
    result = simulate_virtual_robot(CONTINUOUS, command, push(0.5 * direction + 0.5 * lateral), 0.2, q0=Q0)
    offset = result.poses[-1].translation() - P0
    np.testing.assert_allclose(offset @ direction, 0.5 / D * 0.2, rtol=1e-4)
    # First-order approach to the lateral deflection F/K with time constant D/K = 0.2 s.
    np.testing.assert_allclose(offset @ lateral, 0.5 / 100.0 * (1 - np.exp(-1.0)), rtol=1e-3)


def test_path_tangent_guide_is_free_along_the_tangent():
    """On-wire guide (i): no stiffness along the tangent, the paper's K across it."""
    tangent = np.array([0.0, 1.0, 0.0])
    command = path_tangent_guide(X0, tangent)
    result = simulate_virtual_robot(CONTINUOUS, command, push([1.0, 1.0, 0.0]), 0.3, q0=Q0)
    offset = result.poses[-1].translation() - P0
    np.testing.assert_allclose(offset[1], 1.0 / D * 0.3, rtol=1e-4)
    np.testing.assert_allclose(offset[0], 1.0 / 2000.0, rtol=1e-3)


# -- direction-dependent damping and distance-dependent dead-zones -----------------------------------------


def test_direction_dependent_damping_prefers_the_way_to_p0():
    """Eq. 50 with the task frame's z pointing at p_0: the same 2 N gives 2/b1 towards p_0, 2/b2 away."""
    b0, b1, b2 = 20.0, 10.0, 40.0
    p_goal = P0 + np.array([-0.2, 0.1, 0.0])
    towards = (p_goal - P0) / np.linalg.norm(p_goal - P0)
    command = GuideCommand(
        X_WD=RigidTransform(X0.rotation(), p_goal),
        R_WK_translation=rotation_with_axis_along(towards, 2),
        stiffness=AxisGains(0.0, 50.0),
        damping=AxisGains([b0, b0, b1], 2.0),
        damping_negative=AxisGains([b0, b0, b2], 2.0),
    )
    for sign, damping in [(+1.0, b1), (-1.0, b2)]:
        result = simulate_virtual_robot(
            CONTINUOUS, command, push(2.0 * sign * towards), 0.2, q0=Q0, samples=4
        )
        velocity = result.robot.GetOutputPort("V_WV").Eval(result.context)[3:]
        np.testing.assert_allclose(velocity, sign * 2.0 / damping * towards, atol=1e-9)


def test_orientation_dead_zone_shrinks_with_distance():
    """Eq. 52: a 0.2 rad orientation offset is left alone while kappa ||p_d - p|| > 0.2 rad, and removed as
    the tool reaches p_d (K = 50 N/m pulls it there with time constant D/K = 0.4 s). The rotational spring
    (500 N m/rad, D = 2 N m s/rad: tau = 4 ms) follows the shrinking bound (at most 1.25 rad/s) within
    0.005 rad."""
    kappa = 5.0
    R_d = RotationMatrix.MakeXRotation(0.2).multiply(X0.rotation())
    p_d = P0 + np.array([-0.1, 0.0, 0.0])
    command = GuideCommand(
        X_WD=RigidTransform(R_d, p_d),
        stiffness=AxisGains(50.0, 0.0),
        regions=(orientation_cone(stiffness=500.0, distance_gain=kappa),),
    )
    result = simulate_virtual_robot(CONTINUOUS, command, np.zeros(6), duration=4.0, q0=Q0, samples=80)
    for t, X in zip(result.times, result.poses, strict=True):
        error = np.linalg.norm(rotation_error(R_d, X.rotation()))
        distance = np.linalg.norm(p_d - X.translation())
        if kappa * distance > 0.2 + 1e-6:
            assert error == pytest.approx(0.2, abs=1e-6), t  # free: nothing turns the tool
        else:
            assert error <= kappa * distance + 0.01, t  # held at the shrinking bound
    assert np.linalg.norm(rotation_error(R_d, result.poses[-1].rotation())) < 1e-3


# -- selection, virtual forces and the null space ----------------------------------------------------------

Q_OPT = Q0 + np.array([0.3, 0.0, -0.4, 0.2, 0.5, 0.0, 0.4])


def secondary_command(**overrides) -> GuideCommand:
    """Free translation, free orientation, S = positions only, q_opt attraction (Eq. 51, 54)."""
    fields = (
        dict(
            X_WD=X0,
            stiffness=AxisGains(0.0, 0.0),
            selection=POSITIONS_ONLY,
            null_space=NullSpaceTask(q_opt=Q_OPT, posture_gain=2.0),
        )
        | overrides
    )
    return GuideCommand(**fields)


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_secondary_task_turns_the_tool_but_leaves_its_path_alone(level):
    """With S = positions only, the q_opt attraction changes the orientation (through F_n) while the position
    trajectory is the one without it (to 1e-8 m, in continuous time with a 1e-10 integrator accuracy: a
    1 kHz Euler step departs by O(h^2) per step, about 1e-6 m here, because the two runs' joint velocities
    differ); every component of F_n stays within F_n,max and the limiter is active."""
    config, force = replace(CONTINUOUS, level=level), push([1.0, -0.5, 0.5])
    with_task = simulate_virtual_robot(
        config, secondary_command(), force, 0.6, q0=Q0, samples=60, accuracy=1e-10
    )
    without = simulate_virtual_robot(
        config, secondary_command(null_space=None), force, 0.6, q0=Q0, samples=60, accuracy=1e-10
    )
    for X_a, X_b in zip(with_task.poses, without.poses, strict=True):
        np.testing.assert_allclose(X_a.translation(), X_b.translation(), atol=1e-8)
    turned = np.linalg.norm(rotation_error(with_task.poses[-1].rotation(), X0.rotation()))
    assert turned > 0.05
    assert np.linalg.norm(rotation_error(without.poses[-1].rotation(), X0.rotation())) < 1e-6
    limit = secondary_command().virtual_force_limit.vector()
    ratio = np.abs(with_task.virtual_forces) / limit[:, None]
    assert np.max(ratio) <= 1.0 + 1e-12
    assert np.max(ratio) > 0.999  # the proportional limiter alpha was at work
    np.testing.assert_array_equal(with_task.virtual_forces[3:], 0.0)  # no force on the selected axes


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_virtual_force_moves_the_posture_towards_q_opt(level):
    """Eq. 25-26's sign: with S = positions only and no push, F_n turns the tool the way the q_opt attraction
    moves the joints, so after 0.6 s the posture is nearer q_opt (0.574 rad) than with F_n scaled to zero
    (A = 0: the null-space motion alone, 0.621 rad); F_n of the opposite sign ends farther (0.669 rad)."""
    config = replace(CONTINUOUS, level=level)
    with_force = simulate_virtual_robot(config, secondary_command(), np.zeros(6), 0.6, q0=Q0, samples=10)
    no_force = secondary_command(virtual_force_scaling=AxisGains(0.0, 0.0))
    without = simulate_virtual_robot(config, no_force, np.zeros(6), 0.6, q0=Q0, samples=10)

    def posture_error(result) -> float:
        return float(np.linalg.norm(result.states[:7, -1] - Q_OPT))

    assert posture_error(with_force) < posture_error(without) - 0.03
    assert posture_error(without) < np.linalg.norm(Q0 - Q_OPT)


def joint_velocity_jump(config, switch_time=0.3):
    """The largest change of the commanded joint velocity over one 1 ms step in the 10 ms after an S
    switch 6 -> 3 DOF, and the largest over the ordinary steps (after the first 50 ms, away from the
    switch) [rad/s]."""
    full = secondary_command(selection=AxisSelection())
    schedule = CommandSchedule([0.0, switch_time], [full, secondary_command()])
    result = simulate_virtual_robot(
        config, full, push([0.5, 0.0, 0.0]), 0.5, q0=Q0, samples=10, schedule=schedule
    )
    qdot = result.states[7:]
    steps = np.abs(np.diff(qdot, axis=1)).max(axis=0)
    times = result.state_times[1:]
    # The switch's effect: the step at the switch and, through the force filter (M/D = 2.5 ms), the next few.
    around = (times > switch_time - 0.0005) & (times < switch_time + 0.010)
    ordinary = ~around & (times > 0.05)  # not the start from rest either
    return steps[around].max(), steps[ordinary].max()


def test_switching_selection_keeps_joint_velocity_continuous():
    """At a switch of S from 6 to 3 task DOFs the naive null-space scheme (Eq. 16 with J_T = S R_t^T J) jumps
    by the whole newly released secondary velocity (measured 1.09 rad/s in one step); with virtual forces
    the jump is bounded by ||J^#|| ||F_n,max / D|| at the velocity level (0.09 rad/s), and the force filter
    spreads it over its time constant (largest step 0.03 rad/s)."""
    naive_jump, naive_other = joint_velocity_jump(replace(DISCRETE, redundancy="null_space"))
    virtual_jump, _ = joint_velocity_jump(DISCRETE)
    filtered_jump, _ = joint_velocity_jump(replace(DISCRETE, force_filter=True))
    command = secondary_command()
    bound_rotational = np.linalg.norm(command.virtual_force_limit.rotational / command.damping.rotational)
    bound = (
        np.linalg.norm(damped_inverse(lwr4_jacobian(Q0)).pinv, 2) * bound_rotational * 1.1
    )  # 10 %: q moves meanwhile
    assert naive_jump > 0.2 and naive_jump > 100 * naive_other  # a real discontinuity
    assert virtual_jump <= bound
    assert virtual_jump < 0.2 * naive_jump
    assert filtered_jump < 0.5 * virtual_jump
    assert filtered_jump < 0.05 * naive_jump


def self_motion_start(q_opt, angle):
    """A configuration on the self-motion manifold of q_opt's tool pose, ``angle`` rad of arc away: steps
    of 1 mrad along the one null-space direction of the 6 x 7 Jacobian, its sign kept continuous."""
    q, previous = q_opt.copy(), None
    for _ in range(int(angle / 1e-3)):
        null = np.linalg.svd(lwr4_jacobian(q))[2][-1]
        if previous is not None and null @ previous < 0:
            null = -null
        q, previous = q + 1e-3 * null, null
    return q


def elbow(robot, q):
    context = robot.plant.CreateDefaultContext()
    robot.plant.SetPositions(context, q)
    return robot.plant.GetFrameByName("link_4").CalcPoseInWorld(context).translation()


def test_null_space_posture_task_returns_the_elbow_while_the_tool_holds():
    """Eq. 54 first term: from a configuration 0.4 rad along the self-motion manifold, the elbow returns to
    q_opt's while the tool stays put (< 0.1 mm, < 1 mrad at every sample)."""
    q_start = self_motion_start(Q0, 0.4)
    X_start = tool_pose("lwr4", q_start)
    np.testing.assert_allclose(X_start.translation(), P0, atol=1e-4)
    command = point_attractor(X0, damping=AxisGains(D, 2.0))
    command = replace(command, null_space=NullSpaceTask(q_opt=Q0, posture_gain=3.0))
    result = simulate_virtual_robot(DISCRETE, command, np.zeros(6), duration=3.0, q0=q_start, samples=30)
    for X in result.poses:
        np.testing.assert_allclose(X.translation(), P0, atol=1e-4)
        assert np.linalg.norm(rotation_error(X0.rotation(), X.rotation())) < 1e-3
    q_end = result.states[:7, -1]
    np.testing.assert_allclose(q_end, Q0, atol=2e-3)
    assert np.linalg.norm(elbow(result.robot, q_start) - elbow(result.robot, Q0)) > 0.02  # it had moved


def test_body_force_moves_the_elbow_through_the_null_space():
    """Eq. 54 second term: a 10 N push on the elbow (as tau_ext = J_elbow^T F) moves the elbow along the push
    while the tool holds its pose."""
    J_elbow = lwr4_jacobian(Q0, "link_4")[3:]
    F_elbow = np.array([0.0, 10.0, 0.0])
    command = replace(
        point_attractor(X0), null_space=NullSpaceTask(q_opt=Q0, posture_gain=0.0, body_gain=0.2)
    )
    result = simulate_virtual_robot(
        DISCRETE, command, np.zeros(6), duration=1.5, q0=Q0, samples=10, external_torque=J_elbow.T @ F_elbow
    )
    moved = elbow(result.robot, result.states[:7, -1]) - elbow(result.robot, Q0)
    assert moved @ F_elbow / np.linalg.norm(F_elbow) > 0.02
    for X in result.poses:
        np.testing.assert_allclose(X.translation(), P0, atol=1e-4)


# -- blending ---------------------------------------------------------------------------------------------


def commanded_speed_steps(blend_time_s):
    """Per-step changes of the virtual tool's commanded speed when free motion switches at 0.2 s to an
    attractor 1 cm away (K e / D = 2000 * 0.01 / 20 = 1 m/s), blended over ``blend_time_s`` (0: abrupt)."""
    free = free_motion(X0)
    attractor = point_attractor(RigidTransform(X0.rotation(), P0 + np.array([0.0, 0.01, 0.0])))

    def command(t):
        if t < 0.2:
            return free
        if blend_time_s == 0:
            return attractor
        return replace(attractor, blend_from=free, blend=min(1.0, (t - 0.2) / blend_time_s))

    schedule = CommandSchedule(function=command)
    result = simulate_virtual_robot(DISCRETE, free, np.zeros(6), 0.5, q0=Q0, samples=5, schedule=schedule)
    qdot = result.states[7:]
    speeds = np.array(
        [np.linalg.norm(lwr4_jacobian(q)[3:] @ v) for q, v in zip(result.states[:7].T, qdot.T, strict=True)]
    )
    return np.abs(np.diff(speeds))


def test_blending_makes_a_guide_switch_smooth():
    """An abrupt switch jumps the tool speed by about 1 m/s in one step (the joint speed limits cut it); a
    0.15 s blend spreads it to at most 1 m/s * h / T = 6.7 mm/s per step (10 % margin)."""
    abrupt = commanded_speed_steps(0.0).max()
    blended = commanded_speed_steps(0.15).max()
    assert abrupt > 0.3
    assert blended <= 1.0 * 0.001 / 0.15 * 1.1
    with pytest.raises(ValueError, match=r"blend must be in \[0, 1\], got 1.5"):
        GuideCommand(X_WD=X0, blend=1.5)
    with pytest.raises(ValueError, match="blend_from must not blend itself"):
        GuideCommand(X_WD=X0, blend_from=GuideCommand(X_WD=X0, blend_from=GuideCommand(X_WD=X0)))


# -- bad input --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, message",
    [
        (
            lambda: DeadZoneRegion(
                AxisGains(1.0, 1.0),
                AxisGains(1.0, 1.0),
                lower=AxisBounds(0.1, 0.0),
                upper=AxisBounds(-0.1, 0.0),
            ),
            "lower \\(e_min\\) must not exceed upper",
        ),
        (
            lambda: DeadZoneRegion(AxisGains(-1.0, 1.0), AxisGains(1.0, 1.0)),
            "stiffness_upper must be non-negative",
        ),
        (
            lambda: DeadZoneRegion(AxisGains(1.0, 1.0), AxisGains(1.0, 1.0), lower=AxisBounds(np.nan, 0.0)),
            "translational must be three numbers \\(not NaN\\), got nan",
        ),
        (
            lambda: DeadZoneRegion(
                AxisGains(1.0, 1.0), AxisGains(1.0, 1.0), R_WR_translation=np.ones((3, 3))
            ),
            "R_WR_translation must be a proper rotation matrix",
        ),
        (
            lambda: DeadZoneRegion(
                AxisGains(1.0, 1.0),
                AxisGains(1.0, 1.0),
                lower=AxisBounds(np.inf, 0.0),
                upper=AxisBounds(np.inf, 0.0),
            ),
            "lower must be < \\+inf",
        ),
        (
            lambda: DeadZoneRegion(AxisGains(1.0, 1.0), AxisGains(1.0, 1.0), origin_W=[0.0, 1.0]),
            "origin_W must be three finite coordinates",
        ),
        (lambda: AxisSelection((False,) * 3, (False,) * 3), "selection must select at least one task DOF"),
        (
            lambda: AxisSelection((1, 0, 1)),
            "selection.translational must be three booleans, got \\(1, 0, 1\\)",
        ),
        (lambda: NullSpaceTask(q_opt=[0.0, np.nan]), "q_opt must be a vector of finite joint positions"),
        (lambda: NullSpaceTask(q_opt=Q0, posture_gain=-1.0), "posture_gain must be non-negative, got -1.0"),
        (
            lambda: GuideCommand(X_WD=X0, damping_negative=AxisGains(-1.0, 1.0)),
            "damping_negative must be non-negative",
        ),
        (
            lambda: GuideCommand(X_WD=X0, regions=("wall",)),
            "regions must hold DeadZoneRegion values, got 'wall'",
        ),
        (
            lambda: GuideCommand(X_WD=X0, virtual_force_limit=AxisGains(0.0, 1.0)),
            "virtual_force_limit must be positive",
        ),
        (
            lambda: GuideCommand(X_WD=X0, R_WK_rotation=np.diag([1.0, 1.0, -1.0])),
            "R_WK_rotation must be a proper",
        ),
        (lambda: slab_region(P0, [0, 0, 1.0], -0.01), "half_width_m must be >= 0, got -0.01"),
        (lambda: box_region(P0, RotationMatrix(), [0.1, 0.1]), "half_extents_m must be three non-negative"),
        (lambda: orientation_cone(), "give exactly one of half_angle_rad and distance_gain"),
        (lambda: plane_wall(P0, [0.0, 0.0, 0.0]), "direction must be a finite non-zero 3-vector"),
    ],
)
def test_bad_guides_are_rejected(make, message):
    """Each malformed guide raises ValueError naming the field and showing the value."""
    with pytest.raises(ValueError, match=message):
        make()


def test_virtual_robot_rejects_commands_that_do_not_fit_the_arm():
    """A q_opt of the wrong size, zero damping at the velocity level, an unknown redundancy scheme."""
    with pytest.raises(ValueError, match=r"null_space\.q_opt must have 7 joint positions"):
        AdmittanceVirtualRobot(
            q0=Q0, command=replace(point_attractor(X0), null_space=NullSpaceTask(q_opt=Q0[:6]))
        )
    with pytest.raises(ValueError, match="damping_negative must be positive"):
        AdmittanceVirtualRobot(
            q0=Q0, command=replace(point_attractor(X0), damping_negative=AxisGains(0.0, 1.0))
        )
    with pytest.raises(ValueError, match=r"redundancy must be one of .*'pinv'"):
        AdmittanceVirtualRobot(VirtualRobotConfig(redundancy="pinv"), q0=Q0, command=point_attractor(X0))


def _derived(command: GuideCommand) -> list[np.ndarray]:
    """Everything the virtual robot reads of a command."""
    return [
        command.task_rotation(),
        command.desired_rotation(),
        command.desired_position(),
        command.desired_velocity(),
        command.desired_acceleration(),
        *(region.region_rotation() for region in command.regions),
        *(np.r_[region.lower.vector(), region.upper.vector()] for region in command.regions),
    ]


def test_moved_command_equals_a_new_construction():
    """``moved`` (what a selector calls every tick) gives what the constructor gives for the same fields."""
    template = GuideCommand(X_WD=X0, regions=(plane_wall(P0, [0, 0, 1.0]),), selection=POSITIONS_ONLY)
    R = RotationMatrix.MakeZRotation(0.3) @ RotationMatrix.MakeXRotation(-0.2)
    X = RigidTransform(R, P0 + np.array([0.01, -0.02, 0.03]))
    V, A = SpatialVelocity([0.1, 0.0, 0.2, 0.01, 0.02, 0.0]), SpatialAcceleration([0, 0, 1.0, 0.5, 0, 0])
    region = template.regions[0].moved(
        R_WR_rotation=R, lower=AxisBounds(-np.inf, [-0.1, -np.inf, -np.inf]), upper=AxisBounds(np.inf, 0.0)
    )
    moved = template.moved(X, V, A, R_WK_translation=R, R_WK_rotation=R.inverse(), regions=(region,))
    fresh = replace(
        template, X_WD=X, V_WD=V, A_WD=A, R_WK_translation=R, R_WK_rotation=R.inverse(), regions=(region,)
    )
    fresh_region = replace(template.regions[0], R_WR_rotation=R, lower=region.lower, upper=region.upper)
    np.testing.assert_array_equal(region.region_rotation(), fresh_region.region_rotation())
    for a, b in zip(_derived(moved), _derived(fresh), strict=True):
        np.testing.assert_array_equal(a, b)
    assert moved.selection is template.selection and moved.mass is template.mass
    # Bounds from floats are the constructor's.
    fast = AxisBounds.of_floats((-0.1, -np.inf, -np.inf), (-np.inf, -np.inf, -np.inf))
    np.testing.assert_array_equal(fast.vector(), region.lower.vector())
    np.testing.assert_array_equal(fast.rotational, region.lower.rotational)
    np.testing.assert_array_equal(fast.translational, region.lower.translational)
    # The template is unchanged, and a move without velocity is at rest.
    np.testing.assert_array_equal(template.desired_position(), P0)
    np.testing.assert_array_equal(template.moved(X).desired_velocity(), np.zeros(6))


@pytest.mark.parametrize(
    "move, message",
    [
        (lambda c: c.moved(RigidTransform(RotationMatrix(), [np.nan, 0, 0])), "X_WD must be a finite"),
        (lambda c: c.moved(X0, SpatialVelocity([np.inf, 0, 0, 0, 0, 0])), "V_WD must be finite"),
        (lambda c: c.moved(X0, R_WK_rotation=RotationMatrix(np.diag([1.0, 1.0, -1.0]))), "R_WK_rotation"),
        (lambda c: c.moved(X0, regions=("wall",)), "regions must hold DeadZoneRegion values"),
        (
            lambda c: c.regions[0].moved(lower=AxisBounds(0.1, 0.1), upper=AxisBounds(0.0, 0.0)),
            "lower \\(e_min\\) must not exceed upper",
        ),
        (
            lambda c: c.regions[0].moved(R_WR_translation=RotationMatrix(2.0 * np.eye(3))),
            "R_WR_translation must be a proper rotation",
        ),
        (
            lambda c: c.regions[0].moved(lower=AxisBounds.of_floats((np.nan, 0.0, 0.0), (0.0, 0.0, 0.0))),
            "lower and upper must not be NaN",
        ),
    ],
)
def test_moved_command_checks_what_changes(move, message):
    """``moved`` rejects a bad new pose, velocity, frame, region or bound as the constructor does."""
    template = GuideCommand(X_WD=X0, regions=(plane_wall(P0, [0, 0, 1.0]),))
    with pytest.raises(ValueError, match=message):
        move(template)


def test_stiffness_potential_is_the_potential_of_the_stiffness_term():
    """-dS/dp of stiffness_potential is u_s (stiffness_term) for a plain spring in a rotated task frame plus
    a wall and a slab (central differences, 1e-6 relative), and S is 0 inside every dead-zone."""
    command = GuideCommand(
        X_WD=RigidTransform(P0),
        R_WK_translation=RotationMatrix.MakeZRotation(0.4),
        stiffness=AxisGains([100.0, 0.0, 300.0], [5.0, 1.0, 2.0]),
        regions=(plane_wall(P0 + np.array([0, 0, 0.01]), [0, 0.3, 1.0]), slab_region(P0, [1, 0, 0], 0.005)),
    )
    rng = np.random.default_rng(0)
    for _ in range(5):
        e = rng.normal(size=6) * 0.02
        p = P0 - e[3:]
        gradient = [
            (stiffness_potential(e + d, command, p - d[3:]) - stiffness_potential(e - d, command, p + d[3:]))
            / 2e-7
            for d in np.eye(6) * 1e-7
        ]
        u = stiffness_term(e, command, p)
        np.testing.assert_allclose(gradient, u, atol=1e-6 * np.abs(u).max())
    inside = GuideCommand(X_WD=RigidTransform(P0), stiffness=AxisGains(0.0, 0.0), regions=command.regions)
    assert stiffness_potential(np.zeros(6), inside, P0) == 0.0
