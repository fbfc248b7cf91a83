"""Shared helpers for the tests: small diagrams around the station and the virtual robot."""

from types import SimpleNamespace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot

_LWR4 = MultibodyPlant(0.0)
add_arm_with_tool(_LWR4, "lwr4")
_LWR4.Finalize()
_LWR4_CONTEXT = _LWR4.CreateDefaultContext()
LWR4_SPEED_LIMITS = _LWR4.GetVelocityUpperLimits()
LWR4_POSITION_LIMITS = (_LWR4.GetPositionLowerLimits(), _LWR4.GetPositionUpperLimits())


def lwr4_jacobian(q, frame: str = "tool_center") -> np.ndarray:
    """J of the origin of ``frame`` of the LWR 4+ (with the ring tool) in W, 6 x 7 in Drake order, at q."""
    _LWR4.SetPositions(_LWR4_CONTEXT, q)
    return _LWR4.CalcJacobianSpatialVelocity(
        _LWR4_CONTEXT,
        JacobianWrtVariable.kV,
        _LWR4.GetFrameByName(frame),
        np.zeros(3),
        _LWR4.world_frame(),
        _LWR4.world_frame(),
    )


class FunctionSource(LeafSystem):
    """A vector source ``y = f(t)`` (for scripted inputs in tests)."""

    def __init__(self, size: int, function):
        super().__init__()
        self._function = function
        self.DeclareVectorOutputPort("y", size, lambda c, o: o.SetFromVector(function(c.get_time())))


def station_with_inputs(station, desired_state, wrench):
    """Builds station + sources; ``desired_state``/``wrench`` are vectors or functions of t."""
    builder = DiagramBuilder()
    builder.AddSystem(station)
    for port, value, size in [("desired_state", desired_state, 14), ("applied_wrench", wrench, 6)]:
        source = FunctionSource(size, value) if callable(value) else ConstantVectorSource(np.asarray(value))
        builder.AddSystem(source)
        builder.Connect(source.get_output_port(), station.GetInputPort(port))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    return simulator, station.GetMyContextFromRoot(simulator.get_mutable_context())


def simulate_virtual_robot(
    config, command, wrench_W, duration, *, q0, samples=50, external_torque=None, schedule=None, accuracy=None
):
    """Simulates the virtual robot alone; ``wrench_W`` and ``external_torque`` are vectors or functions of t,
    ``schedule`` an optional :class:`CommandSchedule` wired to ``guide_command``, ``accuracy`` the target
    accuracy of the error-controlled integrator (continuous time).

    Returns times and poses of the virtual tool at ``samples`` instants, the logged desired states (one
    column per step) and virtual forces, and the robot.
    """
    builder = DiagramBuilder()
    robot = builder.AddSystem(AdmittanceVirtualRobot(config, q0=q0, command=command))
    inputs = [("measured_wrench", wrench_W, 6)]
    if external_torque is not None:
        inputs.append(("external_torque", external_torque, robot.num_joints()))
    for port, value, size in inputs:
        source = (
            FunctionSource(size, value) if callable(value) else ConstantVectorSource(np.asarray(value, float))
        )
        builder.AddSystem(source)
        builder.Connect(source.get_output_port(), robot.GetInputPort(port))
    if schedule is not None:
        builder.AddSystem(schedule)
        builder.Connect(schedule.GetOutputPort("guide_command"), robot.GetInputPort("guide_command"))
    state_log = builder.AddSystem(VectorLogSink(2 * robot.num_joints()))
    builder.Connect(robot.GetOutputPort("desired_state"), state_log.get_input_port())
    force_log = builder.AddSystem(VectorLogSink(6))
    builder.Connect(robot.GetOutputPort("virtual_force"), force_log.get_input_port())
    simulator = Simulator(builder.Build())
    if accuracy is not None:
        simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    context = robot.GetMyContextFromRoot(simulator.get_mutable_context())
    times, poses = [], []
    for t in np.linspace(duration / samples, duration, samples):
        simulator.AdvanceTo(t)
        times.append(t)
        poses.append(RigidTransform(robot.GetOutputPort("X_WV").Eval(context)))
    root = simulator.get_context()
    states = state_log.FindLog(root)
    forces = force_log.FindLog(root)
    return SimpleNamespace(
        times=np.array(times),
        poses=poses,
        states=states.data(),
        state_times=states.sample_times(),
        virtual_forces=forces.data(),
        robot=robot,
        simulator=simulator,
        context=context,
    )


class CommandSchedule(LeafSystem):
    """An abstract GuideCommand source for switching tests: ``commands[i]`` from ``times[i]`` on, or, with
    ``function``, ``function(t)``."""

    def __init__(self, times=(), commands=(), function=None):
        super().__init__()
        self._times, self._commands = list(times), list(commands)
        self._function = function if function is not None else self._at
        self.DeclareAbstractOutputPort(
            "guide_command",
            lambda: AbstractValue.Make(self._function(0.0)),
            lambda context, output: output.set_value(self._function(context.get_time())),
        )

    def _at(self, t):
        index = max(i for i, start in enumerate(self._times) if start <= t + 1e-12)
        return self._commands[index]
