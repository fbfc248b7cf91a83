"""A person's hand from a gamepad or a keyboard: the device's input as a force on the tool, in the task's
frame, as the paper's operator pushes the tool (Fig. 1's human force source, with a person in it).

- **Gamepad** (the browser's Gamepad API, through Meshcat): the left stick pushes along the task frame's x
  (right) and y (up), the right stick's vertical along z (up). Each axis beyond the dead zone
  ``stick_dead_zone`` pushes with ``force_N`` times its deflection (the deflection past the dead zone,
  rescaled to [0, 1]).
- **Keyboard** (Meshcat buttons with key bindings): D / A push along +x / -x, W / S along +y / -y, E / Q
  along +z / -z, each with ``force_N`` while the key is held. A browser reports a held key as one keydown
  and then, after its autorepeat delay (250-600 ms on the common systems), one keydown every 30-50 ms:
  :class:`KeyHold` counts a key held from its first keydown for ``first_hold_s`` and, once it repeats,
  until ``repeat_hold_s`` after its last one.

The force is limited to ``max_force_N`` (its norm; the direction kept) and reaches what the device asks with
the first-order lag ``force_time_constant_s`` (a hand's force does not step), so a key press gives a smooth
push that the admittance turns into motion (with D = 20 N s/m, 3 N moves the free ring at 0.15 m/s).
"""

import math
from dataclasses import dataclass

import numpy as np

from vg_drake.validation import require_positive_numbers

# Each key: its browser key code, the task-frame axis it pushes along and the sign.
KEYS = (
    ("KeyD", 0, 1.0),
    ("KeyA", 0, -1.0),
    ("KeyW", 1, 1.0),
    ("KeyS", 1, -1.0),
    ("KeyE", 2, 1.0),
    ("KeyQ", 2, -1.0),
)
AXIS_NAMES = ("x", "y", "z")


def key_button(code: str, axis: int, sign: float) -> str:
    """The Meshcat button of a key: "push +x (D)"."""
    return f"push {'+' if sign > 0 else '-'}{AXIS_NAMES[axis]} ({code.removeprefix('Key')})"


@dataclass
class TeleopConfig:
    """How a person's device becomes the hand's force (module doc).

    Attributes:
        force_N: the force of a held key or a fully deflected stick along one axis [N].
        max_force_N: the largest force the hand exerts (the norm over the axes) [N].
        force_time_constant_s: the first-order lag of the force towards the device's [s].
        stick_dead_zone: stick deflections below this (of 1) push nothing.
        first_hold_s: a key counts as held this long after its first keydown [s].
        repeat_hold_s: once a key autorepeats, it counts as held this long after its last keydown [s].
        poll_period_s: how often the device is read [s].
    """

    force_N: float = 3.0
    max_force_N: float = 5.0
    force_time_constant_s: float = 0.1
    stick_dead_zone: float = 0.12
    first_hold_s: float = 0.6
    repeat_hold_s: float = 0.15
    poll_period_s: float = 0.01

    def validate(self, owner: str = "teleop") -> None:
        require_positive_numbers(self, owner, *self.__dataclass_fields__)
        if not self.stick_dead_zone < 1.0:
            raise ValueError(f"{owner}.stick_dead_zone must be below 1, got {self.stick_dead_zone!r}")
        if self.repeat_hold_s > self.first_hold_s:
            raise ValueError(
                f"{owner}.repeat_hold_s must be at most first_hold_s, got {self.repeat_hold_s!r} > "
                f"{self.first_hold_s!r}"
            )


class KeyHold:
    """Whether a key is held, from its keydown count polled over time (module doc)."""

    def __init__(self, config: TeleopConfig):
        self._config = config
        self._clicks = 0
        self._last = -math.inf  # the time of the last keydown seen [s]
        self._repeating = False

    def update(self, clicks: int, t: float) -> bool:
        """The key's keydown count ``clicks`` at time ``t`` [s]: returns whether it is held."""
        if clicks > self._clicks:
            self._repeating = t - self._last < self._config.first_hold_s
            self._last, self._clicks = t, clicks
        elif clicks < self._clicks:  # the count was reset (the button made anew)
            self._clicks = clicks
        hold = self._config.repeat_hold_s if self._repeating else self._config.first_hold_s
        return t - self._last < hold


def stick_deflection(value: float, dead_zone: float) -> float:
    """A stick axis's deflection past the dead zone, rescaled to [-1, 1]."""
    magnitude = min(abs(value), 1.0)
    if magnitude <= dead_zone:
        return 0.0
    return math.copysign((magnitude - dead_zone) / (1.0 - dead_zone), value)


def gamepad_force(axes, config: TeleopConfig) -> np.ndarray:
    """The task-frame force [N] of a standard gamepad's axes (left stick x, y; right stick y; a browser's
    stick y is positive downwards)."""
    if len(axes) < 4:
        return np.zeros(3)
    deflection = [axes[0], -axes[1], -axes[3]]
    return config.force_N * np.array(
        [stick_deflection(value, config.stick_dead_zone) for value in deflection]
    )


def key_force(held: list[bool], config: TeleopConfig) -> np.ndarray:
    """The task-frame force [N] of the held keys (``held`` in the order of :data:`KEYS`)."""
    force = np.zeros(3)
    for (_, axis, sign), down in zip(KEYS, held, strict=True):
        if down:
            force[axis] += sign * config.force_N
    return force


def limit_force(force: np.ndarray, max_force_N: float) -> np.ndarray:
    """``force`` scaled down to the norm ``max_force_N`` if it is larger (the direction kept)."""
    norm = float(np.linalg.norm(force))
    return force if norm <= max_force_N else force * (max_force_N / norm)


def lagged(current: np.ndarray, target: np.ndarray, step_s: float, time_constant_s: float) -> np.ndarray:
    """The first-order lag's exact step from ``current`` towards ``target`` over ``step_s``."""
    decay = math.exp(-step_s / time_constant_s)
    return target + decay * (current - target)
