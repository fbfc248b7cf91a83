"""The guide selector of Fig. 1: evaluates a guide policy on the virtual tool's pose (and the path proxy's
state) and outputs the GuideCommand for the virtual robot and the current zone.

Per tick (period ``time_step``): the zone advances by the policy's hysteretic rule, the ring's projection on
the wire is tracked by a warm-started search, and after a zone change the old zone's command (evaluated at
the current state) fades into the new one, so the tool is not jerked.

The blend draws on an energy tank (after Ferraguti et al. 2013, "A tank-based approach to impedance control
with variable stiffness"). Its weight w rises from 0 to 1 at ``1 / blend_time`` per second at most; while
it rises, the new zone's stiffness potential S_new at the virtual tool's pose may exceed the old one's
S_old (the new guide's springs start stretched), and a tick's advance dw then puts ``(S_new - S_old) dw``
into the springs. That energy is taken from the tank, and the advance is cut to what the tank holds:
``dw = min(h / blend_time, tank / (S_new - S_old))``. The tank starts full at ``switch_energy_max_J`` and
is refilled, up to that level, by what the virtual robot's damping dissipates (``D_min |v|^2`` per
second, with D_min the command's smallest damping, at the virtual tool's velocity ``V_WV``). So the
switches never put into the guide more than the damping has taken out plus ``switch_energy_max_J``:
switching keeps the guide passive but for that much. A zone switch waits until the previous blend is
complete, so blends never nest.

.. pydrake_system::

    name: GuideSelector
    input_ports:
    - X_WV
    - wrench
    - V_WV (optional)
    - proxy_X_WP (optional)
    - proxy_V_WP (optional)
    - proxy_A_WP (optional)
    - proxy_s (optional)
    output_ports:
    - guide_command
    - zone
    - on_wire
    - s_projection
    - blend_weight
    - switch_energy

``guide_command`` is a :class:`vg_drake.guides.packing.PackedGuide` (the zone commands of
:meth:`BuzzWirePolicy.command_into`, blended), written in place at every tick; ``X_WV`` is the virtual tool
pose, ``wrench`` the hand wrench F_T_W [N m; N] (read only to let the ring
leave the wire in proxy mode), the ``proxy_*`` inputs the :class:`PathProxy` outputs of the same name.
``zone`` is 0, 1, 2 for A, B, C; ``on_wire`` 1 in zone C, else 0 (the proxy's ``active``);
``s_projection`` the ring's projection on the wire [m] (not tracked in proxy mode, where no command needs
it). ``V_WV`` (optional) is the virtual tool's velocity, for the tank's refill. ``blend_weight`` is w (1
when not blending). ``switch_energy`` [J] is three numbers: the energy all zone switches have put into the
guide springs so far (the sum of ``(S_new - S_old) dw`` where positive), the tank's level, and the energy
the damping has credited to the tank (a passivity account of the switching itself; for the hand's port
energy see :mod:`vg_drake.guides.energy`).
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.buzzwire.zones import BuzzWirePolicy, Zone
from vg_drake.guides.deadzone import stiffness_potential_packed
from vg_drake.guides.packing import P_WD, R_WD, PackedGuide, guide_part
from vg_drake.robot.spatial import pose_error_from_parts

# A backward push above this [N] at the wire's start takes the ring off the wire in proxy mode.
LEAVING_FORCE_N = 1.0
_ZONE_C = float(Zone.C)  # (a NumPy float compares with a float ten times faster than with an IntEnum)


class GuideSelector(LeafSystem):
    """Zone tracking, command selection and blending for a :class:`BuzzWirePolicy`."""

    def __init__(self, policy: BuzzWirePolicy, *, time_step: float = 0.001, initial_zone: Zone = Zone.A):
        super().__init__()
        if not (np.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step must be positive, got {time_step!r}")
        self._policy = policy
        self._time_step = time_step
        # [zone, previous zone, blend weight, projection s, energy injected by the switches, tank, energy
        # credited to the tank by the damping]
        tank = policy.scenario.zones.switch_energy_max_J
        initial = [float(initial_zone), float(initial_zone), 1.0, 0.0, 0.0, tank, 0.0]
        self._state_index = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self._pose_port = self.DeclareAbstractInputPort("X_WV", AbstractValue.Make(RigidTransform()))
        self._wrench_port = self.DeclareVectorInputPort("wrench", 6)
        self._velocity_port = self.DeclareVectorInputPort("V_WV", 6)
        self._proxy_pose_port = self.DeclareAbstractInputPort(
            "proxy_X_WP", AbstractValue.Make(RigidTransform())
        )
        self._proxy_velocity_port = self.DeclareVectorInputPort("proxy_V_WP", 6)
        self._proxy_acceleration_port = self.DeclareVectorInputPort("proxy_A_WP", 6)
        self._proxy_s_port = self.DeclareVectorInputPort("proxy_s", 1)
        self._command_port = self.DeclareAbstractOutputPort(
            "guide_command", lambda: AbstractValue.Make(PackedGuide()), self._calc_command
        )
        self.DeclareVectorOutputPort(
            "zone",
            1,
            lambda context, output: output.SetFromVector([self._state(context)[0]]),
            {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "on_wire",
            1,
            lambda context, output: output.SetFromVector([float(self._state(context)[0] == _ZONE_C)]),
            {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "s_projection",
            1,
            lambda context, output: output.SetFromVector([self._state(context)[3]]),
            {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "blend_weight",
            1,
            lambda context, output: output.SetFromVector([self._state(context)[2]]),
            {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "switch_energy",
            3,
            lambda context, output: output.SetFromVector(self._state(context)[4:7]),
            {self.xd_ticket()},
        )

    @property
    def policy(self) -> BuzzWirePolicy:
        return self._policy

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).value()

    def _proxy(self, context) -> tuple | None:
        """(R_WP, p_WP, V_WP, A_WP, s) of the path proxy, or None unconnected."""
        if not self._proxy_pose_port.HasValue(context):
            return None
        X_WP = self._proxy_pose_port.Eval(context)
        return (
            X_WP.rotation().matrix(),
            X_WP.translation(),
            self._proxy_velocity_port.Eval(context),
            self._proxy_acceleration_port.Eval(context),
            float(self._proxy_s_port.Eval(context)[0]),
        )

    def _leaving(self, context) -> bool:
        if not self._proxy_s_port.HasValue(context):
            return False
        if self._proxy_s_port.Eval(context)[0] > self._policy.scenario.zones.hysteresis_m:
            return False
        return float(self._wrench_port.Eval(context)[3:] @ self._policy.t_0) < -LEAVING_FORCE_N

    def _update(self, context, discrete_state) -> None:
        zone, previous, weight, s, injected, tank, credited = self._state(context)
        current = Zone(int(zone))  # (compared as a Zone: an enum against a NumPy float is slow)
        capacity = self._policy.scenario.zones.switch_energy_max_J
        h = self._time_step
        dissipated = h * self._dissipation(context)
        refill = min(dissipated, capacity - tank)
        tank, credited = tank + refill, credited + refill
        if weight < 1.0:
            excess = self._excess_energy(context)
            step = h / self._policy.scenario.zones.blend_time_s
            if excess > 0.0:
                step = min(step, tank / excess)
                injected += excess * step
                tank = max(0.0, tank - excess * step)
            weight = min(1.0, weight + step)
        p = self._pose_port.Eval(context).translation()
        s_next = self._policy.path.project(p, s).s if self._policy.uses_projection() else s
        zone_next = current
        if weight >= 1.0:  # a switch waits until the previous blend is complete
            # Only zone C's rule reads "leaving"; elsewhere the proxy's ports need not be evaluated.
            leaving = current == Zone.C and self._leaving(context)
            zone_next = self._policy.next_zone(current, p, leaving)
        if zone_next != current:
            previous, weight = zone, 0.0
        discrete_state.set_value(
            self._state_index, [float(zone_next), previous, weight, s_next, injected, tank, credited]
        )

    def _dissipation(self, context) -> float:
        """A lower bound of the power the virtual robot's damping dissipates [W]: ``D_min |v|^2 +
        D_rot,min |w|^2`` with the current zone's smallest gains (Eq. 50's both sides) at V_WV; 0
        unconnected."""
        if not self._velocity_port.HasValue(context):
            return 0.0
        V = self._velocity_port.Eval(context)
        rotational, translational = self._policy.smallest_damping(int(self._state(context)[0]))
        return rotational * float(V[:3] @ V[:3]) + translational * float(V[3:] @ V[3:])

    def _excess_energy(self, context) -> float:
        """S_new - S_old: the stiffness potential (:func:`stiffness_potential_packed`) of this zone's command
        in excess of the previous zone's, both at the virtual tool's pose [J]. Both commands are the parts of
        the blended ``guide_command`` output (already evaluated this tick); 0 when it is not blending."""
        guide = self._command_port.Eval(context).array
        if guide[0] >= 1.0:
            return 0.0
        X_WV = self._pose_port.Eval(context)
        R, p = X_WV.rotation().matrix(), X_WV.translation()
        energies = []
        for index in (0, 1):
            command = guide_part(guide, index)
            e_x = pose_error_from_parts(
                command[R_WD : R_WD + 9].reshape(3, 3), command[P_WD : P_WD + 3], R, p
            )
            energies.append(stiffness_potential_packed(e_x, command, p))
        return energies[0] - energies[1]

    def _calc_command(self, context, output) -> None:
        zone, previous, weight, s, *_ = self._state(context)
        current, before = Zone(int(zone)), Zone(int(previous))
        p = self._pose_port.Eval(context).translation()
        blending = before != current and weight < 1.0
        # Only zone C's command reads the proxy: elsewhere its ports need not be evaluated.
        proxy = self._proxy(context) if Zone.C in ((current, before) if blending else (current,)) else None
        guide = output.get_mutable_value().array
        self._policy.command_into(current, p, s, proxy, guide_part(guide, 0))
        guide[0] = max(0.0, weight) if blending else 1.0
        if blending:
            self._policy.command_into(before, p, s, proxy, guide_part(guide, 1))
