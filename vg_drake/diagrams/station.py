"""The arm station: a MultibodyPlant arm with the ring tool, stiff joint position control, an F/T sensor
at the flange and the external-joint-torque estimate, as one named Diagram.

Position control is inverse dynamics (computed torque), the low-level controller the paper assumes in
Eq. 6-7: ``tau = H(q) (Kp (q_d - q) + Kd (v_d - v)) + h(q, v) + g(q)``, so that
``de_q' + Kd de_q + Kp e_q = H^-1 tau_F`` with ``Kp = (2 pi f)^2``, ``Kd = 2 zeta (2 pi f)`` per joint; the
mass-matrix scaling keeps the light distal joints as stiff as the proximal ones. The controller's model is
the simulated plant itself (a robot controller that knows its arm and tool load).

.. pydrake_system::

    name: arm_station
    input_ports:
    - desired_state
    - applied_wrench
    output_ports:
    - measured_state
    - tool_motion
    - X_WT
    - V_WT
    - measured_wrench
    - external_torque
    - query_object
    - body_poses

``desired_state`` is ``[q_d; v_d]`` [rad; rad/s]; ``applied_wrench`` the hand's wrench on the tool,
F_T_W ``[tau; f]`` [N m; N] at the tool frame T in W; ``measured_state`` ``[q; v]``; ``measured_wrench`` the
F/T reading F_S_S; ``tool_motion`` the tool frame's packed pose and velocity; all three from the station's
one Python system, :class:`vg_drake.systems.tool_interface.ToolInterface`; ``external_torque`` tau_ext
[N m].
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, MatrixGain, Multiplexer

from vg_drake.robot.models import ARM_URLS, ArmModel, add_arm_with_tool
from vg_drake.systems.ft_sensor import COMPENSATIONS
from vg_drake.systems.tool_interface import ToolInterface
from vg_drake.validation import require_positive

# A comfortable, reachable pose of the 7-DOF arms: elbow bent, tool pointing down in front of the base.
DEFAULT_Q0 = [0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0]


@dataclass
class StationConfig:
    """Settings of the arm station.

    Attributes:
        arm: "lwr4" or "iiwa14".
        time_step: period of the discrete plant and of the position controller [s].
        position_bandwidth_hz: natural frequency f of every joint's position loop [Hz].
        position_damping_ratio: damping ratio zeta of the position loops [-].
        ft_compensation: "none", "gravity" or "gravity_and_inertia" (see :mod:`vg_drake.systems.ft_sensor`).
        q0: initial joint positions [rad].
    """

    arm: str = "lwr4"
    time_step: float = 0.001
    position_bandwidth_hz: float = 40.0
    position_damping_ratio: float = 1.0
    ft_compensation: str = "gravity_and_inertia"
    q0: list[float] = field(default_factory=lambda: list(DEFAULT_Q0))

    def validate(self) -> None:
        """Raises ValueError naming the first bad field and its value."""
        if self.arm not in ARM_URLS:
            raise ValueError(f"arm must be one of {sorted(ARM_URLS)}, got {self.arm!r}")
        require_positive(self, "time_step", "position_bandwidth_hz", "position_damping_ratio")
        omega_h = 2 * np.pi * self.position_bandwidth_hz * self.time_step
        if omega_h > 0.5:
            raise ValueError(
                f"position_bandwidth_hz={self.position_bandwidth_hz!r} is too high for "
                f"time_step={self.time_step!r}: 2 pi f h = {omega_h:.2f} must be <= 0.5"
            )
        if self.ft_compensation not in COMPENSATIONS:
            raise ValueError(f"ft_compensation must be one of {COMPENSATIONS}, got {self.ft_compensation!r}")
        if len(self.q0) != 7 or not np.all(np.isfinite(self.q0)):
            raise ValueError(f"q0 must be 7 finite joint positions [rad], got {self.q0!r}")


def add_arm_plant(
    builder: DiagramBuilder, config: StationConfig
) -> tuple[MultibodyPlant, SceneGraph, ArmModel]:
    """The station's discrete plant (SAP, period ``config.time_step``) with the arm and its ring tool, at
    ``config.q0`` by default, and its SceneGraph, added to ``builder``; returns (plant, scene_graph,
    :class:`ArmModel`)."""
    config.validate()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=config.time_step, discrete_contact_approximation="sap"),
        builder,
    )
    model = add_arm_with_tool(plant, config.arm)
    plant.Finalize()
    q0 = np.asarray(config.q0, dtype=float)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    if np.any(q0 < lower) or np.any(q0 > upper):
        raise ValueError(f"q0 must lie within the joint limits, got {config.q0!r}")
    plant.SetDefaultPositions(q0)
    return plant, scene_graph, model


def add_position_controller(builder: DiagramBuilder, plant, config: StationConfig):
    """Eq. 6 from Drake's own systems, stateless: the reference acceleration
    ``Kp (q_d - q) + Kd (v_d - v)`` is one MatrixGain on ``[x_d; x]``, and ``InverseDynamics`` turns it
    into ``tau = H(q) a + h(q, v) + g(q)``. (``InverseDynamicsController`` computes the same law but
    carries its PID's integrator as 7 continuous states even with ``ki = 0``, which makes the whole
    diagram an ODE that the Simulator integrates with RK3 between the 1 kHz updates: 3 to 4 times the
    work for states that change nothing.) Returns the torque output port and the desired-state input.
    """
    n = plant.num_positions()
    omega = 2 * np.pi * config.position_bandwidth_hz
    kp, kd = omega**2 * np.eye(n), 2 * config.position_damping_ratio * omega * np.eye(n)
    states = builder.AddNamedSystem("position_error", Multiplexer([2 * n, 2 * n]))
    gains = builder.AddNamedSystem("position_gains", MatrixGain(np.hstack([kp, kd, -kp, -kd])))
    controller = builder.AddNamedSystem(
        "position_controller", InverseDynamics(plant, InverseDynamics.InverseDynamicsMode.kInverseDynamics)
    )
    builder.Connect(plant.get_state_output_port(), states.get_input_port(1))
    builder.Connect(states.get_output_port(0), gains.get_input_port())
    builder.Connect(gains.get_output_port(), controller.get_input_port_desired_acceleration())
    builder.Connect(plant.get_state_output_port(), controller.get_input_port_estimated_state())
    return controller.get_output_port_generalized_force(), states.get_input_port(0)


def _add_external_torque_estimate(builder, plant):
    """tau_ext = H(q) vdot + h(q, v) - tau_g(q) - B u [N m] (paper Eq. 1-2: ``sum_i J_i^T F_i``), as a
    torque-sensing arm estimates it from the motion, in Drake's C++ systems: ``InverseDynamics`` (mode
    kInverseDynamics: the first three terms) on the plant's state and generalized acceleration, plus
    ``-B`` times the net actuation. For a discrete plant the state, the step's mean acceleration and the
    actuation refer to the same step up to one period, so the estimate is exact at rest and first order in
    the period while moving. Returns the output port."""
    inverse = builder.AddNamedSystem(
        "external_torque_dynamics",
        InverseDynamics(plant, InverseDynamics.InverseDynamicsMode.kInverseDynamics),
    )
    builder.Connect(plant.get_state_output_port(), inverse.get_input_port_estimated_state())
    builder.Connect(
        plant.get_generalized_acceleration_output_port(), inverse.get_input_port_desired_acceleration()
    )
    actuation = builder.AddNamedSystem("external_torque_actuation", MatrixGain(-plant.MakeActuationMatrix()))
    builder.Connect(plant.get_net_actuation_output_port(), actuation.get_input_port())
    total = builder.AddNamedSystem("external_torque", Adder(2, plant.num_velocities()))
    builder.Connect(inverse.get_output_port_generalized_force(), total.get_input_port(0))
    builder.Connect(actuation.get_output_port(), total.get_input_port(1))
    return total.get_output_port()


def make_arm_station(config: StationConfig | None = None) -> Diagram:
    """Builds the station Diagram named "arm_station"; its subsystems are "plant", "scene_graph",
    "position_error", "position_gains", "position_controller", "tool_interface" (the one Python system:
    the hand's wrench, the F/T sensor and the tool's motion), and "external_torque_dynamics",
    "external_torque_actuation" and "external_torque" (Drake's C++ systems that estimate tau_ext). It has
    no continuous state (every part is discrete or stateless), so a Simulator only steps its 1 kHz
    updates."""
    config = config if config is not None else StationConfig()
    builder = DiagramBuilder()
    plant, scene_graph, model = add_arm_plant(builder, config)  # validates config
    torque, desired_state = add_position_controller(builder, plant, config)
    builder.Connect(torque, plant.get_actuation_input_port())

    tool = builder.AddNamedSystem(
        "tool_interface", ToolInterface(plant, model.tool_frame, model.sensor, config.ft_compensation)
    )
    builder.Connect(tool.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())
    builder.Connect(plant.get_reaction_forces_output_port(), tool.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_state_output_port(), tool.GetInputPort("plant_state"))
    builder.Connect(
        plant.get_generalized_acceleration_output_port(), tool.GetInputPort("generalized_acceleration")
    )

    external_torque = _add_external_torque_estimate(builder, plant)

    builder.ExportInput(desired_state, "desired_state")
    builder.ExportInput(tool.GetInputPort("applied_wrench"), "applied_wrench")
    builder.ExportOutput(plant.get_state_output_port(), "measured_state")
    builder.ExportOutput(tool.GetOutputPort("tool_motion"), "tool_motion")
    builder.ExportOutput(tool.GetOutputPort("X_WT"), "X_WT")
    builder.ExportOutput(tool.GetOutputPort("V_WT"), "V_WT")
    builder.ExportOutput(tool.GetOutputPort("measured_wrench"), "measured_wrench")
    builder.ExportOutput(external_torque, "external_torque")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    diagram = builder.Build()
    diagram.set_name("arm_station")
    return diagram
