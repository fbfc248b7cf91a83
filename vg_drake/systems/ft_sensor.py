"""A six-axis force/torque sensor between the flange and the tool, read from the simulated physics.

The reading is the wrench the tool exerts on the sensor, F_S_S ``[tau; f]`` [N m; N] at the sensor origin
S, expressed in S: the negative of the plant's reaction force of the flange-tool weld on the tool (its child
body). Compensation (``compensation``):

- ``"none"``: the raw reading ``F_hand + F_load``;
- ``"gravity"``: ``F_load`` is the tool's weight only (what a static calibration removes);
- ``"gravity_and_inertia"``: ``F_load`` also holds the tool's inertial wrench from its measured motion,
  so at any motion the reading is the hand wrench alone (see :mod:`vg_drake.robot.tool_load`).

The station's :class:`vg_drake.systems.tool_interface.ToolInterface` reports it
(:class:`ForceTorqueSensorModel`); a cell's controller that reads a raw sensor removes the tool's weight with
:class:`ToolLoadCompensation`.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from vg_drake.jit import kernel
from vg_drake.robot.chain import SerialChain, chain_bias_acceleration, chain_kinematics
from vg_drake.robot.tool_load import ToolInertia, tool_load_wrench

COMPENSATIONS = ("none", "gravity", "gravity_and_inertia")


@kernel
def compensated_reading(
    raw, compensation, segments, axes, x, vdot, mass, p_SCm_S, I_Cm_S, gravity_W
) -> np.ndarray:
    """The reading ``raw - F_load`` (:func:`tool_load_wrench`; compensation 0 none, 1 gravity, 2 gravity and
    inertia) with the tool's motion from the chain to its centre of mass Cm (orientation of S): R_WS,
    ``A_WCm = J_Cm vdot + Jdot_Cm v`` and ``w_WS = J_Cm,rot v``."""
    if compensation == 0:
        return raw.copy()
    n = axes.shape[0]
    R_WS, p_WCm, J = np.empty((3, 3)), np.empty(3), np.empty((6, n))
    joint_axes, joint_origins = np.empty((n, 3)), np.empty((n, 3))
    chain_kinematics(segments, axes, x[:n], R_WS, p_WCm, J, joint_axes, joint_origins)
    A = np.zeros(6)
    w = np.zeros(3)
    if compensation == 2:
        chain_bias_acceleration(joint_axes, joint_origins, p_WCm, x[n:], A)
        for k in range(6):
            for i in range(n):
                A[k] += J[k, i] * vdot[i]
        for k in range(3):
            for i in range(n):
                w[k] += J[k, i] * x[n + i]
    load = tool_load_wrench(mass, p_SCm_S, I_Cm_S, R_WS, gravity_W, compensation == 2, w, A[:3], A[3:])
    return raw - load


def tool_load_model(
    plant: MultibodyPlant, sensor_frame: Frame
) -> tuple[ToolInertia, SerialChain, np.ndarray]:
    """What the tool-load compensation needs of a finalized plant: the tool's inertia about its centre of
    mass (sensor_frame S must be the tool body's frame), the serial chain from the base to the tool's centre
    of mass with S's orientation, and the gravity vector in W."""
    if not sensor_frame.GetFixedPoseInBodyFrame().IsExactlyIdentity():
        raise ValueError(f"sensor_frame must be the tool body frame, got {sensor_frame.name()!r}")
    spatial_inertia = sensor_frame.body().CalcSpatialInertiaInBodyFrame(plant.CreateDefaultContext())
    tool = ToolInertia(
        mass=spatial_inertia.get_mass(),
        p_SCm_S=spatial_inertia.get_com(),
        I_Cm_S=spatial_inertia.Shift(spatial_inertia.get_com()).CalcRotationalInertia().CopyToFullMatrix3(),
    )
    chain = SerialChain.from_plant(plant, sensor_frame, tool.p_SCm_S)
    return tool, chain, plant.gravity_field().gravity_vector()


class ForceTorqueSensorModel:
    """The F/T reading at frame S of the weld between the flange and the tool body (module doc), from the
    plant's reaction forces: what :class:`vg_drake.systems.tool_interface.ToolInterface` reports."""

    def __init__(self, plant: MultibodyPlant, sensor_frame: Frame, compensation: str):
        if compensation not in COMPENSATIONS:
            raise ValueError(f"compensation must be one of {COMPENSATIONS}, got {compensation!r}")
        tool_body = sensor_frame.body()
        welds = [
            plant.get_joint(index)
            for index in plant.GetJointIndices(tool_body.model_instance())
            if plant.get_joint(index).child_body().index() == tool_body.index()
        ]
        if len(welds) != 1:
            raise ValueError(f"the tool body {tool_body.name()!r} must hang on exactly one joint")
        self._joint_index = int(welds[0].index())
        self._compensation = COMPENSATIONS.index(compensation)
        self._tool, self._chain, self._gravity = tool_load_model(plant, sensor_frame)
        self._no_acceleration = np.zeros(plant.num_velocities())

    @property
    def needs_state(self) -> bool:
        """Whether :meth:`reading` reads the plant's state (any compensation)."""
        return self._compensation > 0

    @property
    def needs_acceleration(self) -> bool:
        """Whether :meth:`reading` reads the generalized acceleration (the inertial compensation)."""
        return self._compensation == 2

    def reading(self, reaction_forces, x, vdot) -> np.ndarray:
        """F_S_S from the plant's ``reaction_forces`` (its output's list), its state ``x`` and generalized
        acceleration ``vdot`` (each None where :attr:`needs_state` / :attr:`needs_acceleration` is false)."""
        F_on_tool = reaction_forces[self._joint_index].get_coeffs()
        tool = self._tool
        return compensated_reading(
            -F_on_tool,
            self._compensation,
            self._chain.segments,
            self._chain.axes,
            self._no_acceleration if x is None else x,
            self._no_acceleration if vdot is None else vdot,
            tool.mass,
            tool.p_SCm_S,
            tool.I_Cm_S,
            self._gravity,
        )


class ToolLoadCompensation(LeafSystem):
    """A raw F/T reading F_S_S (what a sensor's driver publishes: hand wrench plus the tool's load) minus the
    tool's weight at the measured joint positions (:func:`compensated_reading`, compensation ``"gravity"``):
    what the controller of a real cell does with its sensor. The tool's inertial wrench is not removed (a
    real cell measures no joint acceleration to take it from): at the Buzz-Wire's 5 m/s^2 peaks it is 1.5 N
    for the 0.3 kg ring tool.

    .. pydrake_system::

        name: ToolLoadCompensation
        input_ports:
        - raw_wrench
        - position_measured
        output_ports:
        - wrench
    """

    def __init__(self, plant: MultibodyPlant, sensor_frame: Frame):
        super().__init__()
        self._tool, self._chain, self._gravity = tool_load_model(plant, sensor_frame)
        n = plant.num_positions()
        self._x, self._no_acceleration = np.zeros(2 * n), np.zeros(n)
        self._raw = self.DeclareVectorInputPort("raw_wrench", 6)
        self._q = self.DeclareVectorInputPort("position_measured", n)
        self.DeclareVectorOutputPort("wrench", 6, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output) -> None:
        n = len(self._no_acceleration)
        self._x[:n] = self._q.Eval(context)
        tool = self._tool
        output.SetFromVector(
            compensated_reading(
                np.asarray(self._raw.Eval(context), dtype=float),
                1,
                self._chain.segments,
                self._chain.axes,
                self._x,
                self._no_acceleration,
                tool.mass,
                tool.p_SCm_S,
                tool.I_Cm_S,
                self._gravity,
            )
        )
