"""The guide selector of Fig. 1: evaluates a task's guide policy (:class:`vg_drake.guides.policy.GuidePolicy`)
on the virtual tool's pose (and the path proxy's state) and outputs the GuideCommand for the virtual robot
and the current zone.

Per tick (period ``time_step``): the zone advances by the policy's rule (:meth:`GuidePolicy.next_zone`),
the tool's projection on the policy's path is tracked by a warm-started search (where the policy uses it),
and after a zone change the old zone's command (evaluated at the current state) fades into the new one, so
the tool is not jerked.

The blend draws on an energy tank (after Ferraguti et al. 2013, "A tank-based approach to impedance control
with variable stiffness"). Its weight w rises from 0 to 1 at ``1 / blend_time`` per second at most; while
it rises, the new zone's stiffness potential S_new at the virtual tool's pose may exceed the old one's
S_old (the new guide's springs start stretched), and a tick's advance dw then puts ``(S_new - S_old) dw``
into the springs. That energy is taken from the tank, and the advance is cut to what the tank holds:
``dw = min(h / blend_time, tank / (S_new - S_old))``. The tank starts full at the policy's
``switch_energy_max_J`` and is refilled, up to that level, by what the virtual robot's damping dissipates
(``D_min |v|^2`` per second, with D_min the command's smallest damping, at the virtual tool's velocity
``V_WV``). So the switches never put into the guide more than the damping has taken out plus
``switch_energy_max_J``: switching keeps the guide passive but for that much. A zone switch waits until the
previous blend is complete, so blends never nest.

.. pydrake_system::

    name: GuideSelector
    input_ports:
    - X_WV (optional)
    - wrench (optional)
    - V_WV (optional)
    - virtual_tool (optional)
    - proxy_X_WP (optional)
    - proxy_V_WP (optional)
    - proxy_A_WP (optional)
    - proxy_s (optional)
    - proxy_state (optional)
    output_ports:
    - guide_command
    - zone
    - on_path
    - s_projection
    - blend_weight
    - switch_energy

``guide_command`` is a :class:`vg_drake.guides.packing.PackedGuide` (the zone commands of
:meth:`GuidePolicy.command_into`, blended), written in place at every tick; ``X_WV`` is the virtual tool
pose, ``wrench`` the hand wrench F_T_W [N m; N] (passed to the policy's zone rule), the ``proxy_*`` inputs
the :class:`PathProxy` outputs of the same name. ``zone`` is the zone's number (the policy's
``zone_names`` name it); ``on_path`` 1 where the policy runs the path proxy (:meth:`GuidePolicy.on_path`),
else 0 (the proxy's ``active``); ``s_projection`` the tool's projection on the policy's path [m] (where the
policy uses it; else it stays 0). ``V_WV`` (optional) is the virtual tool's velocity, for the tank's refill.
``blend_weight`` is w (1 when not blending). ``switch_energy`` [J] is three numbers: the energy all zone
switches have put into the guide springs so far (the sum of ``(S_new - S_old) dw`` where positive), the
tank's level, and the energy the damping has credited to the tank (a passivity account of the switching
itself; for the hand's port energy see :mod:`vg_drake.guides.energy`).

``virtual_tool`` (the virtual robot's output of that name) can replace ``X_WV``, ``wrench`` and ``V_WV``,
and ``proxy_state`` (the proxy's) the four ``proxy_*`` inputs: one port each, evaluated once per step (what
the controller connects). One of ``X_WV`` or ``virtual_tool`` must be connected. ``on_path`` is a state
output port (a copy of the policy's answer that the update writes), so the proxy reads it without a Python
call.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.guides.deadzone import stiffness_potential_packed
from vg_drake.guides.energy import damping_power
from vg_drake.guides.packing import P_WD, R_WD, PackedGuide, guide_part
from vg_drake.guides.policy import GuidePolicy
from vg_drake.robot.spatial import pose_error_from_parts
from vg_drake.systems.path_proxy import PROXY_A, PROXY_P, PROXY_R, PROXY_S, PROXY_STATE_SIZE, PROXY_V
from vg_drake.systems.virtual_robot import TOOL_F, TOOL_P, TOOL_R, TOOL_V, virtual_tool_size


class GuideSelector(LeafSystem):
    """Zone tracking, command selection and blending for a task's :class:`GuidePolicy`; the law and ports
    are in the module doc."""

    def __init__(self, policy: GuidePolicy, *, num_joints: int = 7, time_step: float = 0.001):
        super().__init__()
        if not (np.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step must be positive, got {time_step!r}")
        if not 0 <= policy.initial_zone < len(policy.zone_names):
            raise ValueError(
                f"policy.initial_zone must name one of its {len(policy.zone_names)} zones, "
                f"got {policy.initial_zone!r}"
            )
        for name in ("blend_time_s", "switch_energy_max_J"):
            value = getattr(policy, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"policy.{name} must be positive, got {value!r}")
        self._policy = policy
        self._time_step = time_step
        # [zone, previous zone, blend weight, projection s, energy injected by the switches, tank, energy
        # credited to the tank by the damping]
        zone, tank = float(policy.initial_zone), policy.switch_energy_max_J
        self._state_index = self.DeclareDiscreteState([zone, zone, 1.0, 0.0, 0.0, tank, 0.0])
        self._on_path_index = self.DeclareDiscreteState([float(policy.on_path(policy.initial_zone))])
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
        self._tool_port = self.DeclareVectorInputPort("virtual_tool", virtual_tool_size(num_joints))
        self._proxy_state_port = self.DeclareVectorInputPort("proxy_state", PROXY_STATE_SIZE)
        self._command_port = self.DeclareAbstractOutputPort(
            "guide_command", lambda: AbstractValue.Make(PackedGuide()), self._calc_command
        )
        self.DeclareVectorOutputPort(
            "zone",
            1,
            lambda context, output: output.SetFromVector([self._state(context)[0]]),
            {self.xd_ticket()},
        )
        self.DeclareStateOutputPort("on_path", self._on_path_index)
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
    def policy(self) -> GuidePolicy:
        return self._policy

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).value()

    def _tool(self, context) -> tuple:
        """(p_WV, R_WV, V_WV or None, F_T_W or None) from ``virtual_tool`` or the separate ports."""
        if self._tool_port.HasValue(context):
            tool = self._tool_port.Eval(context)
            return tool[TOOL_P], tool[TOOL_R].reshape(3, 3), tool[TOOL_V], tool[TOOL_F]
        X_WV = self._pose_port.Eval(context)
        V = self._velocity_port.Eval(context) if self._velocity_port.HasValue(context) else None
        F = self._wrench_port.Eval(context) if self._wrench_port.HasValue(context) else None
        return X_WV.translation(), X_WV.rotation().matrix(), V, F

    def _proxy(self, context) -> tuple | None:
        """(R_WP, p_WP, V_WP, A_WP, s) of the path proxy, or None unconnected."""
        if self._proxy_state_port.HasValue(context):
            state = self._proxy_state_port.Eval(context)
            return (
                state[PROXY_R].reshape(3, 3),
                state[PROXY_P],
                state[PROXY_V],
                state[PROXY_A],
                float(state[PROXY_S]),
            )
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

    def _update(self, context, discrete_state) -> None:
        zone, previous, weight, s, injected, tank, credited = self._state(context)
        current = int(zone)  # (a policy compares zones as ints: against a NumPy float that is slow)
        policy = self._policy
        capacity = policy.switch_energy_max_J
        h = self._time_step
        p, R, V, F = self._tool(context)
        dissipated = h * self._dissipation(current, V)
        refill = min(dissipated, capacity - tank)
        tank, credited = tank + refill, credited + refill
        if weight < 1.0:
            excess = self._excess_energy(context, R, p)
            step = h / policy.blend_time_s
            if excess > 0.0:
                step = min(step, tank / excess)
                injected += excess * step
                tank = max(0.0, tank - excess * step)
            weight = min(1.0, weight + step)
        s_next = policy.path.project(p, s).s if policy.uses_projection() else s
        zone_next = current
        if weight >= 1.0:  # a switch waits until the previous blend is complete
            # Only the zones whose rule reads the proxy evaluate its ports.
            proxy = self._proxy(context) if policy.reads_proxy(current) else None
            zone_next = int(policy.next_zone(current, p, s_next, proxy, F))
        if zone_next != current:
            previous, weight = zone, 0.0
        discrete_state.set_value(
            self._state_index, [float(zone_next), previous, weight, s_next, injected, tank, credited]
        )
        discrete_state.set_value(self._on_path_index, [float(policy.on_path(zone_next))])

    def _dissipation(self, zone: int, V: np.ndarray | None) -> float:
        """A lower bound of the power the virtual robot's damping dissipates [W]: ``D_min |v|^2 +
        D_rot,min |w|^2`` with the current zone's smallest gains (Eq. 50's both sides) at V_WV; 0
        unconnected."""
        if V is None:
            return 0.0
        rotational, translational = self._policy.smallest_damping(zone)
        return damping_power(V, rotational, translational)

    def _excess_energy(self, context, R: np.ndarray, p: np.ndarray) -> float:
        """S_new - S_old: the stiffness potential (:func:`stiffness_potential_packed`) of this zone's command
        in excess of the previous zone's, both at the virtual tool's pose [J]. Both commands are the parts of
        the blended ``guide_command`` output (already evaluated this tick); 0 when it is not blending."""
        guide = self._command_port.Eval(context).array
        if guide[0] >= 1.0:
            return 0.0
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
        current, before = int(zone), int(previous)
        p = self._tool(context)[0]
        blending = before != current and weight < 1.0
        policy = self._policy
        # Only the zones whose command reads the proxy evaluate its ports.
        reads = policy.reads_proxy(current) or (blending and policy.reads_proxy(before))
        proxy = self._proxy(context) if reads else None
        guide = output.get_mutable_value().array
        policy.command_into(current, p, s, proxy, guide_part(guide, 0))
        guide[0] = max(0.0, weight) if blending else 1.0
        if blending:
            policy.command_into(before, p, s, proxy, guide_part(guide, 1))
