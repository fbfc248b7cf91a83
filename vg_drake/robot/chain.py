"""The arm as a serial chain of revolute joints, read from its MultibodyPlant once, and the compiled
kernels of the tool frame's pose, Jacobian and bias acceleration that the 1 kHz laws use.

The chain is ``X_WT(q) = X_0 Rot(a_1, q_1) X_1 Rot(a_2, q_2) ... Rot(a_n, q_n) X_n``: X_i the fixed
transforms between joint frames (the plant's joint frames and welds, folded), a_i the joint axes in their
joint frames, X_n ending at the tool frame T. Layout of :class:`SerialChain`'s arrays (what the kernels
take): ``segments`` (n+1) x 12, each row a fixed transform as ``[R row-major (9); p (3)]``; ``axes`` n x 3
unit vectors.

Spatial quantities are in Drake order ``[rotational; translational]``, expressed in W, for the origin of T:
the Jacobian J (6 x n) with columns ``[a_i; a_i x (p_WT - o_i)]`` (a_i, o_i the axis and origin of joint i
in W) maps qdot [rad/s] to V_WT, and the bias ``Jdot qdot`` is what the tool's spatial acceleration is with
qddot = 0: ``sum_i (w_i x a_i) qdot_i`` and ``sum_i ((w_i x a_i) qdot_i) x r_i + (a_i qdot_i) x (v_T - v_i)``
with w_i the angular velocity of joint i's parent link, r_i = p_WT - o_i, v_T and v_i the velocities of
the tool origin and of o_i. They equal Drake's ``CalcJacobianSpatialVelocity`` and
``CalcBiasSpatialAcceleration`` (kV, tool origin, in W) to rounding (tested).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, RevoluteJoint

from vg_drake.jit import inlined_kernel, kernel
from vg_drake.layout import Layout

# A frame's packed motion (the station's ``tool_motion``; the head of the virtual robot's ``virtual_tool``).
TOOL_MOTION = Layout(
    "tool motion",
    [
        ("p_WT", 3, "the frame's position [m]"),
        ("R_WT", 9, "its rotation, row-major"),
        ("V_WT", 6, "its spatial velocity [rad/s; m/s]"),
    ],
)
MOTION_P_AT, MOTION_R_AT, MOTION_V_AT = (TOOL_MOTION.offset(field) for field in TOOL_MOTION.offsets)


@dataclass(frozen=True)
class SerialChain:
    """A serial revolute chain from the world to a frame (layout in the module doc)."""

    segments: np.ndarray
    axes: np.ndarray

    @property
    def num_joints(self) -> int:
        return len(self.axes)

    @staticmethod
    def from_plant(plant: MultibodyPlant, frame: Frame, p_FQ: np.ndarray | None = None) -> "SerialChain":
        """The chain from the world to ``frame`` (or to the point Q fixed in it at ``p_FQ`` [m], with the
        frame's orientation) of a finalized plant whose path to it holds revolute joints and welds only, with
        joint i at position and velocity index i (what both arm models are)."""
        joints_by_child = {
            plant.get_joint(j).child_body().index(): plant.get_joint(j) for j in plant.GetJointIndices()
        }
        path = []
        body = frame.body()
        while body.index() != plant.world_body().index():
            joint = joints_by_child[body.index()]
            path.append(joint)
            body = joint.parent_body()
        path.reverse()
        context = plant.CreateDefaultContext()
        segments, axes = [], []
        pending = RigidTransform()  # from the last joint's moving frame to the next joint's frame
        for joint in path:
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            if isinstance(joint, RevoluteJoint):
                if joint.position_start() != len(axes) or joint.velocity_start() != len(axes):
                    raise ValueError(f"joint {joint.name()!r} is not at index {len(axes)} of the plant")
                segments.append(pending @ X_PF)
                axes.append(np.asarray(joint.revolute_axis(), dtype=float))
                pending = X_CM.inverse()
            elif joint.num_positions() == 0:
                X_FM = joint.frame_on_child().CalcPose(context, joint.frame_on_parent())
                pending = pending @ X_PF @ X_FM @ X_CM.inverse()
            else:
                raise ValueError(f"joint {joint.name()!r} of type {joint.type_name()!r} is not revolute")
        X_FQ = RigidTransform(np.zeros(3) if p_FQ is None else np.asarray(p_FQ, dtype=float))
        segments.append(pending @ frame.GetFixedPoseInBodyFrame() @ X_FQ)
        if len(axes) != plant.num_positions():
            raise ValueError(
                f"the chain to {frame.name()!r} has {len(axes)} joints, the plant {plant.num_positions()}"
            )
        packed = np.array(
            [np.concatenate((X.rotation().matrix().ravel(), X.translation())) for X in segments]
        )
        return SerialChain(segments=packed, axes=np.array(axes))

    def kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R_WT, p_WT and J at q (:func:`chain_kinematics`; for analysis and tests: the systems keep their
        arrays and call the kernel)."""
        n = self.num_joints
        R, p, J = np.empty((3, 3)), np.empty(3), np.empty((6, n))
        chain_kinematics(
            self.segments, self.axes, np.asarray(q, dtype=float), R, p, J, np.empty((n, 3)), np.empty((n, 3))
        )
        return R, p, J


@kernel
def _compose(R_a, p_a, segment, R_out, p_out):
    """``X_out = X_a X_segment`` for a segment row ``[R (9); p (3)]``."""
    for i in range(3):
        p_out[i] = p_a[i]
        for k in range(3):
            p_out[i] += R_a[i, k] * segment[9 + k]
        for j in range(3):
            total = 0.0
            for k in range(3):
                total += R_a[i, k] * segment[3 * k + j]
            R_out[i, j] = total


@inlined_kernel
def _rotate_about(R, axis, angle):
    """``R Rot(axis, angle)`` in place (Rodrigues' formula for Rot)."""
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis[0], axis[1], axis[2]
    t = 1.0 - c
    rot = np.empty((3, 3))
    rot[0, 0], rot[0, 1], rot[0, 2] = c + x * x * t, x * y * t - z * s, x * z * t + y * s
    rot[1, 0], rot[1, 1], rot[1, 2] = y * x * t + z * s, c + y * y * t, y * z * t - x * s
    rot[2, 0], rot[2, 1], rot[2, 2] = z * x * t - y * s, z * y * t + x * s, c + z * z * t
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = R[i, 0] * rot[0, j] + R[i, 1] * rot[1, j] + R[i, 2] * rot[2, j]
    for i in range(3):  # (loops, not slices, throughout: vg_drake.jit.copy_into)
        for j in range(3):
            R[i, j] = out[i, j]


@kernel
def chain_kinematics(segments, axes, q, R_WT, p_WT, J, joint_axes_W, joint_origins_W):
    """Forward kinematics and the spatial Jacobian: writes R_WT (3x3), p_WT [m], J (6 x n, Drake order),
    and each joint's axis a_i and origin o_i in W (n x 3, for :func:`chain_bias_acceleration`)."""
    n = axes.shape[0]
    R = np.eye(3)
    p = np.zeros(3)
    R_next = np.empty((3, 3))
    p_next = np.empty(3)
    for i in range(n):
        _compose(R, p, segments[i], R_next, p_next)
        for k in range(3):
            p[k] = p_next[k]
            for j in range(3):
                R[k, j] = R_next[k, j]
        for k in range(3):
            joint_axes_W[i, k] = R[k, 0] * axes[i, 0] + R[k, 1] * axes[i, 1] + R[k, 2] * axes[i, 2]
            joint_origins_W[i, k] = p[k]
        _rotate_about(R, axes[i], q[i])
    _compose(R, p, segments[n], R_WT, p_WT)
    for i in range(n):
        a = joint_axes_W[i]
        r0 = p_WT[0] - joint_origins_W[i, 0]
        r1 = p_WT[1] - joint_origins_W[i, 1]
        r2 = p_WT[2] - joint_origins_W[i, 2]
        J[0, i], J[1, i], J[2, i] = a[0], a[1], a[2]
        J[3, i] = a[1] * r2 - a[2] * r1
        J[4, i] = a[2] * r0 - a[0] * r2
        J[5, i] = a[0] * r1 - a[1] * r0


@kernel
def frame_motion(segments, axes, x, R_WT, p_WT, V_WT) -> None:
    """From a plant state x = [q; v]: the frame's pose (R_WT, p_WT) and spatial velocity ``V_WT = J v``."""
    n = axes.shape[0]
    J = np.empty((6, n))
    chain_kinematics(segments, axes, x[:n], R_WT, p_WT, J, np.empty((n, 3)), np.empty((n, 3)))
    for k in range(6):
        total = 0.0
        for i in range(n):
            total += J[k, i] * x[n + i]
        V_WT[k] = total


@kernel
def frame_velocities(segments, axes, states):
    """``V_WT = J(q) v`` (as :func:`frame_motion`) of each row ``[q; v]`` of ``states`` (N x 2n, C order):
    an N x 6 array."""
    V = np.empty((states.shape[0], 6))
    R_WT, p_WT = np.empty((3, 3)), np.empty(3)
    for k in range(states.shape[0]):
        frame_motion(segments, axes, states[k], R_WT, p_WT, V[k])
    return V


@kernel
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@kernel
def chain_bias_acceleration(joint_axes_W, joint_origins_W, p_WT, v, bias):
    """``Jdot v`` of the tool origin (module doc) into ``bias`` (6, Drake order) [rad/s^2; m/s^2], from the
    joint axes and origins that :func:`chain_kinematics` wrote for the same q."""
    n = joint_axes_W.shape[0]
    w = np.zeros(3)  # angular velocity of the link before joint i
    v_T = np.zeros(3)  # velocity of the tool origin
    term = np.empty(3)
    r = np.empty(3)
    for i in range(n):
        for k in range(3):
            r[k] = p_WT[k] - joint_origins_W[i, k]
        _cross(joint_axes_W[i], r, term)
        for k in range(3):
            v_T[k] += term[k] * v[i]
    v_o = np.empty(3)
    adot = np.empty(3)
    rel = np.empty(3)
    for k in range(6):
        bias[k] = 0.0
    for i in range(n):
        # the velocity of o_i: that of a point on link i-1, from the joints before i
        for k in range(3):
            v_o[k] = 0.0
        for j in range(i):
            for k in range(3):
                r[k] = joint_origins_W[i, k] - joint_origins_W[j, k]
            _cross(joint_axes_W[j], r, term)
            for k in range(3):
                v_o[k] += term[k] * v[j]
        _cross(w, joint_axes_W[i], adot)
        for k in range(3):
            r[k] = p_WT[k] - joint_origins_W[i, k]
            rel[k] = v_T[k] - v_o[k]
            bias[k] += adot[k] * v[i]
        _cross(adot, r, term)
        for k in range(3):
            bias[3 + k] += term[k] * v[i]
        _cross(joint_axes_W[i], rel, term)
        for k in range(3):
            bias[3 + k] += term[k] * v[i]
        for k in range(3):
            w[k] += joint_axes_W[i, k] * v[i]
