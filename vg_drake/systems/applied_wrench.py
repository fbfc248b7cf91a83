"""Applies a hand wrench, given as a 6-vector at the tool frame, to the tool body of a plant.

The wrench F_T_W ``[tau; f]`` [N m; N] acts on the tool body at the origin of frame T and is expressed in W.

.. pydrake_system::

    name: ToolWrenchApplicator
    input_ports:
    - applied_wrench
    output_ports:
    - spatial_forces
"""

from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.spatial import all_finite


class ToolWrenchApplicator(LeafSystem):
    """Turns the vector ``applied_wrench`` into the plant's ``applied_spatial_force`` list."""

    def __init__(self, plant: MultibodyPlant, tool_frame: Frame):
        super().__init__()
        self._force = ExternallyAppliedSpatialForce()
        self._force.body_index = tool_frame.body().index()
        self._force.p_BoBq_B = tool_frame.GetFixedPoseInBodyFrame().translation()
        self._input = self.DeclareVectorInputPort("applied_wrench", 6)
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([self._force]),
            self._calc,
            {self.all_input_ports_ticket()},
        )

    def _calc(self, context, output) -> None:
        F = self._input.Eval(context)
        if not all_finite(F):
            raise ValueError(f"applied_wrench must be finite, got {F!r} at t={context.get_time()}")
        self._force.F_Bq_W = SpatialForce(F)
        output.set_value([self._force])
