"""The coupled human-robot loop along one task axis, continuous and sampled: its stability, and the check
that refuses a guide whose loop is unstable at the control period (:func:`check_coupled_stability`).

The loop (Fig. 1 along one translational axis, deviations from rest)::

    human hand, attached to the tool:   F = -(m_h x'' + B_h x' + K_h x)
    virtual robot (velocity level):     D x_v' = F_hat - K x_v,   (M/D) F_hat' = F - F_hat   (Eq. 13, 18)
                 (acceleration level):  M v_v' = F - D v_v - K x_v,   x_v' = v_v           (Eq. 11)
    stiff position-controlled arm:      x'' = w_r^2 (x_v - x) + 2 zeta_r w_r (v_v - x')        (Eq. 6-7)

x is the tool's position, F the force the sensor measures, m_h, B_h, K_h the hand's mass, damping and
stiffness, w_r = 2 pi f_r the position loop's bandwidth. Without the force filter (velocity level) the
sensor force and the command form an algebraic loop through m_h x'', solved exactly.

Sampled at h (:class:`CoupledAxis` with ``time_step > 0``), as the implementation runs: at each tick k the
virtual robot reads F[k] and steps once (v_v[k+1] from the state at k, x_v[k+1] = x_v[k] + h v_v[k+1], the
filter's exact zero-order-hold step), and the arm tracks the command of tick k, held over the period
(the arm and the hand are integrated exactly between ticks). The tick's force is the sensor's at the
tick, with the held command in x''.

:func:`stability_margin` is max Re(eig) of the closed loop (continuous) or max |eig| - 1 (sampled): < 0
is stable; :func:`vg_drake.analysis.coupled.stability_map` evaluates it on a grid of hand stiffness and
damping.

Ranges of the hand from the pHRI literature: stiffness 100-5000 N/m (about 300 N/m relaxed, a few
thousand co-contracted: Mussa-Ivaldi et al. 1985, Perreault et al. 2004), damping 2-100 N s/m (Tsuji et
al. 1995: 5-30 N s/m in a posture task), mass 1-3 kg (Tsuji et al. 1995).
"""

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from vg_drake import paper
from vg_drake.guides.stability import worst_cases

HAND_STIFFNESS_RANGE = (100.0, 5000.0)  # N/m
HAND_DAMPING_RANGE = (2.0, 100.0)  # N s/m
HAND_MASS = 1.5  # kg


@dataclass(frozen=True)
class HandImpedance:
    """m_h [kg], B_h [N s/m], K_h [N/m]."""

    mass: float = HAND_MASS
    damping: float = 15.0
    stiffness: float = 300.0


@dataclass(frozen=True)
class CoupledAxis:
    """The robot side of one axis: admittance M [kg], D [N s/m], K [N/m], its level and force filter, the
    arm's position loop (bandwidth [Hz], damping ratio), the control period [s] (0: continuous) and, sampled,
    how many more ticks the command takes to reach the arm (``command_delay_ticks``: 0 in-process; 1 over
    LCM, where the cell takes the command of tick k at its next status)."""

    mass: float = paper.DAMPING_N_S_PER_M / paper.FILTER_CUTOFF_PER_S
    damping: float = paper.DAMPING_N_S_PER_M
    stiffness: float = 0.0
    level: str = "velocity"
    force_filter: bool = True
    position_bandwidth_hz: float = 40.0
    position_damping_ratio: float = 1.0
    time_step: float = 0.001
    command_delay_ticks: int = 0

    def validate(self) -> None:
        for name in ("mass", "damping", "position_bandwidth_hz", "position_damping_ratio"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value!r}")
        if not (np.isfinite(self.stiffness) and self.stiffness >= 0):
            raise ValueError(f"stiffness must be >= 0, got {self.stiffness!r}")
        if self.level not in ("velocity", "acceleration"):
            raise ValueError(f"level must be 'velocity' or 'acceleration', got {self.level!r}")
        if not (np.isfinite(self.time_step) and self.time_step >= 0):
            raise ValueError(f"time_step must be >= 0, got {self.time_step!r}")
        if not (isinstance(self.command_delay_ticks, int) and self.command_delay_ticks >= 0):
            raise ValueError(f"command_delay_ticks must be an integer >= 0, got {self.command_delay_ticks!r}")


def _arm(axis: CoupledAxis) -> tuple[float, float]:
    w = 2 * np.pi * axis.position_bandwidth_hz
    return w * w, 2 * axis.position_damping_ratio * w


def _robot_state_names(axis: CoupledAxis) -> list[str]:
    if axis.level == "acceleration":
        return ["x_v", "v_v"]
    return ["x_v", "F_hat"] if axis.force_filter else ["x_v"]


def continuous_loop(axis: CoupledAxis, hand: HandImpedance) -> np.ndarray:
    """The closed loop's A (continuous), state [robot state (see the module doc); x; x']."""
    axis.validate()
    kp, kd = _arm(axis)
    M, D, K = axis.mass, axis.damping, axis.stiffness
    m_h, B_h, K_h = hand.mass, hand.damping, hand.stiffness
    r = len(_robot_state_names(axis))
    n = r + 2
    ix, iv = r, r + 1
    # The command velocity v_v = c_v . z + c_F F, and the force F = f . z + f_F v_v (through x'').
    c_v, c_F = np.zeros(n), 0.0
    if axis.level == "acceleration":
        c_v[1] = 1.0
    elif axis.force_filter:
        c_v[0], c_v[1] = -K / D, 1.0 / D
    else:
        c_v[0], c_F = -K / D, 1.0 / D
    # x'' = kp (x_v - x) + kd (v_v - x'):  x'' = a . z + kd v_v
    a = np.zeros(n)
    a[0], a[ix], a[iv] = kp, -kp, -kd
    # F = -K_h x - B_h x' - m_h x''
    f = np.zeros(n)
    f[ix], f[iv] = -K_h, -B_h
    f = f - m_h * a
    f_v = -m_h * kd
    # Solve F = f.z + f_v (c_v.z + c_F F)
    F_row = (f + f_v * c_v) / (1.0 - f_v * c_F)
    v_row = c_v + c_F * F_row
    A = np.zeros((n, n))
    A[0] = v_row  # x_v' = v_v
    if axis.level == "acceleration":
        A[1] = (F_row - D * np.eye(n)[1] - K * np.eye(n)[0]) / M
    elif axis.force_filter:
        A[1] = (F_row - np.eye(n)[1]) * (D / M)
    A[ix, iv] = 1.0
    A[iv] = a + kd * v_row
    return A


def sampled_loop(axis: CoupledAxis, hand: HandImpedance) -> np.ndarray:
    """The closed loop's one-tick map Phi (sampled, ``axis.time_step > 0``), state [x_v; v_v; F_hat (with
    the filter at the velocity level); x; x'; then (x_v, v_v) of ticks k-1, ..., k-1-d] at the tick k, with
    d = ``command_delay_ticks``."""
    axis.validate()
    h = axis.time_step
    if h <= 0:
        raise ValueError(f"sampled_loop needs time_step > 0, got {h!r}")
    kp, kd = _arm(axis)
    M, D, K = axis.mass, axis.damping, axis.stiffness
    m_h, B_h, K_h = hand.mass, hand.damping, hand.stiffness
    delay = axis.command_delay_ticks
    # Arm + hand between ticks: z = [x, x'], z' = A_z z + B_z [x_v_held, v_v_held], exactly (the hand's
    # mass does not change the arm's motion: the position loop imposes it; it changes what the sensor reads).
    A_z = np.array([[0.0, 1.0], [-kp, -kd]])
    B_z = np.array([[0.0, 0.0], [kp, kd]])
    block = scipy.linalg.expm(np.block([[A_z, B_z], [np.zeros((2, 4))]]) * h)
    Phi_z, Gamma_z = block[:2, :2], block[:2, 2:]
    # The command of tick k-d, (x_v, v_v), is held over [k, k+1]; the one held over [k-1, k], of tick
    # k-1-d, is what the sensor's force at tick k was measured under (the station's F/T reading is the
    # plant's last step's, as in the simulation). Commands of past ticks are kept in a shift register.
    names = ["x_v", "v_v"] + (["F_hat"] if axis.level == "velocity" and axis.force_filter else [])
    ix = len(names)
    register = [ix + 2 + 2 * j for j in range(delay + 1)]  # (x_v, v_v) of tick k-1-j
    n = ix + 2 + 2 * (delay + 1)
    ip = register[delay]
    # Sensor force at the tick: F = -K_h x - B_h x' - m_h (kp (x_v_held - x) + kd (v_v_held - x')).
    F = np.zeros(n)
    F[ip], F[ip + 1] = -m_h * kp, -m_h * kd
    F[ix], F[ix + 1] = -K_h + m_h * kp, -B_h + m_h * kd
    Phi = np.zeros((n, n))
    # The virtual robot's step.
    if axis.level == "acceleration":
        v_next = np.eye(n)[1] + h * (F - D * np.eye(n)[1] - K * np.eye(n)[0]) / M
    elif axis.force_filter:
        v_next = (np.eye(n)[2] - K * np.eye(n)[0]) / D
        blend = -np.expm1(-h * D / M)
        Phi[2] = np.eye(n)[2] + blend * (F - np.eye(n)[2])
    else:
        v_next = (F - K * np.eye(n)[0]) / D
    Phi[1] = v_next
    Phi[0] = np.eye(n)[0] + h * v_next
    # The arm and the hand over the tick, driven by the held command.
    applied = 0 if delay == 0 else register[delay - 1]
    Phi[ix : ix + 2, ix : ix + 2] = Phi_z
    Phi[ix : ix + 2, applied] += Gamma_z[:, 0]
    Phi[ix : ix + 2, applied + 1] += Gamma_z[:, 1]
    Phi[register[0], 0] = Phi[register[0] + 1, 1] = 1.0
    for j in range(1, delay + 1):
        Phi[register[j], register[j - 1]] = Phi[register[j] + 1, register[j - 1] + 1] = 1.0
    return Phi


def stability_margin(axis: CoupledAxis, hand: HandImpedance) -> float:
    """max Re(eig A) (continuous) or max |eig Phi| - 1 (sampled); < 0 is stable."""
    if axis.time_step > 0:
        return float(np.max(np.abs(np.linalg.eigvals(sampled_loop(axis, hand)))) - 1.0)
    return float(np.max(np.linalg.eigvals(continuous_loop(axis, hand)).real))


class UnstableLoopError(ValueError):
    """A guide whose coupled loop with the hand and the arm (:func:`sampled_loop`) is unstable at the control
    period; names the guide's gains, the hand, the period and the smallest stable damping."""


def smallest_stable_damping(axis: CoupledAxis, hand: HandImpedance, largest: float = 1000.0) -> float:
    """The smallest damping D >= the axis' own (its force filter's cutoff D/M kept) at which the loop is
    stable, to 1 %; inf if none up to ``largest`` [N s/m]."""
    cutoff = axis.damping / axis.mass

    def stable(damping: float) -> bool:
        return stability_margin(replace(axis, damping=damping, mass=damping / cutoff), hand) < 0

    if stable(axis.damping):
        return axis.damping
    low, high = axis.damping, axis.damping
    while not stable(high):
        low, high = high, 2.0 * high
        if high > largest:
            return math.inf
    while high - low > 0.01 * low:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if stable(middle) else (middle, high)
    return high


def check_coupled_stability(guides: dict, axis: CoupledAxis, hand: HandImpedance) -> None:
    """Raises :class:`UnstableLoopError` if the coupled loop is unstable for any guide of ``guides`` (name ->
    GuideCommand), on its translational worst case (:func:`vg_drake.guides.stability.worst_cases`: the
    largest stiffness, the smallest damping and mass) with ``axis``'s level, filter, arm and period and the
    hand ``hand``; continuous time is not checked."""
    if axis.time_step <= 0:
        return
    for name, command in guides.items():
        case = worst_cases(command)[0]
        guide_axis = replace(axis, mass=case.mass, damping=case.damping, stiffness=case.stiffness)
        margin = stability_margin(guide_axis, hand)
        if margin < 0:
            continue
        smallest = smallest_stable_damping(guide_axis, hand)
        raise UnstableLoopError(
            f"guide {name!r} (K = {case.stiffness:g} N/m, D = {case.damping:g} N s/m, M = {case.mass:g} kg) "
            f"with the hand (K_h = {hand.stiffness:g} N/m, B_h = {hand.damping:g} N s/m, "
            f"mass {hand.mass:g} kg) "
            f"and the arm ({axis.position_bandwidth_hz:g} Hz) is unstable sampled at {axis.time_step!r} s"
            + (f" with {axis.command_delay_ticks} tick(s) of link delay" if axis.command_delay_ticks else "")
            + f" (largest |eig| 1{margin:+.4g}); "
            + (
                f"the smallest stable damping is {smallest:.3g} N s/m (its filter's cutoff kept)."
                if math.isfinite(smallest)
                else "no damping up to 1000 N s/m makes it stable."
            )
            + " Raise the damping or lower the filter cutoff "
            "(models/buzzwire/cell.yaml is stable at 5 ms), run at a shorter period, or set "
            "allow_unstable_gains to run it anyway"
        )
