"""vg_drake.analysis: the numerical linearisation against Drake's AutoDiff linearisation and against the
matrices derived by hand, and the passivity tests on known cases, on random systems (frequency test and
KYP LMI agree) and on the storage inequality along simulated trajectories."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem

from vg_drake.analysis.linearize import LinearModel, drake_linearize, linearize
from vg_drake.analysis.passivity import frequency_test, kyp_certificate, passivity_report
from vg_drake.analysis.responses import admittance_step, virtual_robot_response
from vg_drake.analysis.subsystems import closed_loop_model, path_proxy_model, virtual_robot_model
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.kinematics import damped_inverse
from vg_drake.robot.models import add_arm_with_tool, tool_pose
from vg_drake.systems.path_proxy import PathProxyConfig
from vg_drake.systems.virtual_robot import VirtualRobotConfig
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.zone_models import buzzwire_zone_models

from .conftest import lwr4_jacobian

Q = np.array([0.1, 0.6, 0.2, -1.4, 0.3, -0.6, 0.1])
H = 0.001


def mass_damper_spring(m, d, k) -> LinearModel:
    """m x'' + d x' + k x = F, output x': the admittance s / (m s^2 + d s + k)."""
    return LinearModel(
        np.array([[0.0, 1.0], [-k / m, -d / m]]),
        np.array([[0.0], [1.0 / m]]),
        np.array([[0.0, 1.0]]),
        np.zeros((1, 1)),
    )


# -- linearisation ------------------------------------------------------------------------------------------


def test_linearize_matches_drake_autodiff_on_the_arm():
    """The continuous LWR 4+ MultibodyPlant (a C++ system with AutoDiff) away from equilibrium: central
    differences agree with Drake's FirstOrderTaylorApproximation to 1e-6 relative."""
    plant = MultibodyPlant(0.0)
    add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q)
    plant.SetVelocities(context, np.full(7, 0.1))
    plant.get_actuation_input_port().FixValue(context, np.ones(7))
    u, y = plant.get_actuation_input_port().get_name(), plant.get_state_output_port().get_name()
    reference = drake_linearize(plant, context, u, y)
    ours = linearize(plant, context, [u], [y])
    for name in "ABCD":
        a, b = getattr(ours, name), getattr(reference, name)
        assert np.abs(a - b).max() <= 1e-6 * max(1.0, np.abs(b).max()), name


def test_linearize_recovers_discrete_linear_systems_with_stacked_groups():
    """A diagram of two discrete LinearSystems (two state groups, two inputs, two outputs): the model is
    exactly theirs, block-diagonal, to 1e-9."""
    rng = np.random.default_rng(0)
    blocks = [
        (
            rng.normal(size=(n, n)) * 0.3,
            rng.normal(size=(n, 1)),
            rng.normal(size=(1, n)),
            rng.normal(size=(1, 1)),
        )
        for n in (2, 3)
    ]
    builder = DiagramBuilder()
    for i, (A, B, C, D) in enumerate(blocks):
        system = builder.AddNamedSystem(f"s{i}", LinearSystem(A, B, C, D, H))
        builder.ExportInput(system.get_input_port(), f"u{i}")
        builder.ExportOutput(system.get_output_port(), f"y{i}")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    for i in range(2):
        diagram.GetInputPort(f"u{i}").FixValue(context, [0.3])
    model = linearize(diagram, context, ["u0", "u1"], ["y0", "y1"])
    for name, index in zip("ABCD", range(4), strict=True):
        np.testing.assert_allclose(
            getattr(model, name), scipy.linalg.block_diag(*(b[index] for b in blocks)), atol=1e-9
        )
    assert model.time_step == H


# -- the framework's sub-systems against the matrices derived by hand ---------------------------------------

COMMAND = GuideCommand(X_WD=tool_pose("lwr4", Q))
J = lwr4_jacobian(Q)
J_PINV = damped_inverse(J).pinv
D_INV = np.diag(1.0 / COMMAND.damping.vector())
K = np.diag(COMMAND.stiffness.vector())
M_INV = np.diag(1.0 / COMMAND.mass.vector())
A_VELOCITY = -J_PINV @ D_INV @ K @ J  # q' = J^# D^-1 (F + K e(q)), de/dq = -J at e = 0


def close(a, b, rtol=1e-7):
    np.testing.assert_allclose(a, b, atol=rtol * max(1.0, np.abs(b).max()))


def test_velocity_level_virtual_robot_is_the_hand_derived_model():
    """Continuous velocity level: A = -J^# D^-1 K J, B = J^# D^-1, C = J A, D = J J^# D^-1; in task
    coordinates J A J^# = -D^-1 K, per axis the paper's A = -K/D."""
    model = virtual_robot_model(VirtualRobotConfig(time_step=0.0), Q, COMMAND)
    close(model.A, A_VELOCITY)
    close(model.B, J_PINV @ D_INV)
    close(model.C, J @ A_VELOCITY)
    close(model.D, J @ J_PINV @ D_INV)
    close(J @ model.A @ J_PINV, -D_INV @ K)
    assert (J @ model.A @ J_PINV)[3, 3] == pytest.approx(-2000.0 / 20.0, rel=1e-7)


def test_sampled_velocity_level_virtual_robot_is_the_hand_derived_model():
    """1 kHz: state [q; v] with v[k+1] = J^# D^-1 (F + K e(q[k])) and q[k+1] = q[k] + h v[k+1], so
    A = [[I + h A_c, 0], [A_c, 0]], B = [h B_c; B_c]; the output V_WV = J v: C = [0, J], D = 0."""
    model = virtual_robot_model(VirtualRobotConfig(time_step=H), Q, COMMAND)
    assert model.time_step == H
    zero = np.zeros((7, 7))
    close(model.A, np.block([[np.eye(7) + H * A_VELOCITY, zero], [A_VELOCITY, zero]]))
    close(model.B, np.vstack([H * J_PINV @ D_INV, J_PINV @ D_INV]))
    close(model.C, np.hstack([np.zeros((6, 7)), J]))
    close(model.D, np.zeros((6, 6)))


def test_force_filter_and_acceleration_level_are_the_hand_derived_models():
    """With the force filter (state [q; F_hat], Eq. 18: F_hat' = (D/M) (F - F_hat)) and at the acceleration
    level (state [q; v], q'' = J^# M^-1 (F - D J v + K e) - c (I - J^# J) v, Eq. 11 and 22)."""
    filtered = virtual_robot_model(VirtualRobotConfig(time_step=0.0, force_filter=True), Q, COMMAND)
    rate = np.diag(COMMAND.damping.vector() / COMMAND.mass.vector())
    close(filtered.A, np.block([[A_VELOCITY, J_PINV @ D_INV], [np.zeros((6, 7)), -rate]]))
    close(filtered.B, np.vstack([np.zeros((7, 6)), rate]))
    config = VirtualRobotConfig(time_step=0.0, level="acceleration")
    model = virtual_robot_model(config, Q, COMMAND)
    null = np.eye(7) - J_PINV @ J
    D = np.diag(COMMAND.damping.vector())
    expected = np.block(
        [
            [np.zeros((7, 7)), np.eye(7)],
            [-J_PINV @ M_INV @ K @ J, -J_PINV @ M_INV @ D @ J - config.self_motion_damping * null],
        ]
    )
    close(model.A, expected, rtol=1e-8)
    close(model.B, np.vstack([np.zeros((7, 6)), J_PINV @ M_INV]))


def test_path_proxy_is_the_hand_derived_model():
    """Continuous Eq. 49 at rest: state [s, s_dot], A = [[0, 1], [0, -b_s/m_s]], B = [0; k_s J_s^T / m_s],
    V_WP = J_s s_dot: C = [0, J_s], D = 0."""
    u = np.linspace(0.0, 1.0, 200)
    path = RbfPath.fit(
        np.c_[0.5 + 0.1 * np.cos(np.pi * u), 0.1 * np.sin(np.pi * u), np.full(200, 0.4)], num_kernels=15
    )
    config = PathProxyConfig(time_step=0.0, mass=0.5, damping=20.0, force_gain=2.0)
    model = path_proxy_model(path, config, s=0.1)
    J_s = path.point(0.1).J_s
    close(model.A, np.array([[0.0, 1.0], [0.0, -40.0]]))
    close(model.B, np.vstack([np.zeros(6), 2.0 * J_s / 0.5]))
    close(model.C, np.c_[np.zeros(6), J_s])
    close(model.D, np.zeros((6, 6)))


# -- passivity ----------------------------------------------------------------------------------------------


def test_mass_damper_spring_is_passive_and_negative_damping_is_not():
    """s / (m s^2 + d s + k): Re G(jw) = d w^2 / |k - m w^2 + j d w|^2, of the sign of d. Positive gains:
    a storage matrix, which is the energy's (x^T P x proportional to k x^2 + m v^2, checked to 1e-4);
    negative damping: no certificate and a failing frequency, where He G is indeed negative."""
    m, d, k = 0.05, 20.0, 2000.0
    report = passivity_report(mass_damper_spring(m, d, k))
    assert report.passive and report.tests_agree
    P = report.kyp.P
    # Any storage of this system is a multiple of the energy (m v^2 + k x^2)/2 (the storage of a lossless-
    # plus-damper system is unique up to scale here); the off-diagonal must vanish.
    assert abs(P[0, 1]) <= 1e-4 * P[0, 0]
    assert P[0, 0] / P[1, 1] == pytest.approx(k / m, rel=1e-4)
    negative = passivity_report(mass_damper_spring(m, -d, k))
    assert not negative.passive and negative.tests_agree
    w = negative.frequency.omega_rad_per_s
    assert np.isfinite(w) and w > 0
    G = mass_damper_spring(m, -d, k).frequency_response([w])[0, 0, 0]
    assert G.real < 0 and G.real == pytest.approx(negative.frequency.min_eigenvalue, rel=1e-6)


def random_model(rng, n, m, discrete: bool) -> LinearModel:
    A = rng.normal(size=(n, n))
    if discrete:
        A *= rng.uniform(0.3, 0.95) / max(np.abs(np.linalg.eigvals(A)))
    else:
        A -= (max(np.linalg.eigvals(A).real) + rng.uniform(0.1, 2.0)) * np.eye(n)
    C = rng.normal(size=(m, n))
    # B near C^T makes passivity likely, a random B unlikely: both verdicts occur.
    B = C.T * rng.uniform(0.5, 1.5) + rng.normal(size=(n, m)) * rng.uniform(0.0, 3.0)
    D = np.eye(m) * rng.uniform(0.5, 3.0) + rng.normal(size=(m, m)) * 0.2
    return LinearModel(A, B, C, D, H if discrete else 0.0)


@pytest.mark.parametrize("discrete", [False, True])
def test_lmi_and_frequency_tests_agree_on_random_stable_systems(discrete):
    """Forty random stable systems (3 states, 2 ports): wherever the frequency test decides by a margin
    (|min eig He G| > 1e-3), the KYP LMI agrees, and both verdicts occur at least five times each."""
    rng = np.random.default_rng(7 if discrete else 3)
    verdicts = []
    for _ in range(40):
        model = random_model(rng, 3, 2, discrete)
        frequency = frequency_test(model)
        if abs(frequency.min_eigenvalue) <= 1e-3:
            continue
        assert kyp_certificate(model).passive == frequency.passive
        verdicts.append(frequency.passive)
    assert sum(verdicts) >= 5 and len(verdicts) - sum(verdicts) >= 5


def test_storage_function_bounds_the_energy_along_random_inputs():
    """With the certificate's P, V = x^T P x / 2 satisfies V(x[k]) - V(x[0]) <= sum of u . y (discrete
    KYP: for any input), checked along 20 random input sequences of 500 steps from random initial states;
    and the bound is not loose by orders of magnitude (the supplied energy is within 100x of the rise of
    V somewhere)."""
    rng = np.random.default_rng(11)
    model = None
    while model is None:
        candidate = random_model(rng, 3, 2, discrete=True)
        if frequency_test(candidate).min_eigenvalue > 1e-2:
            model = candidate
    P = kyp_certificate(model).P
    tightest = np.inf
    for _ in range(20):
        x = rng.normal(size=3)
        V0, supplied = 0.5 * x @ P @ x, 0.0
        for _ in range(500):
            u = rng.normal(size=2)
            y = model.C @ x + model.D @ u
            supplied += u @ y
            x = model.A @ x + model.B @ u
            rise = 0.5 * x @ P @ x - V0
            assert rise <= supplied + 1e-7 * (1 + abs(supplied))
            if rise > 1e-3:
                tightest = min(tightest, supplied / rise)
    assert tightest < 100.0


def test_ideal_virtual_robot_is_passive_in_both_levels():
    """The continuous virtual robot (velocity level, with the force filter, acceleration level), force ->
    velocity at the hand port: certified passive (its self-motion, which the port neither drives nor sees,
    is set aside)."""
    for config in (
        VirtualRobotConfig(time_step=0.0),
        VirtualRobotConfig(time_step=0.0, force_filter=True),
        VirtualRobotConfig(time_step=0.0, level="acceleration"),
    ):
        report = passivity_report(virtual_robot_model(config, Q, COMMAND))
        assert report.passive and report.tests_agree, (config, report.summary())


@pytest.mark.slow
def test_sampled_loop_with_the_stiff_arm_loses_passivity_at_high_frequency():
    """The 1 kHz implementation from the hand wrench to the real tool velocity (F/T sensor, sampled
    virtual robot, 40 Hz position loop of the MultibodyPlant arm), translational port: passive at low
    frequency but not above some tens of hertz, where the sensor's and the position loop's lag turn the
    phase past 90 degrees (measured: 91 Hz with the force filter); the LMI finds no storage either."""
    full = closed_loop_model(VirtualRobotConfig(force_filter=True), StationConfig())
    model = LinearModel(full.A, full.B[:, 3:], full.C[3:], full.D[3:, 3:], full.time_step)
    report = passivity_report(model)
    assert not report.passive and report.tests_agree
    assert report.frequency.stable
    assert 2 * np.pi * 20 < report.frequency.omega_rad_per_s < np.pi / H
    G = model.without_hidden_boundary_modes().frequency_response([2 * np.pi * 1.0])[0]
    assert np.linalg.eigvalsh(0.5 * (G + G.conj().T))[0] > 0


@pytest.mark.parametrize(
    "config, force_filter",
    [
        (VirtualRobotConfig(time_step=H), False),
        (VirtualRobotConfig(time_step=H, force_filter=True), True),
        (VirtualRobotConfig(time_step=H, level="acceleration"), False),
    ],
)
def test_simulated_step_responses_follow_the_closed_forms(config, force_filter):
    """The virtual robot alone under a 2 N push, M = 1 kg, D = 20 N s/m, K = 200 N/m, at 1 kHz: within 2 %
    of the final displacement of Eq. 17, 20 and 13 (the sampling's error: K h / D = 1 %). The law's own
    response: the joint-acceleration bound (a safety limit that a force step reaches) is off."""
    config = replace(config, joint_acceleration_limit=[np.inf] * 7)
    command = GuideCommand(
        X_WD=tool_pose("lwr4", Q),
        mass=AxisGains(1.0, 0.05),
        damping=AxisGains(20.0, 2.0),
        stiffness=AxisGains(200.0, 50.0),
    )
    t, p = virtual_robot_response(config, command, [0, 0, 0, 2.0, 0, 0], 0.5, Q)
    x = p[:, 0] - tool_pose("lwr4", Q).translation()[0]
    expected = admittance_step(config.level, 1.0, 20.0, 200.0, 2.0, t, force_filter)
    np.testing.assert_allclose(x, expected, atol=0.02 * 2.0 / 200.0)


def test_buzzwire_zone_commands_are_certified_or_refuted():
    """Continuous, velocity level with the filter: zones B and C (springs and dead-zones only) get a
    verified storage matrix; zone A does not, and the frequency test shows where: at low frequency, where
    the posture task's virtual force (Eq. 25-26, 54) drives the tool, an active element by design."""
    models = buzzwire_zone_models(load_scenario(guides="admittance"), 0.0)
    assert kyp_certificate(models["B"]).passive and kyp_certificate(models["C"]).passive
    zone_a = passivity_report(models["A"])
    assert not zone_a.passive and zone_a.tests_agree
    assert zone_a.frequency.omega_rad_per_s < 2 * np.pi * 1.0
