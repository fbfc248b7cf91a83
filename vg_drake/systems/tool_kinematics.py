"""Pose and spatial velocity of one frame of a plant, from the plant's state: ``X_WT = f(q)`` and
``V_WT = J(q) v`` of the serial chain to the frame (:mod:`vg_drake.robot.chain`, equal to the plant's own
kinematics to rounding), computed by one compiled kernel per new state (the station's
:class:`vg_drake.systems.tool_interface.ToolInterface` reports it).

``tool_motion`` is the packed vector ``[p_WT (3) | R_WT row-major (9) | V_WT (6)]`` (slices
``MOTION_P``, ``MOTION_R``, ``MOTION_V``: the layout of the first 18 numbers of the virtual robot's
``virtual_tool``), what the 1 kHz path reads: one kernel call per plant state and no Python object made.
"""

from vg_drake.jit import kernel
from vg_drake.robot.chain import MOTION_P_AT, MOTION_R_AT, MOTION_V_AT, TOOL_MOTION, frame_motion

MOTION_P, MOTION_R, MOTION_V = (TOOL_MOTION.slice(field) for field in TOOL_MOTION.offsets)
TOOL_MOTION_SIZE = TOOL_MOTION.size


@kernel
def packed_frame_motion(segments, axes, x, out) -> None:
    """:func:`frame_motion` of the plant state x into ``out``, packed as ``tool_motion`` (module doc)."""
    R, p, V = (
        out[MOTION_R_AT : MOTION_R_AT + 9],
        out[MOTION_P_AT : MOTION_P_AT + 3],
        out[MOTION_V_AT : MOTION_V_AT + 6],
    )
    frame_motion(segments, axes, x, R.reshape((3, 3)), p, V)
