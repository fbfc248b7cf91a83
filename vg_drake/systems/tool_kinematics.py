"""Pose and spatial velocity of one frame of a plant, from the plant's state.

.. pydrake_system::

    name: FrameKinematics
    input_ports:
    - plant_state
    output_ports:
    - X_WT
    - V_WT

``X_WT`` is a RigidTransform; ``V_WT`` the spatial velocity ``[w; v]`` [rad/s; m/s] of T in W.
"""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.systems.plant_probe import PlantProbe


class FrameKinematics(LeafSystem):
    """Reports X_WT and V_WT of ``frame``; ``probe`` may be shared with other systems reading the same
    plant state (see :class:`PlantProbe`)."""

    def __init__(self, plant: MultibodyPlant, frame: Frame, probe: PlantProbe | None = None):
        super().__init__()
        self._probe = probe if probe is not None else PlantProbe(plant)
        self._frame = frame
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        # Functions of the input alone: without the prerequisite a new time stamp would recompute them.
        inputs = {self.all_input_ports_ticket()}
        self.DeclareAbstractOutputPort(
            "X_WT", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose, inputs
        )
        self.DeclareVectorOutputPort("V_WT", 6, self._calc_velocity, inputs)

    def _calc_pose(self, context, output) -> None:
        plant_context = self._probe.load(self._state.Eval(context))
        output.set_value(self._frame.CalcPoseInWorld(plant_context))

    def _calc_velocity(self, context, output) -> None:
        plant_context = self._probe.load(self._state.Eval(context))
        output.SetFromVector(self._frame.CalcSpatialVelocityInWorld(plant_context).get_coeffs())
