"""A six-axis force/torque sensor between the flange and the tool, read from the simulated physics.

The reading is the wrench the tool exerts on the sensor, F_S_S ``[tau; f]`` [N m; N] at the sensor origin
S, expressed in S: the negative of the plant's reaction force of the flange-tool weld on the tool (its child
body). Compensation (``compensation``):

- ``"none"``: the raw reading ``F_hand + F_load``;
- ``"gravity"``: ``F_load`` is the tool's weight only (what a static calibration removes);
- ``"gravity_and_inertia"``: ``F_load`` also holds the tool's inertial wrench from its measured motion,
  so at any motion the reading is the hand wrench alone (see :mod:`vg_drake.robot.tool_load`).

.. pydrake_system::

    name: ForceTorqueSensor
    input_ports:
    - reaction_forces
    - plant_state
    - generalized_acceleration
    output_ports:
    - measured_wrench
"""

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.tool_load import ToolInertia, tool_load_wrench_S
from vg_drake.systems.plant_probe import PlantProbe

COMPENSATIONS = ("none", "gravity", "gravity_and_inertia")


class ForceTorqueSensor(LeafSystem):
    """The F/T reading at frame S of the weld between the flange and the tool body; ``probe`` may be shared
    with other systems reading the same plant state (see :class:`PlantProbe`)."""

    def __init__(
        self, plant: MultibodyPlant, sensor_frame: Frame, compensation: str, probe: PlantProbe | None = None
    ):
        super().__init__()
        if compensation not in COMPENSATIONS:
            raise ValueError(f"compensation must be one of {COMPENSATIONS}, got {compensation!r}")
        tool_body = sensor_frame.body()
        if not sensor_frame.GetFixedPoseInBodyFrame().IsExactlyIdentity():
            raise ValueError(f"sensor_frame must be the tool body frame, got {sensor_frame.name()!r}")
        welds = [
            plant.get_joint(index)
            for index in plant.GetJointIndices(tool_body.model_instance())
            if plant.get_joint(index).child_body().index() == tool_body.index()
        ]
        if len(welds) != 1:
            raise ValueError(f"the tool body {tool_body.name()!r} must hang on exactly one joint")
        self._joint_index = int(welds[0].index())
        self._compensation = compensation
        self._probe = probe if probe is not None else PlantProbe(plant)
        spatial_inertia = tool_body.CalcSpatialInertiaInBodyFrame(self._probe.context)
        self._tool = ToolInertia(
            mass=spatial_inertia.get_mass(),
            p_SCm_S=spatial_inertia.get_com(),
            I_Cm_S=spatial_inertia.Shift(spatial_inertia.get_com())
            .CalcRotationalInertia()
            .CopyToFullMatrix3(),
        )
        self._frame = sensor_frame
        self._gravity = plant.gravity_field().gravity_vector()
        n = plant.num_velocities()
        self._num_positions = plant.num_positions()
        self._reactions = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate()
        )
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._acceleration = self.DeclareVectorInputPort("generalized_acceleration", n)
        self.DeclareVectorOutputPort("measured_wrench", 6, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output) -> None:
        F_on_tool = self._reactions.Eval(context)[self._joint_index].get_coeffs()
        reading = -F_on_tool
        if self._compensation != "none":
            plant, frame = self._probe.plant, self._frame
            x = self._state.Eval(context)
            plant_context = self._probe.load(x)
            R_WS = frame.CalcPoseInWorld(plant_context).rotation().matrix()
            if self._compensation == "gravity":
                load = tool_load_wrench_S(self._tool, R_WS, self._gravity)
            else:
                world = plant.world_frame()
                vdot = self._acceleration.Eval(context)
                J_Cm = plant.CalcJacobianSpatialVelocity(
                    plant_context, JacobianWrtVariable.kV, frame, self._tool.p_SCm_S, world, world
                )
                bias = plant.CalcBiasSpatialAcceleration(
                    plant_context, JacobianWrtVariable.kV, frame, self._tool.p_SCm_S, world, world
                ).get_coeffs()
                A_WCm = J_Cm @ vdot + bias
                w_WS = J_Cm[:3] @ x[self._num_positions :]  # a body's angular velocity, any point
                load = tool_load_wrench_S(self._tool, R_WS, self._gravity, w_WS, A_WCm[:3], A_WCm[3:])
            reading = reading - load
        output.SetFromVector(reading)
