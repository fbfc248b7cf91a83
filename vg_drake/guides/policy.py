"""The guide selector's protocol: what a task's guide policy gives
:class:`vg_drake.systems.guide_selector.GuideSelector`.

A policy splits a task into zones (or phases), numbered 0, 1, ...: it says which zone follows the current
one at each tick (:meth:`GuidePolicy.next_zone`, with the tool's position, its projection s on the
policy's path, and the path proxy's state and the hand wrench where the zone reads them), and the
:class:`~vg_drake.guides.command.GuideCommand` of each zone (:meth:`GuidePolicy.command`, readable;
:meth:`GuidePolicy.command_into`, packed, what the 1 kHz selector runs). The selector does the rest for
every policy: it tracks s, blends the old zone's command into the new one over ``blend_time_s`` and
draws the blend on an energy tank of ``switch_energy_max_J``.

:class:`ZonePolicy` is a base class that derives the packed command from the readable one
(:func:`~vg_drake.guides.packing.pack_command`), so a task writes only :meth:`~GuidePolicy.next_zone` and
:meth:`~GuidePolicy.command`; a task that needs its 1 kHz tick faster overrides
:meth:`~GuidePolicy.command_into` (Buzz-Wire writes its zone templates' moving fields in place).
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vg_drake.guides.command import GuideCommand
from vg_drake.guides.packing import pack_command

# The path proxy's state as the selector hands it to a policy: (R_WP, p_WP, V_WP, A_WP, s).
PackedProxy = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]


@dataclass(frozen=True)
class ProxyState:
    """The path proxy's outputs a guide that tracks it needs: its pose, spatial velocity and acceleration
    ``[w; v]`` in W, and its path position s [m]."""

    X_WP: RigidTransform
    V_WP: np.ndarray
    A_WP: np.ndarray
    s: float

    def packed(self) -> PackedProxy:
        """This state as the selector hands it to a policy's ``command_into``."""
        return (self.X_WP.rotation().matrix(), self.X_WP.translation(), self.V_WP, self.A_WP, self.s)

    @staticmethod
    def from_packed(proxy: PackedProxy) -> "ProxyState":
        R_WP, p_WP, V_WP, A_WP, s = proxy
        return ProxyState(RigidTransform(RotationMatrix(np.reshape(R_WP, (3, 3))), p_WP), V_WP, A_WP, s)


class ProjectionPath(Protocol):
    """What the selector needs of a policy's path: its length and a tracked projection."""

    length: float

    def project(self, p_W: np.ndarray, s_guess: float | None = None): ...


class GuidePolicy(Protocol):
    """What a task gives the guide selector.

    Attributes:
        path: the path the selector projects the tool onto at every tick (when :meth:`uses_projection`);
            None for a task without one.
        zone_names: one name per zone (zone k is ``zone_names[k]``).
        initial_zone: the zone at the start.
        blend_time_s: a switch fades the old command into the new one over this time at most [s].
        switch_energy_max_J: the capacity of the blends' energy tank [J].
    """

    path: ProjectionPath | None
    zone_names: Sequence[str]
    initial_zone: int
    blend_time_s: float
    switch_energy_max_J: float

    def uses_projection(self) -> bool:
        """Whether the commands or the zone rule read the tool's projection s on :attr:`path`."""
        ...

    def reads_proxy(self, zone: int) -> bool:
        """Whether ``zone``'s rule or command reads the path proxy's state (elsewhere the selector does not
        evaluate the proxy)."""
        ...

    def on_path(self, zone: int) -> bool:
        """Whether the path proxy runs in ``zone`` (the proxy's ``active`` input)."""
        ...

    def next_zone(
        self, zone: int, p_WT: np.ndarray, s: float, proxy: PackedProxy | None, wrench: np.ndarray | None
    ) -> int:
        """The zone after this tick, for the tool at ``p_WT`` [m] whose projection is at ``s`` [m];
        ``proxy`` where :meth:`reads_proxy` and the proxy is connected, ``wrench`` (the hand's F_T_W) where
        connected, else None."""
        ...

    def command(
        self, zone: int, X_WT: RigidTransform, s: float, proxy: ProxyState | None = None
    ) -> GuideCommand:
        """``zone``'s command for the tool at X_WT."""
        ...

    def command_into(
        self, zone: int, p_WT: np.ndarray, s: float, proxy: PackedProxy | None, out: np.ndarray
    ) -> None:
        """:meth:`command` packed into ``out`` (:func:`~vg_drake.guides.packing.pack_command`)."""
        ...

    def smallest_damping(self, zone: int) -> tuple[float, float]:
        """The smallest rotational and translational damping of ``zone``'s command (the tank's refill)."""
        ...

    def templates(self) -> dict[str, GuideCommand]:
        """The zones' commands by name, with the gains and regions they run with (for the stability
        checks)."""
        ...


class ZonePolicy:
    """A base for policies: :meth:`command_into` packs :meth:`command` (the tool's orientation is not
    passed: ``X_WT`` has the identity rotation), :meth:`smallest_damping` is that of the zone's latest
    command (0 before its first: the tank is not refilled on a guess). A subclass sets the attributes of
    :class:`GuidePolicy` (calling ``super().__init__()``) and writes :meth:`next_zone`, :meth:`command`
    and :meth:`templates`; by default no zone reads the projection or the proxy and the proxy never runs."""

    path: ProjectionPath | None = None

    def __init__(self):
        self._damping: dict[int, tuple[float, float]] = {}

    def uses_projection(self) -> bool:
        return False

    def reads_proxy(self, zone: int) -> bool:
        return False

    def on_path(self, zone: int) -> bool:
        return False

    def command_into(
        self, zone: int, p_WT: np.ndarray, s: float, proxy: PackedProxy | None, out: np.ndarray
    ) -> None:
        state = ProxyState.from_packed(proxy) if proxy is not None else None
        command = self.command(zone, RigidTransform(np.asarray(p_WT, dtype=float)), s, state)
        pack_command(command, out)
        self._damping[zone] = command.smallest_damping()

    def smallest_damping(self, zone: int) -> tuple[float, float]:
        return self._damping.get(zone, (0.0, 0.0))
