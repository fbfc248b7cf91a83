"""Certificates that hold: the strict KYP verification, the onset and bands of the frequency test, the
verdict when the two tests disagree, linearisation at rest, and the models' conversion to Drake."""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Linearize

from vg_drake.analysis.linearize import LinearModel, NotAtRestError, linearize, rest_point
from vg_drake.analysis.passivity import (
    FrequencyResult,
    KypResult,
    PassivityReport,
    certificate_residual,
    frequency_test,
    kyp_certificate,
    passivity_report,
    verify_certificate,
)
from vg_drake.analysis.subsystems import REST_TOLERANCE, virtual_robot_model
from vg_drake.guides.command import GuideCommand
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig
from vg_drake.tasks.buzzwire.passivity_report import ANALYSIS_Q, passivity_rows, standard_models
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.zone_models import buzzwire_zone_models

H = 0.001


def boundary_model(margin: float, *, discrete: bool = False, ports: int = 2, seed: int = 0) -> LinearModel:
    """``G(s) = (1 + margin) I - Q diag(g(s)) Q^T`` with ``g(s) = 2 s / (s^2 + 2 s + 1)`` per port and a
    random rotation Q: ``Re g(j w) = 4 w^2 / ((1 - w^2)^2 + 4 w^2)`` peaks at 1 for w = 1, so the smallest
    eigenvalue of He G is ``margin``, at 1 rad/s. The state is put in badly scaled coordinates (1e-3 to
    1e3); ``discrete``: the Tustin transform at 0.1 s, which maps the j w axis onto the unit circle and so
    keeps the minimum (at a warped frequency)."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(ports, ports)))
    A1, B1, C1 = np.array([[0.0, 1.0], [-1.0, -2.0]]), np.array([[0.0], [1.0]]), np.array([[0.0, -2.0]])
    A = np.kron(np.eye(ports), A1)
    B = np.kron(np.eye(ports), B1) @ Q.T
    C = Q @ np.kron(np.eye(ports), C1)
    D = (1.0 + margin) * np.eye(ports)
    S = np.diag(np.geomspace(1e-3, 1e3, 2 * ports))
    A, B, C = np.linalg.solve(S, A @ S), np.linalg.solve(S, B), C @ S
    if discrete:
        A, B, C, D, _ = scipy.signal.cont2discrete((A, B, C, D), 0.1, method="bilinear")
        return LinearModel(A, B, C, D, 0.1)
    return LinearModel(A, B, C, D)


@pytest.mark.parametrize("discrete", [False, True])
@pytest.mark.parametrize("ports", [1, 3])
def test_systems_within_1e_4_of_the_boundary_are_certified_inside_and_refuted_outside(discrete, ports):
    """The boundary family above, 1e-4 on either side: inside, both tests say passive and the storage
    matrix passes the strict check; outside, both refute it, and the frequency test finds the band around
    the minimum (1 rad/s, warped by the Tustin map when discrete)."""
    w_min = 2.0 / 0.1 * math.tan(1.0 * 0.1 / 2.0) if discrete else 1.0
    inside = passivity_report(boundary_model(1e-4, discrete=discrete, ports=ports))
    assert inside.verdict == "passive", inside.summary()
    assert inside.frequency.min_eigenvalue == pytest.approx(1e-4, rel=1e-5)
    assert inside.kyp.residual <= 1e-8
    outside = passivity_report(boundary_model(-1e-4, discrete=discrete, ports=ports))
    assert outside.verdict == "not passive", outside.summary()
    assert not outside.kyp.passive
    assert outside.frequency.min_eigenvalue == pytest.approx(-1e-4, rel=1e-5)
    ((low, high),) = outside.frequency.bands
    assert low < w_min < high
    assert outside.frequency.onset_rad_per_s == low
    # The band's edges are where Re g = 1 + margin... of the warped g: He G crosses -tolerance there.
    for edge in (low, high):
        G = boundary_model(-1e-4, discrete=discrete, ports=ports).frequency_response([edge])[0]
        value = np.linalg.eigvalsh(0.5 * (G + G.conj().T))[0]
        assert abs(value + outside.frequency.tolerance) <= 1e-9


@pytest.mark.parametrize("mass, damping, stiffness", [(1.0, 2.0, 4.0), (0.05, 20.0, 2000.0)])
def test_a_slightly_unstable_slow_mode_is_refuted_however_small(mass, damping, stiffness):
    """A passive mass-damper-spring (|A| about 5, and 4e4 as the virtual robot's) beside a slow mode
    growing at +2.5e-3 1/s that the port excites and sees weakly (the kind of point the old,
    |P| |A|^2-relative check let through): "not passive" by both tests, also where the mode lies within the
    stability boundary's band of the fast model (then it is kept, and its growth seen); and every P built
    from the passive part's energy fails the strict check by far more than its tolerance."""
    m, d, k, growth, coupling = mass, damping, stiffness, 2.5e-3, 1e-3
    A = np.array([[0.0, 1.0, 0.0], [-k / m, -d / m, 0.0], [0.0, 0.0, growth]])
    B = np.array([[0.0], [1.0 / m], [coupling]])
    C = np.array([[0.0, 1.0, coupling]])
    model = LinearModel(A, B, C, np.zeros((1, 1)))
    report = passivity_report(model)
    assert report.verdict == "not passive" and not report.frequency.stable
    energy = np.diag([k, m, 1.0])  # the passive part's energy, any weight on the slow mode
    for weight in (1e-6, 1.0, 1e6):
        P = energy.copy()
        P[2, 2] = weight
        assert certificate_residual(model, P) > 1e-6
        assert not verify_certificate(model, P)


def test_certificate_residual_does_not_change_with_coordinates_or_port_scale():
    """For a certified model, the residual at P is the same (to 1e-9) after a change of state coordinates
    x = T z (P -> T^T P T) and after scaling the port by 1e3 (P -> 1e3 P): the test is invariant."""
    model = boundary_model(1e-2, ports=2)
    P = kyp_certificate(model).P
    base = certificate_residual(model, P)
    T = np.random.default_rng(1).normal(size=(4, 4)) + 3 * np.eye(4)
    moved = LinearModel(np.linalg.solve(T, model.A @ T), np.linalg.solve(T, model.B), model.C @ T, model.D)
    assert certificate_residual(moved, T.T @ P @ T) == pytest.approx(base, abs=1e-9)
    scaled = LinearModel(model.A, model.B * 1e3, model.C, model.D * 1e3)
    assert certificate_residual(scaled, 1e3 * P) == pytest.approx(base, abs=1e-9)
    singular = P.copy()
    singular[0] = singular[:, 0] = 0.0
    assert certificate_residual(model, singular) == math.inf


def test_tests_that_disagree_give_undecided_with_both_figures():
    """A report whose frequency test passes but whose LMI found no storage (or the reverse) is
    "undecided", never "passive", and its summary names the minimum and the certificate's status."""
    passing = FrequencyResult(1e-3, 2.0, True, 1e-9)
    failing = FrequencyResult(-1e-3, 2.0, True, 1e-9, ((1.0, 3.0),))
    certified = KypResult(np.eye(2), "Clarabel", "SolutionResult.kSolutionFound", 1e-12)
    none = KypResult(None, "SCS", "SolutionResult.kSolutionFound, but the LMI does not hold at its P", 1e-3)
    for frequency, kyp in ((passing, none), (failing, certified)):
        report = PassivityReport(frequency, kyp)
        assert report.verdict == "undecided" and not report.passive
        assert "min eig He G" in report.summary() and kyp.solver in report.summary()
    assert PassivityReport(passing, certified).verdict == "passive"
    assert PassivityReport(failing, none).verdict == "not passive"


def test_onset_of_the_sampled_velocity_level_is_the_analytic_one():
    """The 1 kHz velocity-level virtual robot, translational port, K = 2000 N/m, D = 20 N s/m: per axis
    ``G(z) = z^-1 (z - 1) / (D (z - a))``, a = 1 - h K / D, whose real part vanishes where
    ``cos(w h) = (a - 1) / 2`` (258.0 Hz) and stays negative up to Nyquist. The frequency test's onset
    and band agree to 1e-6."""
    command = GuideCommand(X_WD=tool_pose("lwr4", ANALYSIS_Q))
    model = virtual_robot_model(VirtualRobotConfig(time_step=H), ANALYSIS_Q, command).port(range(3, 6))
    a = 1.0 - H * 2000.0 / 20.0
    onset = math.acos((a - 1.0) / 2.0) / H
    result = frequency_test(model)
    ((low, high),) = result.bands
    assert low == pytest.approx(onset, rel=1e-6)
    assert high == pytest.approx(math.pi / H, rel=1e-9)
    assert onset / (2 * math.pi) == pytest.approx(258.0, abs=0.05)


def test_linearize_refuses_a_point_not_at_rest_and_rest_point_finds_one():
    """The zone-A command at the operator's start: the posture task's virtual force moves the tool, so
    linearize with a rest tolerance raises NotAtRestError naming the residual; rest_point brings the state to
    rest (residual <= 1e-10), after which linearize accepts it and the model's residual is that small."""
    setup_models = buzzwire_zone_models(load_scenario(guides="admittance"))
    zone_a = setup_models["A"]
    assert zone_a.rest_residual <= REST_TOLERANCE
    q_start = zone_a.x0[:7] + 0.05  # off the rest point
    command = GuideCommand(X_WD=tool_pose("lwr4", ANALYSIS_Q))
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(time_step=0.0, wrench_frame="world"), q0=q_start, command=command
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    robot.GetInputPort("external_torque").FixValue(context, np.zeros(7))
    with pytest.raises(NotAtRestError, match="not at rest") as raised:
        linearize(robot, context, ["measured_wrench"], ["V_WV"], rest_tolerance=1e-9)
    assert raised.value.residual > 1e-3
    assert rest_point(robot, context, tolerance=1e-10) <= 1e-10
    model = linearize(robot, context, ["measured_wrench"], ["V_WV"], rest_tolerance=1e-9)
    assert model.rest_residual <= 1e-10
    # At rest, the spring's pose error is zero: the tool is back at X_WD.
    X_WV = robot.GetOutputPort("X_WV").Eval(context)
    np.testing.assert_allclose(X_WV.translation(), command.X_WD.translation(), atol=1e-9)


def test_bad_rest_arguments_are_refused():
    """Every bad argument of rest_point and linearize's rest_tolerance raises ValueError naming it."""
    command = GuideCommand(X_WD=tool_pose("lwr4", ANALYSIS_Q))
    robot = AdmittanceVirtualRobot(VirtualRobotConfig(time_step=0.0), q0=ANALYSIS_Q, command=command)
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    robot.GetInputPort("external_torque").FixValue(context, np.zeros(7))
    with pytest.raises(ValueError, match="tolerance must be positive, got -1"):
        rest_point(robot, context, tolerance=-1)
    with pytest.raises(ValueError, match="settle_s must be >= 0, got nan"):
        rest_point(robot, context, settle_s=math.nan)
    with pytest.raises(ValueError, match="rest_tolerance must be positive, got 0"):
        linearize(robot, context, ["measured_wrench"], ["V_WV"], rest_tolerance=0)
    with pytest.raises(ValueError, match="indices must select ports"):
        LinearModel(np.zeros((1, 1)), np.zeros((1, 2)), np.zeros((2, 1)), np.zeros((2, 2))).port([2])


@pytest.mark.parametrize("time_step", [0.0, H])
def test_linear_model_to_drake_simulates_as_its_matrices_and_linearizes_back(time_step):
    """to_drake() is Drake's LinearSystem: simulated under a constant input it follows the model's own
    recursion (discrete, exact to 1e-12) or the analytic step (continuous, 1e-7), and Drake's Linearize of
    it at the origin returns the same matrices."""
    model = boundary_model(0.5, ports=2, discrete=False)
    if time_step:
        A, B, C, D, _ = scipy.signal.cont2discrete((model.A, model.B, model.C, model.D), time_step)
        model = LinearModel(A, B, C, D, time_step)
    builder = DiagramBuilder()
    system = builder.AddSystem(model.to_drake())
    u = np.array([0.3, -0.7])
    source = builder.AddSystem(ConstantVectorSource(u))
    builder.Connect(source.get_output_port(), system.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-12)
    simulator.AdvanceTo(0.05)
    context = system.GetMyContextFromRoot(simulator.get_context())
    if time_step:
        x = np.zeros(4)
        for _ in range(round(0.05 / time_step)):
            x = model.A @ x + model.B @ u
        expected, tolerance = x, 1e-12
        state = context.get_discrete_state_vector().CopyToVector()
    else:
        expected = np.linalg.solve(model.A, (scipy.linalg.expm(model.A * 0.05) - np.eye(4)) @ model.B @ u)
        tolerance = 1e-7 * max(1.0, np.abs(expected).max())
        state = context.get_continuous_state_vector().CopyToVector()
    np.testing.assert_allclose(state, expected, atol=tolerance)
    alone = model.to_drake()
    alone_context = alone.CreateDefaultContext()
    alone.get_input_port().FixValue(alone_context, np.zeros(2))
    back = Linearize(alone, alone_context)
    for name in "ABCD":
        np.testing.assert_allclose(getattr(back, name)(), getattr(model, name), atol=1e-12)


def test_zone_models_are_taken_at_rest_with_verdicts_both_tests_confirm():
    """Every Buzz-Wire zone model (both on-wire modes) is at rest to REST_TOLERANCE; at the translational
    port zones A, B and C are certified; as 6-ports A is refuted by both tests (the posture task's virtual
    force is active at low frequency) and B and the tangent guide's C are certified by both."""
    models = buzzwire_zone_models(load_scenario(guides="admittance"))
    models["C (proxy)"] = buzzwire_zone_models(load_scenario(guides="proxy"))["C"]
    rows = {(row.model, row.port): row.report for row in passivity_rows(models)}
    for name, model in models.items():
        assert model.rest_residual <= REST_TOLERANCE, name
        assert rows[(name, "translation")].verdict == "passive", (name, rows[(name, "translation")].summary())
    assert rows[("A", "6-port")].verdict == "not passive"
    assert rows[("A", "6-port")].frequency.onset_rad_per_s == 0.0
    assert rows[("B", "6-port")].verdict == "passive"
    assert rows[("C", "6-port")].verdict == "passive"


def test_documented_passivity_table_is_what_the_analysis_computes():
    """Every row of docs/analysis.md's passivity table for the models without the arm (those with it take a
    minute: `vg-drake passivity` computes them) has the verdict, onset and bands that
    passivity_rows computes now."""
    readme = (Path(__file__).resolve().parents[1] / "docs" / "analysis.md").read_text()
    table = {}
    for line in readme.splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) == 7 and cells[1] in ("translation", "6-port"):
            table[(cells[0], cells[1])] = cells[2:5]
    rows = passivity_rows(standard_models(include_arm=False))
    assert len(rows) >= 20
    for row in rows:
        assert table[(row.model, row.port)] == row.cells()[2:5], row.model
