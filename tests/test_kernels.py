"""The compiled core against Drake's own computations and the dataclasses it packs."""

import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from vg_drake.guides.command import AxisGains, GuideCommand, NullSpaceTask
from vg_drake.guides.library import plane_wall
from vg_drake.guides.packing import (
    COMMAND_SIZE,
    GUIDE_SIZE,
    MAX_REGIONS,
    PackedGuide,
    guide_part,
    pack_command,
    pack_guide,
)
from vg_drake.paths.rbf_path import quaternion_to_rotation
from vg_drake.robot.chain import SerialChain, chain_bias_acceleration, chain_kinematics, frame_motion
from vg_drake.robot.models import add_arm_with_tool, tool_pose
from vg_drake.systems.ft_sensor import compensated_reading
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup
from vg_drake.tasks.buzzwire.zones import ProxyState, Zone

RNG = np.random.default_rng(7)


def arm_plant(arm: str):
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, arm)
    plant.Finalize()
    return plant, model, plant.CreateDefaultContext()


@pytest.mark.parametrize("arm", ["lwr4", "iiwa14"])
def test_chain_kinematics_equal_drakes_pose_jacobian_and_bias(arm):
    """The chain's tool pose, Jacobian and bias acceleration equal the plant's (CalcPoseInWorld,
    CalcJacobianSpatialVelocity, CalcBiasSpatialAcceleration) to 1e-12 at random states of both arms."""
    plant, model, context = arm_plant(arm)
    chain = SerialChain.from_plant(plant, model.tool_frame)
    world, n = plant.world_frame(), plant.num_positions()
    R, p, J, bias = np.empty((3, 3)), np.empty(3), np.empty((6, n)), np.empty(6)
    axes, origins = np.empty((n, 3)), np.empty((n, 3))
    for _ in range(10):
        q, v = RNG.uniform(-2.0, 2.0, n), RNG.uniform(-1.5, 1.5, n)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        chain_kinematics(chain.segments, chain.axes, q, R, p, J, axes, origins)
        chain_bias_acceleration(axes, origins, p, v, bias)
        X = model.tool_frame.CalcPoseInWorld(context)
        J_drake = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, model.tool_frame, np.zeros(3), world, world
        )
        bias_drake = plant.CalcBiasSpatialAcceleration(
            context, JacobianWrtVariable.kV, model.tool_frame, np.zeros(3), world, world
        ).get_coeffs()
        np.testing.assert_allclose(R, X.rotation().matrix(), atol=1e-12)
        np.testing.assert_allclose(p, X.translation(), atol=1e-12)
        np.testing.assert_allclose(J, J_drake, atol=1e-12)
        np.testing.assert_allclose(bias, bias_drake, atol=1e-11)


def test_chain_jacobian_is_the_derivative_of_the_pose():
    """Central differences of p_WT(q) (step 1e-6) match the Jacobian's translational rows to 1e-8, and of
    R_WT(q) its rotational rows (the angular velocity from dR R^T)."""
    plant, model, _ = arm_plant("lwr4")
    chain = SerialChain.from_plant(plant, model.tool_frame)
    q = RNG.uniform(-1.5, 1.5, 7)
    _, _, J = chain.kinematics(q)
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        R_plus, p_plus, _ = chain.kinematics(q + dq)
        R_minus, p_minus, _ = chain.kinematics(q - dq)
        np.testing.assert_allclose((p_plus - p_minus) / (2 * h), J[3:, i], atol=1e-8)
        R0, _, _ = chain.kinematics(q)
        W = (R_plus - R_minus) / (2 * h) @ R0.T
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], J[:3, i], atol=1e-8)


def test_frame_motion_equals_drakes_spatial_velocity():
    """frame_motion's V_WT = J v equals the plant's CalcSpatialVelocityInWorld to 1e-12."""
    plant, model, context = arm_plant("iiwa14")
    chain = SerialChain.from_plant(plant, model.tool_frame)
    x = np.r_[RNG.uniform(-2, 2, 7), RNG.uniform(-1, 1, 7)]
    plant.SetPositionsAndVelocities(context, x)
    R, p, V = np.empty((3, 3)), np.empty(3), np.empty(6)
    frame_motion(chain.segments, chain.axes, x, R, p, V)
    np.testing.assert_allclose(
        V, model.tool_frame.CalcSpatialVelocityInWorld(context).get_coeffs(), atol=1e-12
    )


def test_compensated_reading_equals_the_load_from_drakes_kinematics():
    """The F/T kernel's inertia compensation equals the tool load computed from Drake's Jacobian and bias
    at the tool's centre of mass (an independent evaluation), to 1e-10 N."""
    plant, model, context = arm_plant("lwr4")
    body = model.sensor.body()
    inertia = body.CalcSpatialInertiaInBodyFrame(context)
    m, p_SCm = inertia.get_mass(), inertia.get_com()
    I_Cm = inertia.Shift(p_SCm).CalcRotationalInertia().CopyToFullMatrix3()
    chain = SerialChain.from_plant(plant, model.sensor, p_SCm)
    gravity = plant.gravity_field().gravity_vector()
    x, vdot = np.r_[RNG.uniform(-2, 2, 7), RNG.uniform(-1, 1, 7)], RNG.uniform(-3, 3, 7)
    plant.SetPositionsAndVelocities(context, x)
    world = plant.world_frame()
    J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, model.sensor, p_SCm, world, world)
    bias = plant.CalcBiasSpatialAcceleration(
        context, JacobianWrtVariable.kV, model.sensor, p_SCm, world, world
    ).get_coeffs()
    A, w = J @ vdot + bias, J[:3] @ x[7:]
    R_SW = model.sensor.CalcPoseInWorld(context).rotation().matrix().T
    f = m * (R_SW @ gravity - R_SW @ A[3:])
    alpha_S, w_S = R_SW @ A[:3], R_SW @ w
    tau = np.cross(p_SCm, f) - I_Cm @ alpha_S - np.cross(w_S, I_Cm @ w_S)
    raw = RNG.normal(size=6)
    reading = compensated_reading(raw, 2, chain.segments, chain.axes, x, vdot, m, p_SCm, I_Cm, gravity)
    np.testing.assert_allclose(reading, raw - np.r_[tau, f], atol=1e-10)
    weight_only = compensated_reading(raw, 1, chain.segments, chain.axes, x, vdot, m, p_SCm, I_Cm, gravity)
    f_g = m * (R_SW @ gravity)
    np.testing.assert_allclose(weight_only, raw - np.r_[np.cross(p_SCm, f_g), f_g], atol=1e-10)


def test_quaternion_to_rotation_is_drakes():
    """The path's rotation from its quaternion equals Drake's RotationMatrix(Quaternion) to 1e-15."""
    for _ in range(20):
        q = RNG.normal(size=4)
        q /= np.linalg.norm(q)
        R = np.empty((3, 3))
        quaternion_to_rotation(q, R)
        np.testing.assert_allclose(R, RotationMatrix(Quaternion(q)).matrix(), atol=1e-15)


def test_pack_command_rejects_too_many_regions():
    """A command with more regions than a packed command holds is refused, naming the count."""
    wall = plane_wall(np.zeros(3), np.array([0.0, 0.0, 1.0]))
    command = GuideCommand(X_WD=RigidTransform(), regions=(wall,) * (MAX_REGIONS + 1))
    with pytest.raises(ValueError, match=f"at most {MAX_REGIONS} regions, got {MAX_REGIONS + 1}"):
        pack_command(command)


def test_packed_guide_checks_its_size():
    """A PackedGuide of the wrong length is refused with the shape it got."""
    assert PackedGuide().array.shape == (GUIDE_SIZE,)
    with pytest.raises(ValueError, match=r"got shape \(3,\)"):
        PackedGuide(np.zeros(3))


def test_a_packed_guide_drives_the_virtual_robot_as_its_command_does():
    """The virtual robot fed a blended GuideCommand and fed the same command packed (PackedGuide) makes the
    same step, bit for bit."""
    q0 = np.array([0.1, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])
    X0 = tool_pose("lwr4", q0)
    old = GuideCommand(X_WD=X0, null_space=NullSpaceTask(q_opt=q0 + 0.1, posture_gain=0.5))
    moved = RigidTransform(X0.rotation(), X0.translation() + np.array([0.01, 0.0, 0.0]))
    command = GuideCommand(X_WD=moved, stiffness=AxisGains(500.0, 10.0), blend_from=old, blend=0.3)
    steps = []
    for value in (command, PackedGuide(pack_guide(command))):
        robot = AdmittanceVirtualRobot(VirtualRobotConfig(), q0=q0, command=old)
        context = robot.CreateDefaultContext()
        robot.GetInputPort("measured_wrench").FixValue(context, [0.0, 0.1, 0.0, 1.0, -2.0, 0.5])
        robot.GetInputPort("guide_command").FixValue(context, value)
        steps.append(robot.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector())
    np.testing.assert_array_equal(steps[0], steps[1])
    assert guide_part(pack_guide(command), 1).shape == (COMMAND_SIZE,)


@pytest.mark.parametrize("mode", ["none", "admittance", "proxy"])
def test_policy_packed_commands_are_its_commands_packed(mode):
    """BuzzWirePolicy.command is command_into unpacked (one body): packing it again gives command_into's
    array, in every zone, at random ring positions, projections and proxy states (the zones' own tests check
    the commands against the paper's guides)."""
    setup = buzzwire_setup(load_scenario(guides=mode))
    policy, path = setup.policy, setup.path
    out = np.empty(COMMAND_SIZE)
    for _ in range(5):
        p = policy.p_0 + RNG.normal(scale=0.05, size=3)
        s = float(RNG.uniform(-0.01, path.length + 0.01))
        s_proxy = float(RNG.uniform(0.0, path.length))
        X_WP = path.point(s_proxy).X_WP
        V, A = RNG.normal(size=6), RNG.normal(size=6)
        proxy = ProxyState(X_WP, V, A, s_proxy)
        packed_proxy = (X_WP.rotation().matrix(), X_WP.translation(), V, A, s_proxy)
        for zone in Zone:
            expected = pack_command(policy.command(zone, RigidTransform(p), s, proxy))
            policy.command_into(zone, p, s, packed_proxy, out)
            np.testing.assert_allclose(out, expected, atol=1e-15, err_msg=f"{mode}, zone {zone.name}")


def test_kernels_are_cached_with_the_whole_package_as_their_stamp():
    """A kernel's cache is located by the package's locator and stamped with the hash of all the package's
    sources (so an edit of a module it inlines, such as the packing layout, invalidates it); a function
    outside the package is left to numba's own locators."""
    from vg_drake.guides.unified_law import virtual_robot_step
    from vg_drake.jit import PACKAGE_LOCATORS, PackageInTreeLocator, package_fingerprint

    locator = virtual_robot_step._cache._impl.locator
    assert isinstance(locator, PACKAGE_LOCATORS)
    assert locator.get_source_stamp() == package_fingerprint()
    assert PackageInTreeLocator.from_function(test_pack_command_rejects_too_many_regions, __file__) is None


def test_station_tool_motion_is_the_plants_pose_and_velocity():
    """The station's packed ``tool_motion`` holds the plant's own tool pose and spatial velocity
    (CalcPoseInWorld, CalcSpatialVelocityInWorld) to 1e-12 at a random moving state, and X_WT and V_WT are
    exactly its parts."""
    from vg_drake.diagrams.station import make_arm_station
    from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_R, MOTION_V

    station = make_arm_station()
    context = station.CreateDefaultContext()
    plant = station.GetSubsystemByName("plant")
    plant_context = plant.GetMyMutableContextFromRoot(context)
    x = np.r_[RNG.uniform(-1, 1, 7), RNG.uniform(-1, 1, 7)]
    plant.SetPositionsAndVelocities(plant_context, x)
    motion = station.GetOutputPort("tool_motion").Eval(context)
    tool = plant.GetFrameByName("tool_center")
    X = tool.CalcPoseInWorld(plant_context)
    np.testing.assert_allclose(motion[MOTION_P], X.translation(), atol=1e-12)
    np.testing.assert_allclose(motion[MOTION_R].reshape(3, 3), X.rotation().matrix(), atol=1e-12)
    V = tool.CalcSpatialVelocityInWorld(plant_context).get_coeffs()
    np.testing.assert_allclose(motion[MOTION_V], V, atol=1e-12)
    X_WT = station.GetOutputPort("X_WT").Eval(context)
    np.testing.assert_array_equal(X_WT.translation(), motion[MOTION_P])
    np.testing.assert_array_equal(X_WT.rotation().matrix().ravel(), motion[MOTION_R])
    np.testing.assert_array_equal(station.GetOutputPort("V_WT").Eval(context), motion[MOTION_V])


def test_tool_velocities_of_logged_states_are_the_virtual_tools():
    """AdmittanceVirtualRobot.tool_velocities (V_WV from a log of desired_state, what the Buzz-Wire run
    records) equals the V_WV part of the ``virtual_tool`` output at each state, bit for bit, and refuses a
    log of the wrong width."""
    from vg_drake.systems.virtual_robot import TOOL_V

    q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(), q0=q0, command=GuideCommand(X_WD=tool_pose("lwr4", q0))
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    states, expected = [], []
    for _ in range(4):
        x = np.r_[RNG.uniform(-1.5, 1.5, 7), RNG.uniform(-1, 1, 7)]
        context.SetDiscreteState(0, x)
        states.append(x)
        expected.append(robot.GetOutputPort("virtual_tool").Eval(context)[TOOL_V].copy())
    np.testing.assert_array_equal(robot.tool_velocities(np.array(states)), np.array(expected))
    with pytest.raises(ValueError, match="desired_states must be N rows of 14"):
        robot.tool_velocities(np.zeros((3, 7)))


def test_small_kernels_equal_numpy():
    """The per-tick helpers equal their NumPy forms: the damping's power, the zone rule's distance and
    along-tangent offset, the finiteness check (NaN and inf anywhere fail), the watchdog's follow check."""
    from vg_drake.guides.arm_watchdog import arm_follows
    from vg_drake.guides.energy import damping_power
    from vg_drake.robot.spatial import all_finite
    from vg_drake.tasks.buzzwire.zones import distance_and_along

    for _ in range(20):
        V, p, origin = RNG.normal(size=6), RNG.normal(size=3), RNG.normal(size=3)
        direction = RNG.normal(size=3)
        direction /= np.linalg.norm(direction)
        assert damping_power(V, 2.0, 30.0) == pytest.approx(
            2.0 * V[:3] @ V[:3] + 30.0 * V[3:] @ V[3:], rel=1e-14
        )
        distance, along = distance_and_along(p, origin, direction)
        assert distance == pytest.approx(np.linalg.norm(p - origin), rel=1e-14)
        assert along == pytest.approx((p - origin) @ direction, rel=1e-12, abs=1e-15)
        q, q_c, v, bound = RNG.normal(size=7), RNG.normal(size=7), RNG.normal(size=7), RNG.uniform(0.5, 2, 7)
        expected = bool(np.all(np.abs(q_c - q) <= 1.0) and np.all(np.abs(v) <= bound))
        assert arm_follows(q_c, q, v, 1.0, bound) == expected
    assert all_finite(np.arange(6.0))
    for bad in (np.nan, np.inf, -np.inf):
        for k in (0, 5):
            values = np.zeros(7)
            values[k] = bad
            assert not all_finite(values)
            assert not arm_follows(values, np.zeros(7), np.zeros(7), 1.0, np.ones(7))
            assert not arm_follows(np.zeros(7), np.zeros(7), values, 1.0, np.ones(7))


SPECIALIZATIONS = """
import gc
from numba.core.registry import CPUDispatcher
from vg_drake.warm_up import run_commands
run_commands()
for dispatcher in gc.get_objects():
    if isinstance(dispatcher, CPUDispatcher) and dispatcher.py_func.__module__.startswith("vg_drake"):
        print(dispatcher.py_func.__module__, dispatcher.py_func.__qualname__, len(dispatcher.signatures))
"""


def test_every_kernel_is_compiled_once_for_the_commands():
    """In a fresh process that runs what the commands run (the warm-up's runs: Buzz-Wire in its three modes,
    the push at both levels, with and without the filter), every kernel the runs use has exactly one
    specialization: a second one (a caller passing a writable buffer where the others pass a read-only port
    value, vg_drake.jit.read_only) would be a second compile of it on a cold start."""
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-c", SPECIALIZATIONS], capture_output=True, text=True, check=True, timeout=600
    )
    counts = {" ".join(line.split()[:2]): int(line.split()[2]) for line in result.stdout.splitlines()}
    assert counts["vg_drake.guides.unified_law virtual_robot_step"] == 1  # (the runs reached the kernels)
    assert len([name for name, count in counts.items() if count >= 1]) > 20
    assert {name: count for name, count in counts.items() if count > 1} == {}
