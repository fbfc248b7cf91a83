"""The wrench a rigid tool exerts on its F/T sensor through its own weight and inertia.

Used to compensate a sensor reading so that it measures the hand alone. With everything about the tool's
centre of mass Cm and expressed in W, the tool's balance is
``F_sensor_on_tool + F_gravity + F_hand = [I alpha + w x I w; m a_Cm]``, so the sensor reads
``F_tool_on_sensor = F_hand + F_load`` with ``F_load = F_gravity - [I alpha + w x I w; m a_Cm]``.
"""

from dataclasses import dataclass

import numpy as np

from vg_drake.jit import kernel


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
    """F_load at the sensor origin S, expressed in S, ``[tau; f]`` [N m; N] (:func:`tool_load_wrench`).

    Without the rates (``None``) only the weight is counted (a static compensation)."""
    with_inertia = w_WS_W is not None
    zero = np.zeros(3)
    return tool_load_wrench(
        tool.mass,
        np.asarray(tool.p_SCm_S, dtype=float),
        np.asarray(tool.I_Cm_S, dtype=float),
        np.asarray(R_WS, dtype=float),
        np.asarray(gravity_W, dtype=float),
        with_inertia,
        np.asarray(w_WS_W, dtype=float) if with_inertia else zero,
        np.asarray(alpha_WS_W, dtype=float) if with_inertia else zero,
        np.asarray(a_WCm_W, dtype=float) if with_inertia else zero,
    )


@kernel
def tool_load_wrench(mass, p_SCm_S, I_Cm_S, R_WS, gravity_W, with_inertia, w_WS_W, alpha_WS_W, a_WCm_W):
    """F_load of the module doc at S, in S. Everything is worked out in S, where the tool's inertia is
    constant: ``f = m (g - a_Cm)``, ``tau_Cm = -(I alpha + w x I w)``, then ``tau_S = tau_Cm + p_SCm x f``;
    without inertia (``with_inertia`` False) the weight alone, ``f = m g``."""
    g, w, alpha, a = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for i in range(3):  # R_SW x = R_WS^T x
        g[i] = R_WS[0, i] * gravity_W[0] + R_WS[1, i] * gravity_W[1] + R_WS[2, i] * gravity_W[2]
        w[i] = R_WS[0, i] * w_WS_W[0] + R_WS[1, i] * w_WS_W[1] + R_WS[2, i] * w_WS_W[2]
        alpha[i] = R_WS[0, i] * alpha_WS_W[0] + R_WS[1, i] * alpha_WS_W[1] + R_WS[2, i] * alpha_WS_W[2]
        a[i] = R_WS[0, i] * a_WCm_W[0] + R_WS[1, i] * a_WCm_W[1] + R_WS[2, i] * a_WCm_W[2]
    F = np.zeros(6)
    for i in range(3):
        F[3 + i] = mass * (g[i] - a[i]) if with_inertia else mass * g[i]
    f, p = F[3:], p_SCm_S
    F[0] = p[1] * f[2] - p[2] * f[1]
    F[1] = p[2] * f[0] - p[0] * f[2]
    F[2] = p[0] * f[1] - p[1] * f[0]
    if with_inertia:
        I_w = np.empty(3)
        for i in range(3):
            I_w[i] = I_Cm_S[i, 0] * w[0] + I_Cm_S[i, 1] * w[1] + I_Cm_S[i, 2] * w[2]
            F[i] -= I_Cm_S[i, 0] * alpha[0] + I_Cm_S[i, 1] * alpha[1] + I_Cm_S[i, 2] * alpha[2]
        F[0] -= w[1] * I_w[2] - w[2] * I_w[1]
        F[1] -= w[2] * I_w[0] - w[0] * I_w[2]
        F[2] -= w[0] * I_w[1] - w[1] * I_w[0]
    return F
