"""The virtual robot's fail-safe: non-finite inputs in every mode are held, poison nothing and are recovered
from; fault episodes are counted and warned about at a bounded rate."""

import logging

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from vg_drake.guides.command import AxisGains, GuideCommand, NullSpaceTask
from vg_drake.guides.packing import PackedGuide, pack_guide
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

Q0 = np.array([0.1, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])
PUSH = np.array([0.0, 0.0, 0.0, 3.0, 0.0, 0.0])  # 3 N along x at the tool
MODES = [
    VirtualRobotConfig(time_step=0.001),
    VirtualRobotConfig(time_step=0.001, force_filter=True),
    VirtualRobotConfig(time_step=0.0),
    VirtualRobotConfig(time_step=0.0, force_filter=True),
    VirtualRobotConfig(level="acceleration", time_step=0.001),
    VirtualRobotConfig(level="acceleration", time_step=0.0),
]
IDS = [
    "1kHz",
    "1kHz+filter",
    "continuous",
    "continuous+filter",
    "acceleration 1kHz",
    "acceleration continuous",
]


class ScriptedVector(LeafSystem):
    """A vector source ``function(t)`` (any values, NaN included)."""

    def __init__(self, size: int, function):
        super().__init__()
        self.DeclareVectorOutputPort(
            "y", BasicVector(size), lambda context, output: output.SetFromVector(function(context.get_time()))
        )


def push_with_faults(windows):
    """The push from 0.25 s to 0.5 s; NaN inside each (start, end) window of ``windows``."""

    def wrench(t):
        if any(start <= t < end for start, end in windows):
            return np.full(6, np.nan)
        return PUSH if 0.25 <= t < 0.5 else np.zeros(6)

    return wrench


def run(config: VirtualRobotConfig, wrench, duration_s: float = 0.6, command: GuideCommand | None = None):
    """The virtual robot (world-frame wrench, no spring) driven by ``wrench(t)``; returns the robot and the
    desired_state samples (rows) at 1 kHz."""
    builder = DiagramBuilder()
    free = GuideCommand(X_WD=tool_pose("lwr4", Q0), stiffness=AxisGains(0.0, 0.0))
    robot = builder.AddSystem(
        AdmittanceVirtualRobot(
            VirtualRobotConfig(**{**config.__dict__, "wrench_frame": "world"}),
            q0=Q0,
            command=command if command is not None else free,
        )
    )
    source = builder.AddSystem(ScriptedVector(6, wrench))
    builder.Connect(source.get_output_port(), robot.GetInputPort("measured_wrench"))
    logger = LogVectorOutput(robot.GetOutputPort("desired_state"), builder, 0.001)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration_s)
    return robot, logger.FindLog(simulator.get_context()).data().T


@pytest.mark.parametrize("config", MODES, ids=IDS)
def test_a_nan_burst_is_held_and_recovered_from_in_every_mode(config):
    """NaN wrenches from 0.1 to 0.2 s: every commanded state stays finite and within the speed limits, one
    fault episode is counted with its start, end and cause, and the push after it moves the robot as in a
    run without the burst (to 1e-6 rad; the law held at rest, where the burst found it)."""
    robot, states = run(config, push_with_faults([(0.1, 0.2)]))
    _, reference = run(config, push_with_faults([]))
    assert np.all(np.isfinite(states))
    speed = robot.joint_limits.speed
    assert np.all(np.abs(states[:, 7:]) <= speed * (1 + 1e-9))
    assert robot.fault_episodes == 1
    start, end, cause = robot.faults[0]
    assert start == pytest.approx(0.1, abs=2e-3) and end == pytest.approx(0.2, abs=2e-3)
    assert "measured wrench" in cause
    moved = np.abs(reference[-1, :7] - Q0).max()
    assert moved > 1e-3  # the push does move the arm
    np.testing.assert_allclose(states[-1], reference[-1], atol=1e-6)


def test_each_fault_episode_is_counted_and_warnings_are_rate_limited(caplog):
    """Three bursts: two within a second give one warning, the third (1.2 s later) a warning that says one
    more began in between."""
    with caplog.at_level(logging.WARNING, logger="vg_drake.systems.virtual_robot"):
        robot, states = run(MODES[0], push_with_faults([(0.05, 0.06), (0.3, 0.31), (1.5, 1.52)]), 1.6)
    assert robot.fault_episodes == 3
    warnings = [record.getMessage() for record in caplog.records]
    assert len(warnings) == 2
    assert "t=0.0500 s" in warnings[0] and "fault episode 1" in warnings[0]
    assert "fault episode 3; 1 more began since the last warning" in warnings[1]
    assert np.all(np.isfinite(states))


def test_a_nan_external_torque_is_a_fault_only_when_the_guide_reads_it():
    """tau_ext NaN holds the robot when the null-space task's body gain reads it, and is ignored otherwise."""
    for body_gain, expected in ((0.0, 0), (0.1, 1)):
        task = NullSpaceTask(q_opt=Q0, posture_gain=0.5, body_gain=body_gain)
        robot = AdmittanceVirtualRobot(
            VirtualRobotConfig(wrench_frame="world"),
            q0=Q0,
            command=GuideCommand(X_WD=tool_pose("lwr4", Q0), null_space=task),
        )
        context = robot.CreateDefaultContext()
        robot.GetInputPort("measured_wrench").FixValue(context, PUSH)
        robot.GetInputPort("external_torque").FixValue(context, np.full(7, np.nan))
        next_state = robot.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()
        assert np.all(np.isfinite(next_state))
        assert robot.fault_episodes == expected
        if expected:
            assert "external torque" in robot.faults[0][2]
            np.testing.assert_array_equal(next_state[7:], 0.0)


def test_a_guide_holding_nan_is_held():
    """A packed guide with NaN (a selector fed a NaN proxy state) holds the robot at rest, without NaN."""
    guide = pack_guide(GuideCommand(X_WD=tool_pose("lwr4", Q0)))
    guide[5] = np.nan
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(level="acceleration", wrench_frame="world"),
        q0=Q0,
        command=GuideCommand(X_WD=tool_pose("lwr4", Q0)),
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, PUSH)
    robot.GetInputPort("guide_command").FixValue(context, PackedGuide(guide))
    next_state = robot.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()
    np.testing.assert_array_equal(next_state, np.r_[Q0, np.zeros(7)])
    assert "guide command holds NaN" in robot.faults[0][2]


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_the_commanded_joint_acceleration_is_bounded(level):
    """A 100 N step push: every step's change of the commanded joint velocity stays within the default
    bound times the period (30 rad/s^2 x 1 ms); without the bound the first step exceeds it."""
    steps = {}
    for limit in (None, [np.inf] * 7):
        config = VirtualRobotConfig(
            level=level, **({} if limit is None else {"joint_acceleration_limit": limit})
        )
        _robot, states = run(config, lambda t: np.r_[0, 0, 0, 100.0, 0, 0] if t >= 0.01 else np.zeros(6), 0.1)
        steps[limit is None] = np.abs(np.diff(states[:, 7:], axis=0)).max()
    assert steps[True] <= 30.0 * 0.001 * (1 + 1e-9)
    assert steps[False] > 30.0 * 0.001 * 2


def test_a_plausible_spike_does_not_throw_the_real_arm():
    """Buzz-Wire with a 100 N, 5 ms F/T spike at 1 s (below the plausibility limit, so not held): the real
    arm's joint speeds (the MultibodyPlant's state) stay within the 1 rad/s bound the virtual robot
    commands; without the acceleration bound the stiff position loop throws the arm above its own speed
    limits (measured: 3.9 rad/s)."""
    from pydrake.multibody.plant import MultibodyPlant

    from vg_drake.robot.models import add_arm_with_tool
    from vg_drake.systems.sensor_faults import SensorFault
    from vg_drake.tasks.buzzwire import diagram as buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    plant = MultibodyPlant(time_step=0.0)
    add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    peaks = {}
    for bound in (True, False):
        scenario = load_scenario(duration_s=1.2)
        if not bound:
            scenario.admittance.joint_acceleration_max_rad_per_s2 = np.inf
        diagram, _, _ = buzzwire.make_buzzwire(
            scenario, sensor_faults=[SensorFault("spike", 1.0, 0.005, 100.0)]
        )
        station = diagram.GetSubsystemByName("station")
        simulator = Simulator(diagram)
        context = station.GetMyContextFromRoot(simulator.get_context())
        peak = 0.0
        for k in range(950, 1200):
            simulator.AdvanceTo(k * 0.001)
            peak = max(peak, np.abs(station.GetOutputPort("measured_state").Eval(context)[7:]).max())
        peaks[bound] = peak
    assert peaks[True] <= 1.0
    assert np.any(peaks[False] > plant.GetVelocityUpperLimits())


def test_a_velocity_level_hold_brakes_within_the_acceleration_bound():
    """Pushed to speed, then NaN wrenches from 0.4 s: the 1 kHz velocity level brakes to rest at the joint
    acceleration bound (every step's change of the commanded joint velocity within 30 rad/s^2 x 1 ms, to
    1e-9), reaches rest within speed / bound (and stays), where it used to stop in one step."""
    config = VirtualRobotConfig(time_step=0.001)
    _robot, states = run(config, push_with_faults([(0.4, 0.6)]), duration_s=0.55)
    velocities = states[:, 7:]
    t = np.arange(len(states)) * 0.001
    before = np.abs(velocities[np.argmin(np.abs(t - 0.399))]).max()
    assert before > 0.05  # moving when the fault begins
    assert np.abs(np.diff(velocities, axis=0)).max() <= 30.0 * 0.001 * (1 + 1e-9)
    at_rest = t >= 0.4 + before / 30.0 + 0.003
    assert np.abs(velocities[at_rest]).max() < 1e-12
