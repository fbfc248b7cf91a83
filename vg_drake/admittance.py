"""The admittance laws of the virtual robot as plain functions (paper Eq. 11-22), in Drake order.

All 6-vectors are ``[rotational; translational]`` and expressed in W unless their name starts with ``t_``
(task frame K). ``R_t`` is the 6x6 task rotation of Eq. 23 whose columns are K's axes in W, so
``R_t.T @ x`` expresses a W vector in K. Gains are per-axis 6-vectors in K (from :class:`AxisGains`).
"""

import numpy as np


def velocity_level_command(
    e_x: np.ndarray,
    V_WD: np.ndarray,
    F_ext: np.ndarray,
    R_t: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
) -> np.ndarray:
    """Eq. 21: ``t_v_c = R_t^T v_d + D^-1 (K R_t^T e_x + R_t^T F_ext)``, in K [rad/s; m/s].

    With Eq. 22 (exact inverse kinematics) this gives Eq. 17, ``D e_v + K e_x = -F_ext`` per task axis,
    ``e_v = v_d - v``: with v_d = 0 and p_d = 0, ``D v + K x = F``, so a push moves the tool along F.
    """
    return R_t.T @ V_WD + (stiffness * (R_t.T @ e_x) + R_t.T @ F_ext) / damping


def acceleration_level_command(
    e_x: np.ndarray,
    e_v: np.ndarray,
    A_WD: np.ndarray,
    F_ext: np.ndarray,
    R_t: np.ndarray,
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
) -> np.ndarray:
    """Eq. 11 in K: ``t_a_c = R_t^T a_d + M^-1 (D R_t^T e_v + K R_t^T e_x + R_t^T F_ext)`` [rad/s^2; m/s^2].

    With Eq. 12 this gives Eq. 13, ``M de_v + D e_v + K e_x = -F_ext`` per task axis, i.e.
    ``M a + D v + K x = F`` for a fixed desired pose.
    """
    return R_t.T @ A_WD + (damping * (R_t.T @ e_v) + stiffness * (R_t.T @ e_x) + R_t.T @ F_ext) / mass


def force_filter_rate(
    F_ext: np.ndarray, F_hat: np.ndarray, R_t: np.ndarray, mass: np.ndarray, damping: np.ndarray
) -> np.ndarray:
    """Eq. 18 as an ODE per task axis, ``dF_hat/dt = (D/M) (F_ext - F_hat)``, mapped back to W."""
    return R_t @ ((damping / mass) * (R_t.T @ (F_ext - F_hat)))


def force_filter_step(
    F_ext: np.ndarray,
    F_hat: np.ndarray,
    R_t: np.ndarray,
    mass: np.ndarray,
    damping: np.ndarray,
    time_step: float,
) -> np.ndarray:
    """One exact zero-order-hold step of Eq. 18: ``F_hat += (1 - exp(-h D/M)) (F_ext - F_hat)`` per axis."""
    blend = -np.expm1(-time_step * damping / mass)
    return F_hat + R_t @ (blend * (R_t.T @ (F_ext - F_hat)))
