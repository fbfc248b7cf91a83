"""Pose and spatial velocity of one frame of a plant, from the plant's state.

``X_WT = f(q)`` and ``V_WT = J(q) v`` of the serial chain to the frame (:mod:`vg_drake.robot.chain`,
equal to the plant's own kinematics to rounding), computed by one compiled kernel per new state.

.. pydrake_system::

    name: FrameKinematics
    input_ports:
    - plant_state
    output_ports:
    - X_WT
    - V_WT

``X_WT`` is a RigidTransform; ``V_WT`` the spatial velocity ``[w; v]`` [rad/s; m/s] of T in W.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.chain import SerialChain, frame_motion


class FrameKinematics(LeafSystem):
    """Reports X_WT and V_WT of ``frame`` of ``plant`` (a serial arm)."""

    def __init__(self, plant: MultibodyPlant, frame: Frame):
        super().__init__()
        self._chain = SerialChain.from_plant(plant, frame)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._R, self._p, self._V = np.empty((3, 3)), np.empty(3), np.empty(6)
        # Functions of the input alone: without the prerequisite a new time stamp would recompute them.
        inputs = {self.all_input_ports_ticket()}
        self.DeclareAbstractOutputPort(
            "X_WT", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose, inputs
        )
        self.DeclareVectorOutputPort("V_WT", 6, self._calc_velocity, inputs)

    def _motion(self, context) -> None:
        frame_motion(
            self._chain.segments, self._chain.axes, self._state.Eval(context), self._R, self._p, self._V
        )

    def _calc_pose(self, context, output) -> None:
        self._motion(context)
        output.set_value(RigidTransform(RotationMatrix(self._R), self._p))

    def _calc_velocity(self, context, output) -> None:
        self._motion(context)
        output.SetFromVector(self._V)
