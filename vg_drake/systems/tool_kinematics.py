"""Pose and spatial velocity of one frame of a plant, from the plant's state.

``X_WT = f(q)`` and ``V_WT = J(q) v`` of the serial chain to the frame (:mod:`vg_drake.robot.chain`,
equal to the plant's own kinematics to rounding), computed by one compiled kernel per new state.

.. pydrake_system::

    name: FrameKinematics
    input_ports:
    - plant_state
    output_ports:
    - tool_motion
    - X_WT
    - V_WT

``tool_motion`` is the packed vector ``[p_WT (3) | R_WT row-major (9) | V_WT (6)]`` (slices
``MOTION_P``, ``MOTION_R``, ``MOTION_V``: the layout of the first 18 numbers of the virtual robot's
``virtual_tool``), what the 1 kHz path reads: one kernel call per plant state and no Python object made.
``X_WT`` is a RigidTransform and ``V_WT`` the spatial velocity ``[w; v]`` [rad/s; m/s] of T in W, both
read from ``tool_motion`` (for the recorder, the visuals and users).
"""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.jit import kernel
from vg_drake.robot.chain import MOTION_P_AT, MOTION_R_AT, MOTION_V_AT, TOOL_MOTION, SerialChain, frame_motion

MOTION_P, MOTION_R, MOTION_V = (TOOL_MOTION.slice(field) for field in TOOL_MOTION.offsets)
TOOL_MOTION_SIZE = TOOL_MOTION.size


@kernel
def packed_frame_motion(segments, axes, x, out) -> None:
    """:func:`frame_motion` of the plant state x into ``out``, packed as ``tool_motion`` (module doc)."""
    R, p, V = (
        out[MOTION_R_AT : MOTION_R_AT + 9],
        out[MOTION_P_AT : MOTION_P_AT + 3],
        out[MOTION_V_AT : MOTION_V_AT + 6],
    )
    frame_motion(segments, axes, x, R.reshape((3, 3)), p, V)


class FrameKinematics(LeafSystem):
    """Reports the motion of ``frame`` of ``plant`` (a serial arm): ``tool_motion``, X_WT and V_WT."""

    def __init__(self, plant: MultibodyPlant, frame: Frame):
        super().__init__()
        self._chain = SerialChain.from_plant(plant, frame)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        # Functions of the input alone: without the prerequisite a new time stamp would recompute them.
        self._motion = self.DeclareVectorOutputPort(
            "tool_motion", TOOL_MOTION_SIZE, self._calc_motion, {self.all_input_ports_ticket()}
        )
        motion = {self._motion.cache_entry().ticket()}
        self.DeclareAbstractOutputPort(
            "X_WT", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose, motion
        )
        self.DeclareVectorOutputPort("V_WT", 6, self._calc_velocity, motion)

    def _calc_motion(self, context, output) -> None:
        packed_frame_motion(
            self._chain.segments, self._chain.axes, self._state.Eval(context), output.get_mutable_value()
        )

    def _calc_pose(self, context, output) -> None:
        motion = self._motion.Eval(context)
        output.set_value(RigidTransform(RotationMatrix(motion[MOTION_R].reshape(3, 3)), motion[MOTION_P]))

    def _calc_velocity(self, context, output) -> None:
        output.SetFromVector(self._motion.Eval(context)[MOTION_V])
