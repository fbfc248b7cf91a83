"""What one Python callback costs in the 1 kHz loop, against Drake's C++ doing the same job: the hand's
wrench applied to the tool of the station's plant (its position controller holding the start posture), in
five ways, timed in interleaved rounds (``--rounds``) per 1 ms step:

- ``no_wrench``: the plant and its controller alone (Drake's C++ only);
- ``cpp_list``: a fixed wrench from Drake's C++ ``ConstantValueSource``: what applying a wrench costs the
  plant itself;
- ``python_vector``: a Python vector output that writes a fixed 7-vector into the plant's applied
  generalized force, recomputed each step: the floor of one Python callback in the loop;
- ``python_list``: a Python output that builds the plant's ``ExternallyAppliedSpatialForce`` list each
  step, as the station's ``ToolInterface.spatial_forces`` does (the list is converted to C++ on every set);
- ``python_vector_propeller``: a Python vector output of the wrench in the tool frame T (the world wrench
  rotated by R_TW) driving six of Drake's C++ ``Propeller`` forces and moments at T: the same wrench with
  no Python list.

Before timing, the two Python routes that apply the wrench are checked to give the plant the same
generalized forces (to 1e-9 relative), so the comparison is of one physics. The figures are what
``docs/performance.md`` reasons with: a step's cost is the number of Python callbacks it runs, and what
each converts, more than the number of Python systems. Run as ``python benchmarks/callback_cost.py``
(``--rounds N``, ``--duration S`` per round, ``--json FILE``); writes JSON (default
benchmarks/results/callback_cost.json).
"""

import argparse

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, Propeller, PropellerInfo
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from report import add_round_arguments, interleaved_rounds, write_report

from vg_drake.diagrams.station import StationConfig, add_arm_plant, add_position_controller
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.chain import SerialChain
from vg_drake.systems.tool_kinematics import MOTION_R, TOOL_MOTION_SIZE, packed_frame_motion

PERIOD_S = 0.001
WAYS = ("no_wrench", "cpp_list", "python_vector", "python_list", "python_vector_propeller")
WRENCH_W = np.array([0.1, -0.2, 0.05, 3.0, -2.0, 5.0])  # [tau; f] at T in W [N m; N]
# Propeller frames at T whose z axes are T's x, y and z (exact rotations: the forces are T's columns).
AXES_TO_Z = (
    RotationMatrix(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])),
    RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])),
    RotationMatrix(),
)


class PythonVector(LeafSystem):
    """A vector output recomputed every step (it depends on time) that writes a fixed value."""

    def __init__(self, value):
        super().__init__()
        self._value = np.asarray(value, dtype=float)
        self.DeclareVectorOutputPort(
            "y", len(self._value), lambda context, out: out.SetFromVector(self._value), {self.time_ticket()}
        )


class PythonList(LeafSystem):
    """The plant's applied-force list, built every step from the wrench (as ToolInterface does)."""

    def __init__(self, body_index, p_BT):
        super().__init__()
        self._force = ExternallyAppliedSpatialForce()
        self._force.body_index, self._force.p_BoBq_B = body_index, p_BT
        self.DeclareAbstractOutputPort(
            "y", lambda: AbstractValue.Make([self._force]), self._calc, {self.time_ticket()}
        )

    def _calc(self, context, output) -> None:
        self._force.F_Bq_W = SpatialForce(WRENCH_W)
        output.set_value([self._force])


class WrenchInToolFrame(LeafSystem):
    """``[f_T; tau_T]`` (R_TW times the world wrench's force and moment) for the six propellers, with R_WT
    of the plant's state from the tool's serial chain (the station's kernel)."""

    def __init__(self, plant, tool_frame):
        super().__init__()
        self._chain = SerialChain.from_plant(plant, tool_frame)
        self._motion = np.zeros(TOOL_MOTION_SIZE)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("y", 6, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output) -> None:
        packed_frame_motion(self._chain.segments, self._chain.axes, self._state.Eval(context), self._motion)
        R_WT = self._motion[MOTION_R].reshape(3, 3)
        output.SetFromVector(np.concatenate((WRENCH_W[3:] @ R_WT, WRENCH_W[:3] @ R_WT)))


def build(way: str):
    """The station's plant and controller at the start posture with the wrench applied ``way``; returns
    (diagram, plant)."""
    builder, config = DiagramBuilder(), StationConfig()
    plant, _, model = add_arm_plant(builder, config)
    torque, desired_state = add_position_controller(builder, plant, config)
    builder.Connect(torque, plant.get_actuation_input_port())
    hold = builder.AddSystem(ConstantVectorSource(np.r_[config.q0, np.zeros(7)]))
    builder.Connect(hold.get_output_port(), desired_state)
    body = model.tool_frame.body().index()
    p_BT = model.tool_frame.GetFixedPoseInBodyFrame().translation()
    forces = plant.get_applied_spatial_force_input_port()
    if way == "cpp_list":
        force = ExternallyAppliedSpatialForce()
        force.body_index, force.p_BoBq_B, force.F_Bq_W = body, p_BT, SpatialForce(WRENCH_W)
        source = builder.AddSystem(ConstantValueSource(AbstractValue.Make([force])))
        builder.Connect(source.get_output_port(), forces)
    elif way == "python_vector":
        source = builder.AddSystem(PythonVector(np.zeros(plant.num_velocities())))
        builder.Connect(source.get_output_port(), plant.get_applied_generalized_force_input_port())
    elif way == "python_list":
        builder.Connect(builder.AddSystem(PythonList(body, p_BT)).get_output_port(), forces)
    elif way == "python_vector_propeller":
        if not model.tool_frame.GetFixedPoseInBodyFrame().rotation().IsExactlyIdentity():
            raise ValueError("the propeller route assumes the tool frame is parallel to its body")
        infos = [PropellerInfo(body, RigidTransform(R, p_BT), 1.0, 0.0) for R in AXES_TO_Z]
        infos += [PropellerInfo(body, RigidTransform(R, p_BT), 0.0, 1.0) for R in AXES_TO_Z]
        propellers = builder.AddSystem(Propeller(infos))
        wrench = builder.AddSystem(WrenchInToolFrame(plant, model.tool_frame))
        builder.Connect(plant.get_state_output_port(), wrench.get_input_port())
        builder.Connect(wrench.get_output_port(), propellers.get_command_input_port())
        builder.Connect(plant.get_body_poses_output_port(), propellers.get_body_poses_input_port())
        builder.Connect(propellers.get_spatial_forces_output_port(), forces)
    elif way != "no_wrench":
        raise ValueError(f"way must be one of {WAYS}, got {way!r}")
    return builder.Build(), plant


def applied_generalized_forces(way: str) -> np.ndarray:
    """The generalized forces the plant's applied spatial forces make at the start posture."""
    diagram, plant = build(way)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyContextFromRoot(context)
    forces = plant.get_applied_spatial_force_input_port().Eval(plant_context)
    total = np.zeros(plant.num_velocities())
    for force in forces:
        frame = plant.get_body(force.body_index).body_frame()
        J = plant.CalcJacobianSpatialVelocity(
            plant_context,
            JacobianWrtVariable.kV,
            frame,
            force.p_BoBq_B,
            plant.world_frame(),
            plant.world_frame(),
        )
        total += J.T @ force.F_Bq_W.get_coeffs()
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    add_round_arguments(parser, "callback_cost")
    args = parser.parse_args()
    use_single_threaded_blas()
    listed, propelled = (
        applied_generalized_forces(way) for way in ("python_list", "python_vector_propeller")
    )
    if not np.allclose(listed, propelled, rtol=1e-9, atol=1e-12):
        raise SystemExit(f"the propeller route applies another wrench: {propelled} against {listed}")
    simulators = {}
    for way in WAYS:
        simulator = Simulator(build(way)[0])
        simulator.Initialize()
        simulator.AdvanceTo(0.05)
        simulators[way] = simulator
    samples = interleaved_rounds(simulators, args.rounds, args.duration, PERIOD_S)
    base = float(np.median(samples["no_wrench"]))
    results = {
        way: {
            "median_us_per_step": float(np.median(values)),
            "best_us_per_step": float(np.min(values)),
            "added_us_per_step": float(np.median(values)) - base,
        }
        for way, values in samples.items()
    }
    for way, row in results.items():
        print(
            f"{way:>24}: {row['median_us_per_step']:6.1f} us a step median "
            f"(best {row['best_us_per_step']:.1f}), "
            f"{row['added_us_per_step']:+6.1f} over the plant alone"
        )
    write_report(args.json, {"rounds": args.rounds, "duration_s_per_round": args.duration, "ways": results})


if __name__ == "__main__":
    main()
