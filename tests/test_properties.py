"""Property-based tests (hypothesis) of the guide math: finite outputs, bounds respected, dead-zones zero
inside and continuous, blends of valid commands valid, projections nearest, path bounds respected.

Runs are derandomized (the same examples on every machine: reproducible) and bounded (``max_examples``);
a failure prints the example and the blob to reproduce it with ``@reproduce_failure``."""

from dataclasses import replace

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.math import RigidTransform, RollPitchYaw

from vg_drake.guides.command import AxisBounds, AxisGains, DeadZoneRegion, GuideCommand
from vg_drake.guides.deadzone import dead_zone, stiffness_potential, stiffness_term
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.kinematics import damped_inverse
from vg_drake.robot.models import tool_pose
from vg_drake.robot.speed_bounds import path_speed_bound
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

PROPERTIES = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
Q0 = np.array([0.1, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])

finite = st.floats(-1e3, 1e3, allow_nan=False)
gain = st.floats(0.0, 1e4, allow_nan=False)
vec3 = st.lists(finite, min_size=3, max_size=3).map(np.array)
vec6 = st.lists(st.floats(-10.0, 10.0, allow_nan=False), min_size=6, max_size=6).map(np.array)
angles = st.lists(st.floats(-3.1, 3.1), min_size=3, max_size=3)


@st.composite
def regions(draw):
    lower = np.array(draw(st.lists(st.floats(-1.0, 0.0), min_size=6, max_size=6)))
    upper = lower + np.array(draw(st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6)))
    k = lambda: AxisGains(draw(gain), draw(gain))  # noqa: E731
    return DeadZoneRegion(
        stiffness_upper=k(),
        stiffness_lower=k(),
        lower=AxisBounds(lower[3:], lower[:3]),
        upper=AxisBounds(upper[3:], upper[:3]),
        R_WR_translation=RollPitchYaw(draw(angles)).ToRotationMatrix(),
        R_WR_rotation=RollPitchYaw(draw(angles)).ToRotationMatrix(),
    )


@st.composite
def commands(draw, near: RigidTransform | None = None):
    X = near if near is not None else RigidTransform(RollPitchYaw(draw(angles)), draw(vec3) * 1e-3)
    offset = np.array(draw(st.lists(st.floats(-0.02, 0.02), min_size=3, max_size=3)))
    return GuideCommand(
        X_WD=RigidTransform(X.rotation(), X.translation() + offset),
        R_WK_translation=RollPitchYaw(draw(angles)).ToRotationMatrix(),
        damping=AxisGains(draw(st.floats(1.0, 100.0)), draw(st.floats(0.1, 10.0))),
        stiffness=AxisGains(draw(st.floats(0.0, 5000.0)), draw(st.floats(0.0, 50.0))),
        regions=tuple(draw(st.lists(regions(), max_size=2))),
    )


@PROPERTIES
@given(e=vec6, region=regions())
def test_dead_zone_is_zero_inside_and_lipschitz(e, region):
    """Z(e) is zero inside [lower, upper] and |Z(e + d) - Z(e)| <= max(K+, K-) |d| per component."""
    k_up, k_lo = region.stiffness_upper.vector(), region.stiffness_lower.vector()
    lower, upper = region.lower.vector(), region.upper.vector()
    inside = np.clip(e, lower, upper)
    np.testing.assert_array_equal(dead_zone(inside, k_up, k_lo, lower, upper), 0.0)
    d = 1e-3 * np.sign(e + 0.5)
    change = np.abs(dead_zone(e + d, k_up, k_lo, lower, upper) - dead_zone(e, k_up, k_lo, lower, upper))
    assert np.all(change <= np.maximum(k_up, k_lo) * np.abs(d) * (1 + 1e-9) + 1e-12)


@PROPERTIES
@given(command=commands(), e=vec6, p=vec3)
def test_stiffness_term_is_finite_and_the_gradient_of_its_potential(command, e, p):
    """u_s is finite and, for fixed bounds, minus the gradient of the stiffness potential in e (central
    differences, step 1e-6, relative tolerance 1e-4)."""
    p = p * 1e-3
    u = stiffness_term(e, command, p)
    assert np.all(np.isfinite(u))
    h = 1e-6
    for i in range(3):  # rotational components (the translational distance moves the bounds of no region)
        d = np.zeros(6)
        d[i] = h
        slope = (stiffness_potential(e + d, command, p) - stiffness_potential(e - d, command, p)) / (2 * h)
        assert abs(slope - u[i]) <= 1e-4 * (1 + abs(u[i]))


@PROPERTIES
@given(data=st.data(), weight=st.floats(0.0, 1.0), wrench=vec6)
def test_blends_of_valid_commands_drive_the_robot_within_its_limits(data, weight, wrench):
    """A blend of two random valid commands near the tool makes one finite step within the speed limits."""
    X0 = tool_pose("lwr4", Q0)
    old, new = data.draw(commands(near=X0)), data.draw(commands(near=X0))
    blended = replace(new, blend_from=old, blend=weight)
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(wrench_frame="world", allow_unstable_gains=True), q0=Q0, command=blended
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, wrench)
    step = robot.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()
    assert np.all(np.isfinite(step))
    assert np.all(np.abs(step[7:]) <= robot.joint_limits.speed * (1 + 1e-9))


@st.composite
def paths(draw):
    """A smooth random curve: 0.3 m along x, bent by two sinusoids across it (amplitudes up to 5 cm)."""
    a = draw(st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3))
    u = np.linspace(0.0, 1.0, 40)
    points = np.column_stack(
        [0.3 * u, a[0] * np.sin(np.pi * u) + a[1] * np.sin(2 * np.pi * u), a[2] * np.sin(np.pi * u)]
    )
    return RbfPath.fit(points, num_kernels=10)


@PROPERTIES
@given(path=paths(), point=vec3)
def test_projection_is_no_farther_than_any_point_of_the_path(path, point):
    """The projection's s lies on the path and its distance is at most that of every point of a fine grid
    (+1e-9 m): the nearest point, found globally."""
    p = path.positions(np.array([path.length / 2]))[0] + point * 1e-4
    projection = path.project(p)
    assert 0.0 <= projection.s <= path.length
    grid = path.positions(np.linspace(0.0, path.length, 400))
    assert projection.distance_m <= np.min(np.linalg.norm(grid - p, axis=1)) + 1e-9


@PROPERTIES
@given(path=paths(), s=st.floats(0.0, 1.0), q=st.lists(st.floats(-1.5, 1.5), min_size=7, max_size=7))
def test_the_path_speed_bound_keeps_joint_and_task_speeds_within_their_limits(path, s, q):
    """At the bound of Eq. 42, the path's task speeds and the joint speeds J^# J_s s_dot stay within their
    limits (1e-9 relative)."""
    from pydrake.multibody.plant import MultibodyPlant

    from vg_drake.robot.chain import SerialChain
    from vg_drake.robot.models import add_arm_with_tool

    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    _, _, J = SerialChain.from_plant(plant, model.tool_frame).kinematics(np.array(q))
    J_pinv = damped_inverse(J).pinv
    J_s = path.point(s * path.length).J_s
    speed = np.full(7, 1.0)
    bound = path_speed_bound(J_s, 0.25, 2.0, J_pinv, speed)
    assert bound > 0
    assert np.linalg.norm(J_s[3:]) * bound <= 0.25 * (1 + 1e-9)
    assert np.linalg.norm(J_s[:3]) * bound <= 2.0 * (1 + 1e-9)
    assert np.all(np.abs(J_pinv @ J_s) * bound <= speed * (1 + 1e-9))
