"""The link's figures (:mod:`vg_drake.diagrams.lcm_cell`): summary statistics of timings and the peaks of
the commanded joint motion."""

import numpy as np


def link_stats(values: np.ndarray) -> dict:
    """Mean, standard deviation, median, 99th percentile and largest of ``values`` (empty: {})."""
    if values.size == 0:
        return {}
    return {
        "mean": float(values.mean()),
        "std": float(values.std()),
        "median": float(np.median(values)),
        "p99": float(np.percentile(values, 99)),
        "max": float(values.max()),
    }


def command_peaks(command_t: np.ndarray, command_q: np.ndarray) -> dict:
    """The largest joint speed [rad/s] and acceleration [rad/s^2] the position commands imply (their first
    and second differences over the command times)."""
    if len(command_t) < 3:
        return {}
    dt = np.diff(command_t)
    speed = np.diff(command_q, axis=0) / dt[:, None]
    acceleration = np.diff(speed, axis=0) / dt[1:, None]
    return {
        "max_joint_speed_rad_s": float(np.abs(speed).max()),
        "max_joint_acceleration_rad_s2": float(np.abs(acceleration).max()),
    }


def wall_clock_speed(walls: np.ndarray, command_q: np.ndarray, window_s: float = 0.05) -> float:
    """The largest joint speed [rad/s] of the position commands in wall-clock time (``walls`` [s], when each
    was published): the joint motion between commands at least ``window_s`` apart, over their wall-clock
    interval (a window, so that a late command and the prompt one after it are not read as a burst)."""
    walls = np.asarray(walls, dtype=float)
    if len(walls) < 2 or walls[-1] - walls[0] < window_s:
        return 0.0
    later = np.searchsorted(walls, walls + window_s)
    first = np.flatnonzero(later < len(walls))
    motion = np.abs(command_q[later[first]] - command_q[first]).max(axis=1)
    return float((motion / (walls[later[first]] - walls[first])).max())
