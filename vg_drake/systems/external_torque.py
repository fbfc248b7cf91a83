"""Joint torques due to external forces, estimated from the motion as a torque-sensing arm does.

``tau_ext = H(q) vdot + h(q, v) - tau_g(q) - B u`` (paper Eq. 1-2: ``tau_ext = sum_i J_i^T F_i``), with H, h
and the generalized gravity force tau_g from the plant's model, ``vdot`` the plant's generalized
acceleration, B its actuation matrix and u its net actuation.
For a discrete plant the state, the step's mean acceleration and the actuation refer to the same step up
to one period, so the estimate is exact at rest and first order in the period while moving.

.. pydrake_system::

    name: ExternalTorqueEstimator
    input_ports:
    - plant_state
    - generalized_acceleration
    - net_actuation
    output_ports:
    - external_torque
"""

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces
from pydrake.systems.framework import LeafSystem

from vg_drake.systems.plant_probe import PlantProbe


class ExternalTorqueEstimator(LeafSystem):
    """tau_ext [N m] from the inverse dynamics of the measured motion minus the actuation; ``probe`` may be
    shared with other systems reading the same plant state (see :class:`PlantProbe`)."""

    def __init__(self, plant: MultibodyPlant, probe: PlantProbe | None = None):
        super().__init__()
        self._probe = probe if probe is not None else PlantProbe(plant)
        self._no_forces = MultibodyForces(plant)
        self._B = plant.MakeActuationMatrix()
        n = plant.num_velocities()
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._acceleration = self.DeclareVectorInputPort("generalized_acceleration", n)
        self._actuation = self.DeclareVectorInputPort("net_actuation", plant.num_actuated_dofs())
        self.DeclareVectorOutputPort("external_torque", n, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output) -> None:
        plant = self._probe.plant
        plant_context = self._probe.load(self._state.Eval(context))
        tau_id = plant.CalcInverseDynamics(plant_context, self._acceleration.Eval(context), self._no_forces)
        tau_g = plant.CalcGravityGeneralizedForces(plant_context)
        output.SetFromVector(tau_id - tau_g - self._B @ self._actuation.Eval(context))
