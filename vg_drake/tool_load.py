"""The wrench a rigid tool exerts on its F/T sensor through its own weight and inertia.

Used to compensate a sensor reading so that it measures the hand alone. With everything about the tool's
centre of mass Cm and expressed in W, the tool's balance is
``F_sensor_on_tool + F_gravity + F_hand = [I alpha + w x I w; m a_Cm]``, so the sensor reads
``F_tool_on_sensor = F_hand + F_load`` with ``F_load = F_gravity - [I alpha + w x I w; m a_Cm]``.
"""

from dataclasses import dataclass

import numpy as np

from vg_drake.spatial import cross3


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

    Without the rates (``None``) only the weight is counted (a static compensation). Everything is worked
    out in S, where the tool's inertia is constant: ``f = m (g - a_Cm)``,
    ``tau_Cm = -(I alpha + w x I w)``, then ``tau_S = tau_Cm + p_SCm x f``.
    """
    R_SW = R_WS.T
    if w_WS_W is None:
        f_S = tool.mass * (R_SW @ gravity_W)
        return np.concatenate((cross3(tool.p_SCm_S, f_S), f_S))
    g_S, w_S, alpha_S, a_S = (R_SW @ np.array((gravity_W, w_WS_W, alpha_WS_W, a_WCm_W)).T).T
    f_S = tool.mass * (g_S - a_S)
    inertia = tool.I_Cm_S
    tau_S = cross3(tool.p_SCm_S, f_S) - inertia @ alpha_S - cross3(w_S, inertia @ w_S)
    return np.concatenate((tau_S, f_S))
