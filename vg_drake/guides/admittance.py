"""The admittance laws of the virtual robot (paper Eq. 11-28, 48, 50) as compiled kernels, in Drake order.

All 6-vectors are ``[rotational; translational]`` and expressed in W unless their name starts with ``t_``
(task frame K). ``R_t`` is the 6x6 task rotation of Eq. 23 whose columns are K's axes in W, so
``R_t.T @ x`` expresses a W vector in K. Gains are per-axis 6-vectors in K (from :class:`AxisGains`).
``drive`` is the sum ``u_s + F_ext + F_n`` of Eq. 48: the stiffness term (:mod:`vg_drake.guides.deadzone`),
the hand wrench at the tool and the virtual force.
"""

import math

import numpy as np

from vg_drake.jit import inlined_kernel, kernel
from vg_drake.robot.kinematics import damped_inverse_into, mat_vec, null_space_projector


@kernel
def selected_rows(matrix, selection):
    """The rows of ``matrix`` whose flag in ``selection`` is set: S applied to a Jacobian (Eq. 24)."""
    rows = 0
    for i in range(len(selection)):
        if selection[i]:
            rows += 1
    out = np.empty((rows, matrix.shape[1]))
    row = 0
    for i in range(len(selection)):
        if selection[i]:
            for j in range(matrix.shape[1]):
                out[row, j] = matrix[i, j]
            row += 1
    return out


@kernel
def velocity_level_command(V_WD, drive, R_t, damping, damping_negative=None):
    """Eq. 48 (Eq. 21 with Eq. 28): ``t_v_c = R_t^T v_d + D^-1 R_t^T drive``, in K [rad/s; m/s].

    With Eq. 22 this gives Eq. 17 per task axis, ``D e_v + K e_x = -F_ext`` (``e_v = v_d - v``): with
    v_d = 0 and a plain spring, ``D v + K x = F``, so a push moves the tool along F. With
    ``damping_negative`` (Eq. 50) an axis whose drive is negative, i.e. which moves in its negative direction
    relative to v_d, uses that damping instead.
    """
    t_drive = mat_vec(R_t, drive, True)
    t_v = mat_vec(R_t, V_WD, True)
    for i in range(6):
        d = damping[i]
        if damping_negative is not None and t_drive[i] < 0:
            d = damping_negative[i]
        t_v[i] += t_drive[i] / d
    return t_v


@kernel
def acceleration_level_command(e_v, A_WD, drive, R_t, mass, damping, damping_negative=None):
    """Eq. 27 in K: ``t_a_c = R_t^T a_d + M^-1 (D R_t^T e_v + R_t^T drive)`` [rad/s^2; m/s^2].

    With Eq. 12 this gives Eq. 13 per task axis, ``M a + D v + K x = F`` for a fixed desired pose. With
    ``damping_negative`` (Eq. 50) an axis moving in its negative direction relative to v_d (``R_t^T e_v > 0``)
    uses that damping.
    """
    t_e_v = mat_vec(R_t, e_v, True)
    t_drive = mat_vec(R_t, drive, True)
    t_a = mat_vec(R_t, A_WD, True)
    for i in range(6):
        d = damping[i]
        if damping_negative is not None and t_e_v[i] > 0:
            d = damping_negative[i]
        t_a[i] += (d * t_e_v[i] + t_drive[i]) / mass[i]
    return t_a


@inlined_kernel
def virtual_force(t_J, selection, qdot_n, scaling, limit, singular_value_threshold=0.05, max_damping=0.05):
    """Eq. 25-26 in K: ``t_F_n = A t_J (I - J_T^# J_T) qdot_n / alpha`` with ``J_T = S t_J``.

    ``t_J = R_t^T J`` is the Jacobian in K, ``selection`` the six flags of S. The tool velocity that the
    secondary joint velocity would cause outside the task space, scaled by A [N s/m, N m s/rad], becomes a
    force; ``alpha = max(1, max_i |F_n,i| / F_n,i,max)`` scales it down as a whole so that every component
    stays within ``limit``. Its components on the selected axes are zero (``J_T (I - J_T^# J_T) = 0``).
    """
    n = t_J.shape[1]
    J_T = selected_rows(t_J, selection)
    pinv = np.empty((n, J_T.shape[0]))
    damped_inverse_into(J_T, singular_value_threshold, max_damping, pinv)
    N = np.empty((n, n))
    null_space_projector(pinv, J_T, N)
    motion = np.empty(n)
    for i in range(n):
        total = 0.0
        for k in range(n):
            total += N[i, k] * qdot_n[k]
        motion[i] = total
    force = np.empty(6)
    alpha = 1.0
    for i in range(6):
        if selection[i]:
            force[i] = 0.0  # exactly zero, not 1e-17: the task is untouched by construction
            continue
        total = 0.0
        for k in range(n):
            total += t_J[i, k] * motion[k]
        force[i] = scaling[i] * total
        alpha = max(alpha, abs(force[i]) / limit[i])
    for i in range(6):
        force[i] /= alpha
    return force


@inlined_kernel
def force_filter_rate(F_ext, F_hat, R_t, mass, damping):
    """Eq. 18 as an ODE per task axis, ``dF_hat/dt = (D/M) (F_ext - F_hat)``, mapped back to W."""
    t = mat_vec(R_t, F_ext - F_hat, True)
    for i in range(6):
        t[i] *= damping[i] / mass[i]
    return mat_vec(R_t, t, False)


@inlined_kernel
def force_filter_step(F_ext, F_hat, R_t, mass, damping, time_step):
    """One exact zero-order-hold step of Eq. 18: ``F_hat += (1 - exp(-h D/M)) (F_ext - F_hat)`` per axis."""
    t = mat_vec(R_t, F_ext - F_hat, True)
    for i in range(6):
        t[i] *= -math.expm1(-time_step * damping[i] / mass[i])
    return F_hat + mat_vec(R_t, t, False)
