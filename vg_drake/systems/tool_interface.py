"""Where the hand meets the arm: the station's one system between the plant and the task. It applies the
hand's wrench to the tool body, reads the six-axis force/torque sensor between the flange and the tool, and
reports the tool frame's motion, all from the simulated physics.

- ``applied_wrench`` F_T_W ``[tau; f]`` [N m; N], the hand's wrench on the tool at the origin of frame T,
  expressed in W, becomes the plant's ``applied_spatial_force`` list (``spatial_forces``).
- ``measured_wrench`` is the F/T reading F_S_S (:func:`vg_drake.systems.ft_sensor.compensated_reading`): the
  wrench the tool exerts on the sensor at its origin S, in S, the negative of the plant's reaction force of
  the flange-tool weld on the tool, less the tool's load as ``compensation`` says (``"none"``, ``"gravity"``
  or ``"gravity_and_inertia"``, see :mod:`vg_drake.systems.ft_sensor`).
- ``tool_motion`` is the tool frame's packed pose and velocity ``[p_WT (3) | R_WT row-major (9) | V_WT
  (6)]`` (:mod:`vg_drake.systems.tool_kinematics`), what the 1 kHz path reads; ``X_WT`` (a RigidTransform)
  and ``V_WT`` ``[w; v]`` are read from it for the recorder, the visuals and users.

Each output depends only on the inputs it reads (the applied forces on the wrench alone), so the loop
through the plant (wrench, physics, reaction forces) is no algebraic loop, and nothing is computed unless
an output is read. It is one LeafSystem, not three (the station's one helper on the 1 kHz path); each of
its outputs is still a callback of its own, and the callbacks are what a step costs
(``docs/performance.md``). The math is in the two modules' kernels.

.. pydrake_system::

    name: ToolInterface
    input_ports:
    - applied_wrench
    - reaction_forces
    - plant_state
    - generalized_acceleration
    output_ports:
    - spatial_forces
    - measured_wrench
    - tool_motion
    - X_WT
    - V_WT
"""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.chain import SerialChain
from vg_drake.robot.spatial import all_finite
from vg_drake.systems.ft_sensor import ForceTorqueSensorModel
from vg_drake.systems.tool_kinematics import (
    MOTION_P,
    MOTION_R,
    MOTION_V,
    TOOL_MOTION_SIZE,
    packed_frame_motion,
)


class ToolInterface(LeafSystem):
    """The hand's wrench onto the tool of ``plant`` at ``tool_frame``, the F/T reading at ``sensor_frame``
    (the tool body's frame) with ``compensation``, and the motion of ``tool_frame`` (module doc)."""

    def __init__(self, plant: MultibodyPlant, tool_frame: Frame, sensor_frame: Frame, compensation: str):
        super().__init__()
        self._sensor = ForceTorqueSensorModel(plant, sensor_frame, compensation)
        self._chain = SerialChain.from_plant(plant, tool_frame)
        self._force = ExternallyAppliedSpatialForce()
        self._force.body_index = tool_frame.body().index()
        self._force.p_BoBq_B = tool_frame.GetFixedPoseInBodyFrame().translation()

        self._wrench = self.DeclareVectorInputPort("applied_wrench", 6)
        self._reactions = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate()
        )
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._acceleration = self.DeclareVectorInputPort("generalized_acceleration", plant.num_velocities())

        def reads(*ports):
            return {self.input_port_ticket(port.get_index()) for port in ports}

        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([self._force]),
            self._calc_spatial_forces,
            reads(self._wrench),
        )
        self.DeclareVectorOutputPort(
            "measured_wrench",
            6,
            self._calc_reading,
            reads(self._reactions, self._state, self._acceleration),
        )
        # Functions of the state alone: without the prerequisite a new time stamp would recompute them.
        self._motion = self.DeclareVectorOutputPort(
            "tool_motion", TOOL_MOTION_SIZE, self._calc_motion, reads(self._state)
        )
        motion = {self._motion.cache_entry().ticket()}
        self.DeclareAbstractOutputPort(
            "X_WT", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose, motion
        )
        self.DeclareVectorOutputPort("V_WT", 6, self._calc_velocity, motion)

    def _calc_spatial_forces(self, context, output) -> None:
        F = self._wrench.Eval(context)
        if not all_finite(F):
            raise ValueError(f"applied_wrench must be finite, got {F!r} at t={context.get_time()}")
        self._force.F_Bq_W = SpatialForce(F)
        output.set_value([self._force])

    def _calc_reading(self, context, output) -> None:
        sensor = self._sensor
        output.SetFromVector(
            sensor.reading(
                self._reactions.Eval(context),
                self._state.Eval(context) if sensor.needs_state else None,
                self._acceleration.Eval(context) if sensor.needs_acceleration else None,
            )
        )

    def _calc_motion(self, context, output) -> None:
        packed_frame_motion(
            self._chain.segments, self._chain.axes, self._state.Eval(context), output.get_mutable_value()
        )

    def _calc_pose(self, context, output) -> None:
        motion = self._motion.Eval(context)
        output.set_value(RigidTransform(RotationMatrix(motion[MOTION_R].reshape(3, 3)), motion[MOTION_P]))

    def _calc_velocity(self, context, output) -> None:
        output.SetFromVector(self._motion.Eval(context)[MOTION_V])
