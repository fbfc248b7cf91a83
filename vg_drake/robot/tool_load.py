"""The wrench a rigid tool exerts on its F/T sensor through its own weight and inertia.

Used to compensate a sensor reading so that it measures the hand alone. With everything about the tool's
centre of mass Cm and expressed in W, the tool's balance is
``F_sensor_on_tool + F_gravity + F_hand = [I alpha + w x I w; m a_Cm]``, so the sensor reads
``F_tool_on_sensor = F_hand + F_load`` with ``F_load = F_gravity - [I alpha + w x I w; m a_Cm]``.
"""

from dataclasses import dataclass

import numpy as np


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
    ``tau_Cm = -(I alpha + w x I w)``, then ``tau_S = tau_Cm + p_SCm x f``. The sensor evaluates this at
    every plant step, so the 3-vector algebra is done on floats (several times faster than NumPy on
    vectors this small).
    """
    R_SW = R_WS.T
    if w_WS_W is None:
        f = (tool.mass * (R_SW @ gravity_W)).tolist()
        return np.array((*_cross(tool.p_SCm_S.tolist(), f), *f))
    g, w, alpha, a = (R_SW @ np.array((gravity_W, w_WS_W, alpha_WS_W, a_WCm_W)).T).T.tolist()
    m = tool.mass
    f = [m * (g[i] - a[i]) for i in range(3)]
    I = tool.I_Cm_S.tolist()  # noqa: E741 (the inertia matrix)
    I_alpha = [I[i][0] * alpha[0] + I[i][1] * alpha[1] + I[i][2] * alpha[2] for i in range(3)]
    I_w = [I[i][0] * w[0] + I[i][1] * w[1] + I[i][2] * w[2] for i in range(3)]
    moment = _cross(tool.p_SCm_S.tolist(), f)
    gyroscopic = _cross(w, I_w)
    tau = [moment[i] - I_alpha[i] - gyroscopic[i] for i in range(3)]
    return np.array((*tau, *f))


def _cross(a: list[float], b: list[float]) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
