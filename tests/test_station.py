"""ArmStation: stiff position control, the F/T sensor from the simulated physics, tau_ext."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.robot.spatial import shift_wrench

from .conftest import station_with_inputs

Q0 = np.array(StationConfig().q0)
GRAVITY = np.array([0.0, 0.0, -9.81])
PUSH = np.array([0.0, 0.0, 0.0, 20.0, 0.0, 0.0])  # 20 N along W x at the ring centre


def hold(q=Q0):
    return np.concatenate([q, np.zeros(7)])


def tool_geometry(station, station_context):
    """X_WS, p_ST_S and the tool body's mass/com from the plant at the current state."""
    plant = station.GetSubsystemByName("plant")
    plant_context = station.GetMutableSubsystemContext(plant, station_context)
    sensor = plant.GetFrameByName("ring_tool")
    tool = plant.GetFrameByName("tool_center")
    return plant, plant_context, sensor, tool


def expected_reading_S(station, station_context, F_T_W):
    """The hand wrench F_T_W moved to S and expressed in S, at the arm's actual pose."""
    _, plant_context, sensor, tool = tool_geometry(station, station_context)
    R_WS = sensor.CalcPoseInWorld(plant_context).rotation().matrix()
    p_ST_S = tool.CalcPose(plant_context, sensor).translation()
    F_T_S = np.concatenate([R_WS.T @ F_T_W[:3], R_WS.T @ F_T_W[3:]])
    return shift_wrench(F_T_S, -p_ST_S)


def test_ports_and_sizes():
    """The station exports the named ports with the documented sizes."""
    station = make_arm_station()
    assert station.get_name() == "arm_station"
    assert station.GetInputPort("desired_state").size() == 14
    assert station.GetInputPort("applied_wrench").size() == 6
    for name, size in [
        ("measured_state", 14),
        ("V_WT", 6),
        ("tool_motion", 18),
        ("measured_wrench", 6),
        ("external_torque", 7),
    ]:
        assert station.GetOutputPort(name).size() == size
    station.GetOutputPort("X_WT")
    station.GetOutputPort("query_object")


@pytest.mark.parametrize("arm", ["lwr4", "iiwa14"])
def test_constant_push_deviates_less_than_a_millimetre(arm):
    """A 20 N push on the tool moves it < 1 mm from where q_d puts it, at all times over 1 s."""
    station = make_arm_station(StationConfig(arm=arm))
    simulator, context = station_with_inputs(station, hold(), PUSH)
    X_WT_d = RigidTransform(station.GetOutputPort("X_WT").Eval(context))
    worst = 0.0
    for t in np.linspace(0.01, 1.0, 100):
        simulator.AdvanceTo(t)
        p = station.GetOutputPort("X_WT").Eval(context).translation()
        worst = max(worst, np.linalg.norm(p - X_WT_d.translation()))
    assert worst < 1e-3
    assert worst > 1e-5  # the push is felt at all: the arm is stiff, not rigid


def test_raw_reading_without_hand_is_tool_weight():
    """With no hand force, the uncompensated F/T reading equals the tool's weight (at S, in S)."""
    station = make_arm_station(StationConfig(ft_compensation="none"))
    simulator, context = station_with_inputs(station, hold(), np.zeros(6))
    simulator.AdvanceTo(0.5)
    _, plant_context, sensor, _ = tool_geometry(station, context)
    body = sensor.body()
    mass = body.default_mass()
    p_SCm = body.default_com()
    R_WS = sensor.CalcPoseInWorld(plant_context).rotation().matrix()
    f_S = R_WS.T @ (mass * GRAVITY)
    expected = np.concatenate([np.cross(p_SCm, f_S), f_S])
    np.testing.assert_allclose(station.GetOutputPort("measured_wrench").Eval(context), expected, atol=1e-6)
    assert mass == pytest.approx(0.30)


@pytest.mark.parametrize("compensation", ["gravity", "gravity_and_inertia"])
def test_compensated_reading_at_rest_is_the_hand_wrench(compensation):
    """At rest under a push and a twist, the compensated reading is the hand wrench (within 1e-6)."""
    F_T_W = np.array([0.3, -0.2, 0.1, 12.0, -7.0, 5.0])
    station = make_arm_station(StationConfig(ft_compensation=compensation))
    simulator, context = station_with_inputs(station, hold(), F_T_W)
    simulator.AdvanceTo(1.0)
    np.testing.assert_allclose(
        station.GetOutputPort("measured_wrench").Eval(context),
        expected_reading_S(station, context, F_T_W),
        atol=1e-6,
    )


def test_inertia_compensation_removes_the_tool_inertial_wrench():
    """Shaking the arm without a hand: the inertia-compensated reading stays near zero while the
    gravity-only one shows the tool's m*a (the inertia term is what removes it)."""
    amplitude, omega = (
        0.3,
        2 * np.pi * 2.0,
    )  # rad, rad/s on joints 2, 4, 6: tool accelerations ~ m/s^2

    def desired(t):
        wave = np.zeros(7)
        wave[[1, 3, 5]] = amplitude * np.sin(omega * t)
        dwave = np.zeros(7)
        dwave[[1, 3, 5]] = amplitude * omega * np.cos(omega * t)
        return np.concatenate([Q0 + wave, dwave])

    peaks = {}
    for compensation in ["gravity", "gravity_and_inertia"]:
        station = make_arm_station(StationConfig(ft_compensation=compensation))
        simulator, context = station_with_inputs(station, desired, np.zeros(6))
        worst = 0.0
        for t in np.arange(0.2, 1.2, 0.01):
            simulator.AdvanceTo(t)
            worst = max(worst, np.linalg.norm(station.GetOutputPort("measured_wrench").Eval(context)[3:]))
        peaks[compensation] = worst
    assert peaks["gravity"] > 1.0  # m a of the 0.3 kg tool under several m/s^2
    assert peaks["gravity_and_inertia"] < 0.05 * peaks["gravity"]


def test_external_torque_at_rest_is_jacobian_transpose_of_the_push():
    """tau_ext equals J_T^T F_T_W at rest (Eq. 2), within 1e-3 N m."""
    F_T_W = np.array([0.0, 0.5, 0.0, 15.0, 5.0, -10.0])
    station = make_arm_station()
    simulator, context = station_with_inputs(station, hold(), F_T_W)
    simulator.AdvanceTo(1.0)
    plant, plant_context, _, tool = tool_geometry(station, context)
    J = plant.CalcJacobianSpatialVelocity(
        plant_context,
        JacobianWrtVariable.kV,
        tool,
        np.zeros(3),
        plant.world_frame(),
        plant.world_frame(),
    )
    np.testing.assert_allclose(station.GetOutputPort("external_torque").Eval(context), J.T @ F_T_W, atol=1e-3)
    assert np.linalg.norm(J.T @ F_T_W) > 1.0


class _StateReader(LeafSystem):
    """Records, at each 1 kHz update, the station's measured state as a discrete update reads it."""

    def __init__(self):
        super().__init__()
        self.seen = []
        self._state = self.DeclareVectorInputPort("measured_state", 14)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.001, 0.0, self._update)

    def _update(self, context, discrete_state) -> None:
        self.seen.append(self._state.Eval(context).copy())


def test_other_systems_update_on_the_stepped_plant_state():
    """The discrete plant (sampled output ports) steps first at each time stamp: a discrete update at t_k
    reads the state a logger samples at t_(k+1), x_(k+1), while the plant's step used the inputs at x_k. So
    the virtual robot steps on the F/T reading of the step just taken (the one-tick delay the coupled-loop
    model has), and a monitor updating at t_k would see the stepped state (why the Buzz-Wire port energy is
    summed from loggers). Exactly equal: the same values."""
    builder = DiagramBuilder()
    station = builder.AddSystem(make_arm_station(StationConfig()))
    q_d = np.array(StationConfig().q0) + 0.2 * np.eye(7)[0]
    desired = builder.AddSystem(ConstantVectorSource(np.r_[q_d, np.zeros(7)]))
    builder.Connect(desired.get_output_port(), station.GetInputPort("desired_state"))
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port(),
        station.GetInputPort("applied_wrench"),
    )
    reader = builder.AddSystem(_StateReader())
    builder.Connect(station.GetOutputPort("measured_state"), reader.get_input_port())
    logger = LogVectorOutput(station.GetOutputPort("measured_state"), builder, 0.001)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.005)
    logged = logger.FindLog(simulator.get_context()).data().T
    assert len(reader.seen) == 5 and len(logged) == 6 and np.abs(logged[1, 7]) > 1e-3
    np.testing.assert_array_equal(np.array(reader.seen), logged[1:])


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("arm", "ur5", "arm must be one of"),
        ("time_step", 0.0, "time_step must be positive, got 0.0"),
        ("position_bandwidth_hz", -1.0, "position_bandwidth_hz must be positive, got -1.0"),
        ("position_bandwidth_hz", 200.0, "too high for time_step"),
        ("ft_compensation", "magic", "ft_compensation must be one of .*'magic'"),
        ("q0", [0.0] * 6, r"q0 must be 7 finite joint positions"),
        ("q0", [0.0, 3.0, 0, 0, 0, 0, 0], "q0 must lie within the joint limits"),
    ],
)
def test_bad_config_is_rejected(field, value, message):
    """Each bad StationConfig field raises ValueError naming the field and the value."""
    config = StationConfig()
    setattr(config, field, value)
    with pytest.raises(ValueError, match=message):
        make_arm_station(config)


def test_external_torque_is_the_inverse_dynamics_of_the_measured_motion_minus_the_actuation():
    """While the arm moves under a push and a step of its command, the station's tau_ext (Drake's
    InverseDynamics system plus -B u) equals H(q) vdot + h(q, v) - tau_g(q) - B u computed with the plant's
    own methods from its state, generalized acceleration and net actuation, to 1e-9 of |H vdot + h|, at
    ten instants."""
    station = make_arm_station()
    q_step = np.array(Q0) + np.array([0.05, -0.04, 0.03, 0.05, -0.02, 0.04, 0.03])
    simulator, context = station_with_inputs(station, hold(q_step), np.array([0.0, 0.2, 0.0, 8.0, -4.0, 3.0]))
    plant = station.GetSubsystemByName("plant")
    plant_context = station.GetSubsystemContext(plant, context)
    scratch = plant.CreateDefaultContext()
    forces = MultibodyForces(plant)
    moved = 0.0
    for t in np.linspace(0.05, 0.5, 10):
        simulator.AdvanceTo(t)
        plant.SetPositionsAndVelocities(scratch, plant.get_state_output_port().Eval(plant_context))
        vdot = plant.get_generalized_acceleration_output_port().Eval(plant_context)
        u = plant.get_net_actuation_output_port().Eval(plant_context)
        dynamics = plant.CalcInverseDynamics(scratch, vdot, forces)
        expected = dynamics - plant.CalcGravityGeneralizedForces(scratch) - plant.MakeActuationMatrix() @ u
        measured = station.GetOutputPort("external_torque").Eval(context)
        np.testing.assert_allclose(measured, expected, atol=1e-9 * np.linalg.norm(dynamics))
        moved = max(moved, np.linalg.norm(plant.GetVelocities(scratch)))
    assert moved > 0.05  # the arm was moving, not at rest
