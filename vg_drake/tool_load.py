"""The wrench a rigid tool exerts on its F/T sensor through its own weight and inertia.

Used to compensate a sensor reading so that it measures the hand alone. With everything about the tool's
centre of mass Cm and expressed in W, the tool's balance is
``F_sensor_on_tool + F_gravity + F_hand = [I alpha + w x I w; m a_Cm]``, so the sensor reads
``F_tool_on_sensor = F_hand + F_load`` with ``F_load = F_gravity - [I alpha + w x I w; m a_Cm]``.
"""

from dataclasses import dataclass

import numpy as np

from vg_drake.spatial import shift_wrench


@dataclass(frozen=True)
class ToolInertia:
    """Mass [kg], centre of mass p_SCm [m] and rotational inertia about Cm I_Cm_S [kg m^2], all in S."""

    mass: float
    p_SCm_S: np.ndarray
    I_Cm_S: np.ndarray


def tool_load_wrench_S(
    tool: ToolInertia,
    R_WS: np.ndarray,
    gravity_W: np.ndarray,
    w_WS_W: np.ndarray | None = None,
    alpha_WS_W: np.ndarray | None = None,
    a_WCm_W: np.ndarray | None = None,
) -> np.ndarray:
    """F_load at the sensor origin S, expressed in S, ``[tau; f]`` [N m; N].

    Without the rates (``None``) only the weight is counted (a static compensation).
    """
    f_W = tool.mass * gravity_W
    tau_W = np.zeros(3)
    if w_WS_W is not None:
        I_W = R_WS @ tool.I_Cm_S @ R_WS.T
        tau_W = -(I_W @ alpha_WS_W + np.cross(w_WS_W, I_W @ w_WS_W))
        f_W = f_W - tool.mass * a_WCm_W
    F_Cm_S = np.concatenate([R_WS.T @ tau_W, R_WS.T @ f_W])
    return shift_wrench(F_Cm_S, -tool.p_SCm_S)
