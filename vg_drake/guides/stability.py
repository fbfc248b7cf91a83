"""Whether a guide's admittance, sampled at the control period, is stable: the check the virtual robot makes
before it runs a guide.

Per task axis, with the guide's mass M, damping D and stiffness K and the period h (paper Eq. 13, 17):

- velocity level, ``x_{k+1} = x_k + h v_k`` with ``D v_k = -K x_k``: ``x_{k+1} = (1 - hK/D) x_k``, stable
  for ``K < 2 D / h`` (the force filter acts on the hand's force only, not on the spring, so it does not
  change this);
- acceleration level, semi-implicit Euler ``v_{k+1} = v_k + h (-D v_k - K x_k) / M``,
  ``x_{k+1} = x_k + h v_{k+1}``: stable when the spectral radius of
  ``[[1 - h^2 K/M, h (1 - hD/M)], [-hK/M, 1 - hD/M]]`` is below 1.

A guide's effective stiffness on an axis is at most its spring's plus, for every dead-zone region, the larger
of that region's K+ and K- (regions may overlap and turn); its damping at least the smaller of ``damping``
and ``damping_negative`` (Eq. 50). The check takes these worst cases per group (translational, rotational),
so it may refuse a guide whose regions never overlap, never the other way round. Continuous time
(``time_step = 0``) is stable for every positive gain.
"""

from dataclasses import dataclass

import numpy as np

from vg_drake.guides.command import GuideCommand

GROUPS = ("translational", "rotational")
# A spectral radius above 1 by more than this is unstable (1 itself: free motion, an integrator).
_MARGIN = 1e-12
UNITS = {"translational": ("N/m", "N s/m"), "rotational": ("N m/rad", "N m s/rad")}


def spectral_radius(level: str, mass: float, damping: float, stiffness: float, time_step: float) -> float:
    """The spectral radius of one axis' sampled admittance (module doc)."""
    h = time_step
    if level == "velocity":
        return abs(1.0 - h * stiffness / damping)
    a = 1.0 - h * damping / mass
    step = np.array([[1.0 - h * h * stiffness / mass, h * a], [-h * stiffness / mass, a]])
    return float(np.max(np.abs(np.linalg.eigvals(step))))


def largest_stable_stiffness(level: str, mass: float, damping: float, time_step: float) -> float:
    """The supremum of the stiffnesses [N/m or N m/rad] that keep the sampled axis stable (0 if none does)."""
    if level == "velocity":
        return 2.0 * damping / time_step
    if not is_stable(level, mass, damping, 0.0, time_step):
        return 0.0
    low, high = 0.0, 1.0
    while is_stable(level, mass, damping, high, time_step):
        low, high = high, 2.0 * high
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if is_stable(level, mass, damping, middle, time_step) else (low, middle)
    return low


def is_stable(level: str, mass: float, damping: float, stiffness: float, time_step: float) -> bool:
    """Whether the sampled axis' spectral radius is at most 1 (free motion counts as stable)."""
    return spectral_radius(level, mass, damping, stiffness, time_step) <= 1.0 + _MARGIN


@dataclass(frozen=True)
class AxisWorstCase:
    """A command's worst case on one group of axes: largest stiffness, smallest damping, smallest mass."""

    group: str
    stiffness: float
    damping: float
    mass: float


def worst_cases(command: GuideCommand) -> list[AxisWorstCase]:
    """Per group, the largest effective stiffness and the smallest damping and mass of ``command``."""
    cases = []
    for group in GROUPS:
        stiffness = float(getattr(command.stiffness, group).max())
        for region in command.regions:
            upper, lower = getattr(region.stiffness_upper, group), getattr(region.stiffness_lower, group)
            stiffness += float(max(upper.max(), lower.max()))
        dampings = [getattr(command.damping, group).min()]
        if command.damping_negative is not None:
            dampings.append(getattr(command.damping_negative, group).min())
        cases.append(
            AxisWorstCase(group, stiffness, float(min(dampings)), float(getattr(command.mass, group).min()))
        )
    return cases


class UnstableGuideError(ValueError):
    """A guide whose sampled admittance is unstable at the control period; carries the group, the gain, the
    largest stable value and the period."""

    def __init__(
        self, group: str, stiffness: float, largest: float, time_step: float, level: str, damping: float
    ):
        self.group, self.stiffness, self.largest, self.time_step = group, stiffness, largest, time_step
        k_unit, d_unit = UNITS[group]
        rule = f"2 D / h with D = {damping:g} {d_unit}" if level == "velocity" else "the spectral radius 1"
        super().__init__(
            f"guide stiffness {stiffness:g} {k_unit} on the {group} axes (spring plus dead-zone regions) is "
            f"unstable at the {level} level sampled at time_step={time_step!r} s: the largest stable value "
            f"is {largest:g} {k_unit} ({rule}); lower the stiffness, raise the damping, or set "
            "allow_unstable_gains=True to run it anyway"
        )


def check_sampled_stability(command: GuideCommand, level: str, time_step: float) -> None:
    """Raises :class:`UnstableGuideError` if ``command`` (and the command it blends from) is unstable at
    ``level`` sampled at ``time_step`` (module doc); continuous time passes."""
    if time_step <= 0:
        return
    for part in (command, command.blend_from) if command.blend_from is not None else (command,):
        for case in worst_cases(part):
            if case.damping <= 0:  # (the virtual robot refuses zero damping at the velocity level itself)
                continue
            if not is_stable(level, case.mass, case.damping, case.stiffness, time_step):
                largest = largest_stable_stiffness(level, case.mass, case.damping, time_step)
                raise UnstableGuideError(case.group, case.stiffness, largest, time_step, level, case.damping)
