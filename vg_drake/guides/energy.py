"""The energy through a power port from sampled effort and flow (Hannaford & Ryu 2002's observer).

``E[k] = h sum_{j < k} F[j] . V[j]`` [J]: F the effort (the hand's wrench on the tool ``[tau; f]``) and V the
flow (the tool's spatial velocity ``[w; v]``) at the port, sampled every h. :class:`PassivityObserver`
computes it online; :func:`port_energy` from recorded samples (the Buzz-Wire run logs the wrench the plant
applied and the velocity it applied it at, in C++, and sums afterwards). :func:`damping_power` is the power
a damping dissipates at a velocity (the zone switches' energy tank is refilled by it).
"""

import numpy as np

from vg_drake.jit import kernel


@kernel
def damping_power(V, rotational, translational) -> float:
    """``D_rot |w|^2 + D |v|^2`` [W]: the power that damping gains D_rot [N m s/rad] and D [N s/m] dissipate
    at the spatial velocity ``V = [w; v]`` [rad/s; m/s]."""
    return rotational * (V[0] * V[0] + V[1] * V[1] + V[2] * V[2]) + translational * (
        V[3] * V[3] + V[4] * V[4] + V[5] * V[5]
    )


def port_energy(wrench: np.ndarray, velocity: np.ndarray, time_step: float) -> np.ndarray:
    """E[0..k] for k samples (rows) of the wrench and the velocity: ``k + 1`` values, starting at 0."""
    wrench, velocity = np.asarray(wrench, dtype=float), np.asarray(velocity, dtype=float)
    if wrench.shape != velocity.shape or wrench.ndim != 2:
        raise ValueError(
            f"wrench and velocity must be equal k x n arrays, got {wrench.shape} and {velocity.shape}"
        )
    if not (np.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step must be positive, got {time_step!r}")
    return np.concatenate([[0.0], np.cumsum(time_step * np.einsum("ij,ij->i", wrench, velocity))])
