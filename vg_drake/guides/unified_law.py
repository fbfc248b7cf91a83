"""One control step of the admittance-controlled virtual robot (paper Eq. 8-28, 44-54) as a compiled kernel:
the law that :class:`vg_drake.systems.virtual_robot.AdmittanceVirtualRobot` runs at every tick.

:func:`tool_kinematics` evaluates the tool frame at q_v (pose, Jacobian J, its damped inverse J^#, and at the
acceleration level the bias ``Jdot v``); :func:`virtual_robot_step`, the robot's one step kernel, evaluates
the law on a packed guide (:mod:`vg_drake.guides.packing`) and integrates it. The equations, with every
symbol, are in the virtual robot's docstring; the parts are the kernels of :mod:`vg_drake.guides.admittance`
and :mod:`vg_drake.guides.deadzone`.

``settings`` is the layout :data:`LAW_SETTINGS`, packed by :func:`pack_settings`; ``bounds`` the rows
:data:`JOINT_BOUNDS` (:func:`pack_joint_bounds`); the ``virtual_tool`` output the layout :data:`VIRTUAL_TOOL`
followed by J^# (n x 6, row-major).

Status codes the law returns: ``LAW_OK``, or the cause of a fault (``LAW_FAULTS`` names them): an input that
is not finite (the wrench, tau_ext, the guide, the state) or a law whose result is not finite. On a fault the
robot holds: zero joint velocity at the velocity level (discrete: reached by braking at the joint acceleration
bound), braking within one step at the acceleration level, the virtual force zero, and the force filter's
state kept (continuous time: its rate zero; discrete: kept, or reset to zero when it is itself poisoned), so
nothing non-finite reaches the state and the law recovers at the first valid input. Faults found outside the
law (a stale F/T reading, a stale arm status, an arm that does not follow) are passed in as ``forced_fault``
and held for alike.
"""

import numpy as np

from vg_drake.guides.admittance import (
    acceleration_level_command,
    force_filter_rate,
    force_filter_step,
    selected_rows,
    velocity_level_command,
    virtual_force,
)
from vg_drake.guides.deadzone import stiffness_term_packed
from vg_drake.guides.packing import (
    A_WD,
    BODY_GAIN,
    COMMAND_SIZE,
    DAMPING,
    DAMPING_NEGATIVE,
    FORCE_LIMIT,
    HAS_DAMPING_NEGATIVE,
    HAS_FORCE_LIMIT,
    HAS_NULL_SPACE,
    HAS_PATH_SPEED_LIMIT,
    MASS,
    P_WD,
    PATH_J_S,
    PATH_SPEEDS,
    POSTURE_GAIN,
    Q_OPT,
    R_O,
    R_P,
    R_WD,
    SELECTION,
    V_WD,
    VIRTUAL_FORCE_LIMIT,
    VIRTUAL_FORCE_SCALING,
)
from vg_drake.jit import copy_into, inlined_kernel, kernel
from vg_drake.layout import Layout
from vg_drake.robot.chain import (
    MOTION_P_AT,
    MOTION_R_AT,
    MOTION_V_AT,
    TOOL_MOTION,
    chain_bias_acceleration,
    chain_kinematics,
)
from vg_drake.robot.kinematics import (
    JointLimits,
    damped_inverse_into,
    limit_velocity_into,
    mat_t_mat,
    mat_vec,
    null_space_projector,
    velocity_bounds_into,
)
from vg_drake.robot.spatial import pose_error_from_parts, sensor_wrench_in_world
from vg_drake.robot.speed_bounds import held_path_rate

LAW_OK, VELOCITY_NOT_FINITE, ACCELERATION_NOT_FINITE = 0, 1, 2
WRENCH_NOT_FINITE, TORQUE_NOT_FINITE, GUIDE_NOT_FINITE, STATE_NOT_FINITE = 3, 4, 5, 6
WRENCH_IMPLAUSIBLE, WRENCH_STALE, ARM_STATUS_STALE, ARM_NOT_FOLLOWING = 7, 8, 9, 10
WRENCH_FROZEN, WRENCH_DRIFTING = 11, 12
LAW_FAULTS = {
    VELOCITY_NOT_FINITE: "the velocity-level law is not finite",
    ACCELERATION_NOT_FINITE: "the acceleration-level law is not finite",
    WRENCH_NOT_FINITE: "the measured wrench is not finite",
    TORQUE_NOT_FINITE: "the external torque is not finite",
    GUIDE_NOT_FINITE: "the guide command holds NaN",
    STATE_NOT_FINITE: "the virtual robot's state is not finite",
    WRENCH_IMPLAUSIBLE: "the measured wrench is implausibly large",
    WRENCH_STALE: "the F/T reading is stale (its sequence number stopped)",
    ARM_STATUS_STALE: "the arm's status is stale (its time stopped)",
    ARM_NOT_FOLLOWING: "the arm does not follow the command (tracking error or joint speed above the limits)",
    WRENCH_FROZEN: "the F/T reading is frozen (it repeats exactly, holding a force, its sequence counting)",
    WRENCH_DRIFTING: "the F/T reading drifts (a force growing steadily for longer than a hand pushes)",
}


LAW_SETTINGS = Layout(
    "virtual robot settings",
    [
        ("acceleration_level", 1, "1: the acceleration level (Eq. 27), 0: the velocity level (Eq. 48)"),
        ("continuous", 1, "1: continuous time, 0: a periodic step"),
        ("force_filter", 1, "1: Eq. 18's filter on the wrench"),
        ("naive_redundancy", 1, "1: Eq. 16 with J_T = S R_t^T J instead of virtual forces"),
        ("time_step", 1, "h [s]"),
        ("braking_time", 1, "how fast a hold brakes in continuous time [s]"),
        ("singular_value_threshold", 1, "the damped inverse's threshold [-]"),
        ("max_damping", 1, "the damped inverse's largest damping [-]"),
        ("self_motion_damping", 1, "k_n of the free null-space acceleration [1/s]"),
        ("joint_limit_gain", 1, "the position-limit damper's gain [1/s]"),
        ("plausible_force", 1, "a larger force is held as a fault [N]"),
        ("plausible_torque", 1, "a larger torque is held as a fault [N m]"),
        ("wrench_in_sensor_frame", 1, "1: the measured wrench is the sensor's F_S_S, 0: F_T_W"),
    ],
)
(
    SET_ACCELERATION,
    SET_CONTINUOUS,
    SET_FILTER,
    SET_NAIVE,
    SET_STEP,
    SET_BRAKING_TIME,
    SET_THRESHOLD,
    SET_MAX_DAMPING,
    SET_SELF_MOTION_DAMPING,
    SET_JOINT_LIMIT_GAIN,
    SET_PLAUSIBLE_FORCE,
    SET_PLAUSIBLE_TORQUE,
    SET_SENSOR_FRAME,
) = (LAW_SETTINGS.offset(field) for field in LAW_SETTINGS.offsets)
# The rows of the joint bounds array the law reads (:func:`pack_joint_bounds`), one column a joint.
JOINT_BOUNDS = ("lower", "upper", "speed", "max_acceleration")
BOUND_LOWER, BOUND_UPPER, BOUND_SPEED, BOUND_ACCELERATION = range(len(JOINT_BOUNDS))
# The virtual robot's virtual_tool output: the tool's motion and the hand wrench, then J^# (n x 6).
VIRTUAL_TOOL = Layout(
    "virtual tool", [*TOOL_MOTION.fields, ("F_T_W", 6, "the hand wrench at T in W [N m; N]")]
)
TOOL_F_AT, TOOL_J_PINV_AT = VIRTUAL_TOOL.offset("F_T_W"), VIRTUAL_TOOL.size


def pack_settings(
    *,
    acceleration_level: bool,
    continuous: bool,
    force_filter: bool,
    naive_redundancy: bool,
    time_step: float,
    braking_time: float,
    singular_value_threshold: float,
    max_damping: float,
    self_motion_damping: float,
    joint_limit_gain: float,
    plausible_force: float,
    plausible_torque: float,
    wrench_in_sensor_frame: bool,
) -> np.ndarray:
    """The law's settings as the array :func:`virtual_robot_step` reads (:data:`LAW_SETTINGS`)."""
    return LAW_SETTINGS.pack(
        acceleration_level=float(acceleration_level),
        continuous=float(continuous),
        force_filter=float(force_filter),
        naive_redundancy=float(naive_redundancy),
        time_step=time_step,
        braking_time=braking_time,
        singular_value_threshold=singular_value_threshold,
        max_damping=max_damping,
        self_motion_damping=self_motion_damping,
        joint_limit_gain=joint_limit_gain,
        plausible_force=plausible_force,
        plausible_torque=plausible_torque,
        wrench_in_sensor_frame=float(wrench_in_sensor_frame),
    )


def pack_joint_bounds(limits: JointLimits, max_acceleration: np.ndarray) -> np.ndarray:
    """The joints' position, speed and acceleration bounds as the array the law reads: the rows
    :data:`JOINT_BOUNDS` (lower, upper [rad], speed [rad/s], max_acceleration [rad/s^2]), a column a joint."""
    rows = (limits.lower, limits.upper, limits.speed, max_acceleration)
    return np.ascontiguousarray(np.vstack([np.asarray(row, dtype=float) for row in rows]))


@kernel
def tool_kinematics(segments, axes, q, v, with_bias, threshold, max_damping, R_WT, p_WT, J, J_pinv, bias):
    """The tool frame at q (and v): R_WT, p_WT, J, its damped inverse J^# and, ``with_bias``, ``Jdot v``.
    Returns 1 if the inverse damped a direction, else 0 (-1: q not finite)."""
    n = axes.shape[0]
    joint_axes, joint_origins = np.empty((n, 3)), np.empty((n, 3))
    chain_kinematics(segments, axes, q, R_WT, p_WT, J, joint_axes, joint_origins)
    if with_bias:
        chain_bias_acceleration(joint_axes, joint_origins, p_WT, v, bias)
    return damped_inverse_into(J, threshold, max_damping, J_pinv)


@kernel
def task_rotation(command):
    """R_t of Eq. 23 (6x6, Drake order) of a packed command."""
    R_t = np.zeros((6, 6))
    for i in range(3):
        for j in range(3):
            R_t[i, j] = command[R_O + 3 * i + j]
            R_t[3 + i, 3 + j] = command[R_P + 3 * i + j]
    return R_t


@kernel
def admitted_wrench(command, R_t, F_total):
    """The external wrench a packed command admits: ``F_total``, or, with a force limit, ``F_total`` less
    what its task-axis components ``R_t^T F_total`` have beyond ``+-force_limit`` (``F_total`` itself when no
    component exceeds: the paper's law within the bound, to the last bit)."""
    if command[HAS_FORCE_LIMIT] < 0.5:
        return F_total
    t_F = mat_vec(R_t, F_total, True)
    excess = np.zeros(6)
    over = False
    for i in range(6):
        limit = command[FORCE_LIMIT + i]
        if t_F[i] > limit:
            excess[i], over = t_F[i] - limit, True
        elif t_F[i] < -limit:
            excess[i], over = t_F[i] + limit, True
    if not over:
        return F_total
    return F_total - mat_vec(R_t, excess, False)


@kernel
def _drive(command, R_t, R_WT, p_WT, F_total):
    """``u_s + F + F_n`` (W) of Eq. 48 and 27 for one command, the external part as it admits it."""
    desired_rotation = command[R_WD : R_WD + 9].reshape((3, 3))
    e_x = pose_error_from_parts(desired_rotation, command[P_WD : P_WD + 3], R_WT, p_WT)
    return stiffness_term_packed(e_x, command, p_WT) + admitted_wrench(command, R_t, F_total)


@inlined_kernel
def task_velocity(command, R_WT, p_WT, F_total):
    """Eq. 48 for one packed command, mapped to W: ``R_t t_v_c``."""
    R_t = task_rotation(command)
    drive = _drive(command, R_t, R_WT, p_WT, F_total)
    damping = command[DAMPING : DAMPING + 6]
    V = command[V_WD : V_WD + 6]
    if command[HAS_DAMPING_NEGATIVE] > 0.5:
        t_v = velocity_level_command(V, drive, R_t, damping, command[DAMPING_NEGATIVE : DAMPING_NEGATIVE + 6])
    else:
        t_v = velocity_level_command(V, drive, R_t, damping, None)
    return mat_vec(R_t, t_v, False)


@inlined_kernel
def task_acceleration(command, R_WT, p_WT, J, bias, v, F_total):
    """Eq. 27 for one packed command, mapped to W, less the bias acceleration: ``R_t t_a_c - Jdot v``."""
    R_t = task_rotation(command)
    drive = _drive(command, R_t, R_WT, p_WT, F_total)
    e_v = command[V_WD : V_WD + 6] - mat_vec(J, v, False)
    A = command[A_WD : A_WD + 6]
    mass, damping = command[MASS : MASS + 6], command[DAMPING : DAMPING + 6]
    if command[HAS_DAMPING_NEGATIVE] > 0.5:
        negative = command[DAMPING_NEGATIVE : DAMPING_NEGATIVE + 6]
        t_a = acceleration_level_command(e_v, A, drive, R_t, mass, damping, negative)
    else:
        t_a = acceleration_level_command(e_v, A, drive, R_t, mass, damping, None)
    return mat_vec(R_t, t_a, False) - bias


@kernel
def path_rate_cut(blend, V, J_pinv, cut) -> bool:
    """The blend's path-speed limits (each command's that has one) on the blended twist V: into ``cut``, the
    twist to take off V so that its path rate along each limit's J_s is within that limit's Eq. 42 bound
    (taken off along the path tangent p': the motion across the path and the rotation are kept); returns
    whether any limit cut. Without a limit that binds, ``cut`` is zero and V is the paper's law to the last
    bit."""
    commands, _, parts = blend
    cut[:] = 0.0
    binds = False
    for part in range(parts):
        command = commands[part]
        if command[HAS_PATH_SPEED_LIMIT] < 0.5:
            continue
        J_s = command[PATH_J_S : PATH_J_S + 6]
        excess = held_path_rate(V - cut, J_s, command[PATH_SPEEDS : PATH_SPEEDS + 3], J_pinv)
        if excess != 0.0:
            for k in range(3, 6):
                cut[k] += excess * J_s[k]
            binds = True
    return binds


@kernel
def _selection(command):
    mask = np.empty(6, dtype=np.bool_)
    for i in range(6):
        mask[i] = command[SELECTION + i] > 0.5
    return mask


@inlined_kernel
def _secondary_velocity(command, q, J, F, tau, has_tau):
    """qdot_n of Eq. 54: ``K1 (q_opt - q) + K2 (tau_ext - J^T F)`` (the links' share of tau_ext)."""
    n = len(q)
    qdot_n = np.empty(n)
    for i in range(n):
        qdot_n[i] = command[POSTURE_GAIN] * (command[Q_OPT + i] - q[i])
    if command[BODY_GAIN] > 0 and has_tau:
        tau_body = tau - mat_vec(J, F, True)
        for i in range(n):
            qdot_n[i] += command[BODY_GAIN] * tau_body[i]
    return qdot_n


@kernel
def _input_fault(q, v, F_hat, F, tau, has_tau, guide, filtering, plausible_force, plausible_torque) -> int:
    """The first input of the law that is not finite (a status code), or LAW_OK. The guide may hold infinite
    dead-zone bounds (no wall on that side), so only NaN counts there."""
    if not (np.isfinite(q.sum()) and np.isfinite(v.sum()) and (not filtering or np.isfinite(F_hat.sum()))):
        return STATE_NOT_FINITE
    if not np.isfinite(F.sum()):
        return WRENCH_NOT_FINITE
    if F[3] * F[3] + F[4] * F[4] + F[5] * F[5] > plausible_force * plausible_force:
        return WRENCH_IMPLAUSIBLE
    if F[0] * F[0] + F[1] * F[1] + F[2] * F[2] > plausible_torque * plausible_torque:
        return WRENCH_IMPLAUSIBLE
    if has_tau and not np.isfinite(tau.sum()):
        return TORQUE_NOT_FINITE
    for value in guide:  # (not a sum: +inf and -inf bounds would add up to NaN)
        if np.isnan(value):
            return GUIDE_NOT_FINITE
    return LAW_OK


@inlined_kernel
def _hold(settings, bounds, q, v, F_hat, out) -> None:
    """The fail-safe outputs ``out = (rate, filtered_next, F_n)`` (module doc): the velocity level stops
    (discrete: brakes from the last commanded joint velocity as fast as the acceleration bound allows,
    :func:`bound_acceleration`, so a hold never commands a step of acceleration above the bound; at most
    ``speed / max_acceleration``, 33 ms at the defaults), the acceleration level brakes to rest within one
    step (a velocity that is not finite counts as rest), the virtual force is zero and the force filter holds
    its state (or, discrete, restarts from zero when that state is not finite)."""
    rate, filtered_next, F_n = out
    acceleration = settings[SET_ACCELERATION] > 0.5
    continuous = settings[SET_CONTINUOUS] > 0.5
    time_step, braking_time = settings[SET_STEP], settings[SET_BRAKING_TIME]
    lower, upper, speed = bounds[BOUND_LOWER], bounds[BOUND_UPPER], bounds[BOUND_SPEED]
    joint_limit_gain = settings[SET_JOINT_LIMIT_GAIN]
    n = len(q)
    F_n[:] = 0.0
    if settings[SET_FILTER] > 0.5:
        if continuous or not np.isfinite(F_hat.sum()):
            filtered_next[:] = 0.0
        else:
            copy_into(filtered_next, 0, F_hat)
    if not acceleration:
        rate[:] = 0.0
        if not continuous and np.isfinite(q.sum()) and np.isfinite(v.sum()):
            bound_acceleration(q, v, rate, bounds, time_step, joint_limit_gain)
        return
    step = time_step if time_step > 0 else braking_time
    q_safe = q.copy()
    for i in range(n):
        if not np.isfinite(q_safe[i]):
            q_safe[i] = 0.5 * (lower[i] + upper[i])
    limited = np.empty(n)
    limit_velocity_into(q_safe, np.zeros(n), lower, upper, speed, joint_limit_gain, limited)
    for i in range(n):
        rate[i] = (limited[i] - v[i]) / step if np.isfinite(v[i]) else 0.0


@inlined_kernel
def _null_space_motion(blend, q, J, F, tau, has_tau, threshold, max_damping, F_n):
    """The blended commands' secondary task qdot_n (Eq. 54) and, into ``F_n``, their virtual forces in W
    (Eq. 25-26, for the DOFs a command's S leaves out); returns qdot_n and whether any command has a
    secondary task."""
    commands, weights, parts = blend
    qdot_n = np.zeros(len(q))
    has_secondary = False
    for i in range(6):
        F_n[i] = 0.0
    for part in range(parts):
        command = commands[part]
        if command[HAS_NULL_SPACE] < 0.5:
            continue
        secondary = _secondary_velocity(command, q, J, F, tau, has_tau)
        has_secondary = True
        qdot_n += weights[part] * secondary
        mask = _selection(command)
        if not mask.all():
            R_t = task_rotation(command)
            t_F_n = virtual_force(
                mat_t_mat(R_t, J),
                mask,
                secondary,
                command[VIRTUAL_FORCE_SCALING : VIRTUAL_FORCE_SCALING + 6],
                command[VIRTUAL_FORCE_LIMIT : VIRTUAL_FORCE_LIMIT + 6],
                threshold,
                max_damping,
            )
            F_n += weights[part] * mat_vec(R_t, t_F_n, False)
    return qdot_n, has_secondary


@inlined_kernel
def _task_map(settings, first, J, J_pinv):
    """How task motion maps to joint motion: ``(inverse, N, naive, mask, R_t)``. With virtual forces (the
    default) the damped inverse J^# and its null-space projector N. The naive redundancy resolution (Eq. 16
    with the task Jacobian J_T = S R_t^T J, whose rows change with S) is kept to show what the virtual forces
    avoid: then J_T's damped inverse and projector, from the first command (S, R_t) alone."""
    n = J.shape[1]
    R_t0 = task_rotation(first)
    mask0 = _selection(first)
    naive = settings[SET_NAIVE] > 0.5 and not mask0.all()
    N = np.empty((n, n))
    if naive:
        J_T = selected_rows(mat_t_mat(R_t0, J), mask0)
        inverse = np.empty((n, J_T.shape[0]))
        damped_inverse_into(J_T, settings[SET_THRESHOLD], settings[SET_MAX_DAMPING], inverse)
        null_space_projector(inverse, J_T, N)
    else:
        inverse = J_pinv
        null_space_projector(J_pinv, J, N)
    return inverse, N, naive, mask0, R_t0


@inlined_kernel
def _acceleration_rate(settings, bounds, kinematics, blend, q, v, F_total, qdot_n, task_map, rate) -> int:
    """Eq. 27 blended, mapped to qddot (with ``k_n (qdot_n - v)`` in the null space), into ``rate``; the
    resulting velocity kept within the position-limit damper's bounds and the acceleration bound."""
    R_WT, p_WT, J, J_pinv, bias = kinematics
    commands, weights, parts = blend
    inverse, N, naive, mask0, R_t0 = task_map
    n = len(q)
    time_step = settings[SET_STEP]
    step = time_step if time_step > 0 else settings[SET_BRAKING_TIME]
    a_W = np.zeros(6)
    for part in range(parts):
        a_W += weights[part] * task_acceleration(commands[part], R_WT, p_WT, J, bias, v, F_total)
    # A path-speed limit holds the twist this acceleration reaches after the step, J v + step (a_W + bias).
    cut = np.empty(6)
    if path_rate_cut(blend, mat_vec(J, v, False) + step * (a_W + bias), J_pinv, cut):
        a_W -= cut / step
    qddot_n = settings[SET_SELF_MOTION_DAMPING] * (qdot_n - v)
    target = a_W
    if naive:
        target = mat_vec(R_t0, a_W, True)[mask0]
    qddot = mat_vec(inverse, target, False) + mat_vec(N, qddot_n, False)
    v_next = v + step * qddot
    if not np.isfinite(v_next.sum()):
        return ACCELERATION_NOT_FINITE
    limited = np.empty(n)
    lower, upper, speed = bounds[BOUND_LOWER], bounds[BOUND_UPPER], bounds[BOUND_SPEED]
    limit_velocity_into(q, v_next, lower, upper, speed, settings[SET_JOINT_LIMIT_GAIN], limited)
    for i in range(n):
        rate[i] = (limited[i] - v[i]) / step
    max_acceleration = bounds[BOUND_ACCELERATION]
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(rate[i]) / max_acceleration[i])
    for i in range(n):
        rate[i] /= scale
    return LAW_OK


@inlined_kernel
def _velocity_rate(settings, bounds, kinematics, blend, q, v, F_total, qdot_n, has_secondary, task_map, out):
    """Eq. 48 blended, mapped to qdot (with qdot_n in the null space), into ``out``'s rate; kept within the
    position-limit damper's bounds and, discrete, the acceleration bound from v."""
    R_WT, p_WT, _, J_pinv, _ = kinematics
    commands, weights, parts = blend
    inverse, N, naive, mask0, R_t0 = task_map
    rate, filtered_next, _ = out
    v_W = np.zeros(6)
    for part in range(parts):
        v_W += weights[part] * task_velocity(commands[part], R_WT, p_WT, F_total)
    cut = np.empty(6)
    if path_rate_cut(blend, v_W, J_pinv, cut):
        v_W -= cut
    target = v_W
    if naive:
        target = mat_vec(R_t0, v_W, True)[mask0]
    qdot = mat_vec(inverse, target, False)
    if has_secondary:
        qdot += mat_vec(N, qdot_n, False)
    if not (np.isfinite(qdot.sum()) and np.isfinite(filtered_next.sum())):
        return VELOCITY_NOT_FINITE
    gain = settings[SET_JOINT_LIMIT_GAIN]
    limit_velocity_into(q, qdot, bounds[BOUND_LOWER], bounds[BOUND_UPPER], bounds[BOUND_SPEED], gain, rate)
    if settings[SET_CONTINUOUS] < 0.5:
        bound_acceleration(q, v, rate, bounds, settings[SET_STEP], gain)
    return LAW_OK


@inlined_kernel
def _evaluate_law(settings, bounds, kinematics, q, v, F_hat, F, tau, has_tau, guide, out) -> int:
    """The virtual robot's law at one state, with the tool's ``kinematics = (R_WT, p_WT, J, J^#, Jdot v)``:
    writes ``out = (rate, filtered_next, F_n)``: qdot at the velocity level, qddot at the acceleration level;
    the force filter's next F_hat, or dF_hat/dt in continuous time; the virtual force in W. Returns a status
    code (module doc); on a fault the outputs are left unfinished (:func:`virtual_robot_step` then holds).

    Each command's task-space motion is formed in W and the commands of a blend are mixed there; one damped
    inverse of J serves all of them, since ``(R_t^T J)^# = J^# R_t`` (R_t is orthogonal, so R_t^T J has J's
    singular values and the same damping). The force filter smooths the whole external force of Eq. 27-28,
    virtual force included, so a change of S is continuous at the velocity level too.
    """
    _, filtered_next, F_n = out
    J, J_pinv = kinematics[2], kinematics[3]
    filtering = settings[SET_FILTER] > 0.5
    weight = guide[0]
    parts = 1 if weight >= 1.0 else 2
    plausible_force, plausible_torque = settings[SET_PLAUSIBLE_FORCE], settings[SET_PLAUSIBLE_TORQUE]
    used = guide[: 1 + parts * COMMAND_SIZE]
    cause = _input_fault(q, v, F_hat, F, tau, has_tau, used, filtering, plausible_force, plausible_torque)
    if cause != LAW_OK:
        return cause
    weights = np.array([1.0, 0.0]) if parts == 1 else np.array([weight, 1.0 - weight])
    blend = ((guide[1 : 1 + COMMAND_SIZE], guide[1 + COMMAND_SIZE :]), weights, parts)
    threshold, max_damping = settings[SET_THRESHOLD], settings[SET_MAX_DAMPING]
    qdot_n, has_secondary = _null_space_motion(blend, q, J, F, tau, has_tau, threshold, max_damping, F_n)
    F_total = F + F_n
    task_map = _task_map(settings, blend[0][0], J, J_pinv)
    if filtering:
        first, R_t0 = blend[0][0], task_map[4]
        mass, damping = first[MASS : MASS + 6], first[DAMPING : DAMPING + 6]
        if settings[SET_CONTINUOUS] > 0.5:
            copy_into(filtered_next, 0, force_filter_rate(F_total, F_hat, R_t0, mass, damping))
        else:
            copy_into(
                filtered_next, 0, force_filter_step(F_total, F_hat, R_t0, mass, damping, settings[SET_STEP])
            )
        F_total = F_hat.copy()
    if settings[SET_ACCELERATION] > 0.5:
        return _acceleration_rate(
            settings, bounds, kinematics, blend, q, v, F_total, qdot_n, task_map, out[0]
        )
    return _velocity_rate(
        settings, bounds, kinematics, blend, q, v, F_total, qdot_n, has_secondary, task_map, out
    )


@kernel
def bound_acceleration(q, v, qdot, bounds, time_step, joint_limit_gain) -> None:
    """The velocity level's commanded change from the last commanded joint velocity v, scaled as a whole so
    that no joint accelerates faster than its bound (:data:`JOINT_BOUNDS`) [rad/s^2] (the direction of the
    change is kept), then kept within the position-limit damper's bounds at q."""
    n = len(q)
    max_acceleration = bounds[BOUND_ACCELERATION]
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(qdot[i] - v[i]) / (max_acceleration[i] * time_step))
    if scale == 1.0:
        return
    lo, hi = np.empty(n), np.empty(n)
    velocity_bounds_into(
        q, bounds[BOUND_LOWER], bounds[BOUND_UPPER], bounds[BOUND_SPEED], joint_limit_gain, lo, hi
    )
    for i in range(n):
        qdot[i] = min(max(v[i] + (qdot[i] - v[i]) / scale, lo[i]), hi[i])


@kernel
def _wrench_in_world(settings, measured_wrench, R_WT, R_TS, p_ST):
    """F_T_W from the sensor's F_S_S when the settings say the wrench input is in the sensor frame."""
    if settings[SET_SENSOR_FRAME] > 0.5:
        return sensor_wrench_in_world(measured_wrench, R_WT, R_TS, p_ST)
    return measured_wrench.copy()


@kernel
def virtual_robot_step(
    settings,
    segments,
    axes,
    bounds,
    R_TS,
    p_ST,
    motion,
    F_hat,
    measured_wrench,
    tau,
    has_tau,
    guide,
    forced_fault,
    rate,
    filtered_next,
    F_n,
    motion_next,
) -> int:
    """One step of the virtual robot, its one kernel, at ``motion = [q; v]`` (v: the last commanded joint
    velocity, the acceleration level's v; zeros at the continuous velocity level) and F_hat: the tool
    kinematics at q (:func:`tool_kinematics`), the hand wrench F_T_W, the law (:func:`_evaluate_law`) into
    ``rate``, ``filtered_next`` and ``F_n``, held on a fault (``forced_fault``, one the caller found such as
    a stale reading, or one the law finds: :func:`_hold`); in discrete time also the integration into
    ``motion_next = [q; v]`` (velocity level: ``q += h qdot``, v = qdot; acceleration level: semi-implicit
    Euler, ``v += h qddot``, ``q += h v``). Returns the law's status (module doc)."""
    n = axes.shape[0]
    q, v = motion[:n], motion[n:]
    R_WT, p_WT = np.empty((3, 3)), np.empty(3)
    J, J_pinv, bias = np.empty((6, n)), np.empty((n, 6)), np.zeros(6)
    acceleration = settings[SET_ACCELERATION] > 0.5
    threshold, max_damping = settings[SET_THRESHOLD], settings[SET_MAX_DAMPING]
    tool_kinematics(segments, axes, q, v, acceleration, threshold, max_damping, R_WT, p_WT, J, J_pinv, bias)
    F = _wrench_in_world(settings, measured_wrench, R_WT, R_TS, p_ST)
    out = (rate, filtered_next, F_n)
    status = forced_fault
    if status == LAW_OK:
        status = _evaluate_law(
            settings, bounds, (R_WT, p_WT, J, J_pinv, bias), q, v, F_hat, F, tau, has_tau, guide, out
        )
    if status != LAW_OK:
        _hold(settings, bounds, q, v, F_hat, out)
    if settings[SET_CONTINUOUS] > 0.5:
        return status
    h = settings[SET_STEP]
    for i in range(n):
        if acceleration:
            motion_next[n + i] = v[i] + h * rate[i]
            motion_next[i] = q[i] + h * motion_next[n + i]
        else:
            motion_next[i] = q[i] + h * rate[i]
            motion_next[n + i] = rate[i]
    if status != LAW_OK:  # a poisoned velocity restarts from rest where the position is still valid
        for i in range(n):
            if not np.isfinite(motion_next[n + i]):
                motion_next[n + i] = 0.0
            if not np.isfinite(motion_next[i]):
                motion_next[i] = q[i]
    return status


@kernel
def virtual_tool_state(settings, segments, axes, R_TS, p_ST, q, qdot, measured_wrench, out) -> None:
    """The virtual robot's ``virtual_tool`` output into ``out`` (:data:`VIRTUAL_TOOL`, then J^#), with
    ``V_WT = J qdot`` and F_T_W from the measured wrench as :func:`virtual_robot_step` reads it."""
    n = axes.shape[0]
    R_WT, p_WT = np.empty((3, 3)), np.empty(3)
    J, J_pinv = np.empty((6, n)), np.empty((n, 6))
    threshold, max_damping = settings[SET_THRESHOLD], settings[SET_MAX_DAMPING]
    tool_kinematics(
        segments, axes, q, qdot, False, threshold, max_damping, R_WT, p_WT, J, J_pinv, np.zeros(6)
    )
    copy_into(out, MOTION_P_AT, p_WT)
    copy_into(out, MOTION_R_AT, R_WT.ravel())
    copy_into(out, MOTION_V_AT, mat_vec(J, qdot, False))
    copy_into(out, TOOL_F_AT, _wrench_in_world(settings, measured_wrench, R_WT, R_TS, p_ST))
    copy_into(out, TOOL_J_PINV_AT, J_pinv.ravel())
