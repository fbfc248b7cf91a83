"""Step responses of the admittance virtual robot: simulated (the LeafSystem alone under a constant wrench)
and in closed form (paper Eq. 17, 13 and 20), for notebooks and reports.

Closed forms for a step force F along one task axis from rest:

- velocity level (Eq. 15, 17), ``D x' + K x = F``: ``x = F/K (1 - exp(-K t / D))`` (``F t / D`` for K = 0);
- acceleration level (Eq. 11, 13), ``M x'' + D x' + K x = F``;
- velocity level with the force filter (Eq. 18-20), ``D x' + K x = F_hat, (M/D) F_hat' = F - F_hat``, i.e.
  ``M x'' + (D + K M / D) x' + K x = F``;

the second-order ones by the roots of the characteristic polynomial (critically damped included).
"""

from dataclasses import replace

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vg_drake.guides.command import GuideCommand
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig


def _second_order_step(m: float, b: float, k: float, force: float, t: np.ndarray) -> np.ndarray:
    if k == 0.0:  # m x'' + b x' = F
        return force / b * (t - m / b * (1.0 - np.exp(-b * t / m)))
    r1, r2 = np.roots([m, b, k]).astype(complex)
    if np.isclose(r1, r2):
        r = r1.real
        return force / k * (1.0 - np.exp(r * t) + r * t * np.exp(r * t))
    return (force / k * (1.0 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2))).real


def admittance_step(
    level: str, mass: float, damping: float, stiffness: float, force: float, t, force_filter: bool = False
) -> np.ndarray:
    """x(t) [m] along the pushed axis (module doc): ``level`` "velocity" or "acceleration"."""
    t = np.asarray(t, dtype=float)
    if level == "acceleration":
        return _second_order_step(mass, damping, stiffness, force, t)
    if level != "velocity":
        raise ValueError(f"level must be 'velocity' or 'acceleration', got {level!r}")
    if force_filter:
        return _second_order_step(mass, damping + stiffness * mass / damping, stiffness, force, t)
    if stiffness == 0.0:
        return force * t / damping
    return force / stiffness * (1.0 - np.exp(-stiffness * t / damping))


def virtual_robot_response(
    config: VirtualRobotConfig,
    command: GuideCommand,
    wrench_W: np.ndarray,
    duration_s: float,
    q0: np.ndarray,
    samples: int = 100,
) -> tuple[np.ndarray, np.ndarray]:
    """Simulates the virtual robot alone (``wrench_frame`` "world") under a constant hand wrench F_T_W;
    returns the sample times [s] and the virtual tool's positions (samples x 3) [m]."""
    builder = DiagramBuilder()
    robot = AdmittanceVirtualRobot(replace(config, wrench_frame="world"), q0=q0, command=command)
    builder.AddSystem(robot)
    wrench = builder.AddSystem(ConstantVectorSource(np.asarray(wrench_W, dtype=float)))
    builder.Connect(wrench.get_output_port(), robot.GetInputPort("measured_wrench"))
    simulator = Simulator(builder.Build())
    context = robot.GetMyContextFromRoot(simulator.get_mutable_context())
    times = np.linspace(0.0, duration_s, samples)
    positions = []
    for t in times:
        simulator.AdvanceTo(t)
        positions.append(robot.GetOutputPort("X_WV").Eval(context).translation().copy())
    return times, np.array(positions)
