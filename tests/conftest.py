"""Shared helpers for the tests: small diagrams around the station and the virtual robot."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource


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
