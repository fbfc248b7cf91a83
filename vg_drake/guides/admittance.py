"""The admittance laws of the virtual robot as plain functions (paper Eq. 11-28, 48, 50), in Drake order.

All 6-vectors are ``[rotational; translational]`` and expressed in W unless their name starts with ``t_``
(task frame K). ``R_t`` is the 6x6 task rotation of Eq. 23 whose columns are K's axes in W, so
``R_t.T @ x`` expresses a W vector in K. Gains are per-axis 6-vectors in K (from :class:`AxisGains`).
``drive`` is the sum ``u_s + F_ext + F_n`` of Eq. 48: the stiffness term (:mod:`vg_drake.guides.deadzone`),
the hand wrench at the tool and the virtual force.
"""

import numpy as np

from vg_drake.robot.kinematics import damped_inverse


def velocity_level_command(
    V_WD: np.ndarray,
    drive: np.ndarray,
    R_t: np.ndarray,
    damping: np.ndarray,
    damping_negative: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 48 (Eq. 21 with Eq. 28): ``t_v_c = R_t^T v_d + D^-1 R_t^T drive``, in K [rad/s; m/s].

    With Eq. 22 this gives Eq. 17 per task axis, ``D e_v + K e_x = -F_ext`` (``e_v = v_d - v``): with
    v_d = 0 and a plain spring, ``D v + K x = F``, so a push moves the tool along F. With
    ``damping_negative`` (Eq. 50) an axis whose drive is negative, i.e. which moves in its negative direction
    relative to v_d, uses that damping instead.
    """
    t_drive = R_t.T @ drive
    if damping_negative is not None:
        damping = np.where(t_drive < 0, damping_negative, damping)
    return R_t.T @ V_WD + t_drive / damping


def acceleration_level_command(
    e_v: np.ndarray,
    A_WD: np.ndarray,
    drive: np.ndarray,
    R_t: np.ndarray,
    mass: np.ndarray,
    damping: np.ndarray,
    damping_negative: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 27 in K: ``t_a_c = R_t^T a_d + M^-1 (D R_t^T e_v + R_t^T drive)`` [rad/s^2; m/s^2].

    With Eq. 12 this gives Eq. 13 per task axis, ``M a + D v + K x = F`` for a fixed desired pose. With
    ``damping_negative`` (Eq. 50) an axis moving in its negative direction relative to v_d (``R_t^T e_v > 0``)
    uses that damping.
    """
    t_e_v = R_t.T @ e_v
    if damping_negative is not None:
        damping = np.where(t_e_v > 0, damping_negative, damping)
    return R_t.T @ A_WD + (damping * t_e_v + R_t.T @ drive) / mass


def virtual_force(
    t_J: np.ndarray,
    selection: np.ndarray,
    qdot_n: np.ndarray,
    scaling: np.ndarray,
    limit: np.ndarray,
    singular_value_threshold: float = 0.05,
    max_damping: float = 0.05,
) -> np.ndarray:
    """Eq. 25-26 in K: ``t_F_n = A t_J (I - J_T^# J_T) qdot_n / alpha`` with ``J_T = S t_J``.

    ``t_J = R_t^T J`` is the Jacobian in K, ``selection`` the six flags of S. The tool velocity that the
    secondary joint velocity would cause outside the task space, scaled by A [N s/m, N m s/rad], becomes a
    force; ``alpha = max(1, max_i |F_n,i| / F_n,i,max)`` scales it down as a whole so that every component
    stays within ``limit``. Its components on the selected axes are zero (``J_T (I - J_T^# J_T) = 0``).
    """
    task = damped_inverse(t_J[selection], singular_value_threshold, max_damping)
    force = scaling * (t_J @ (task.null_space() @ qdot_n))
    force[selection] = 0.0  # exactly zero, not 1e-17: the task is untouched by construction
    alpha = max(1.0, float(np.max(np.abs(force) / limit)))
    return force / alpha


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
