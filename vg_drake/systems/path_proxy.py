"""The path proxy (paper Eq. 49): a one-dimensional admittance on the path parameter s, driven by the hand
wrench projected on the path tangent, whose pose on the path is the virtual robot's desired motion.

Law::

    s_ddot = (b_s (s_dot_d - s_dot) + k_s J_s^T F) / m_s                            Eq. 49
    |s_dot| <= s_dot_max = min(s_dot_max^t, s_dot_max^v)                            Eq. 37-42
    X_WP = f(s),  V_WP = J_s s_dot,  A_WP = J_s s_ddot + dJ_s/ds s_dot^2           Eq. 29-31

Symbols: s the arc length along the :class:`RbfPath` [m], m_s the proxy inertia [kg], b_s its damping
[N s/m], k_s the force scaling [-], s_dot_d the desired path speed [m/s], F = F_T_W the hand wrench on the
tool [N m; N] (Drake order), J_s = [w_s; p'] the path Jacobian, so ``J_s^T F`` is the wrench's power per
unit path speed (the tangential force plus the torque about the path's rotation axis). The bound is Eq. 38
from ``path_speed_max_m_per_s`` and ``angular_speed_max``, and, when ``J_pinv`` is connected (the virtual
robot's output of that name: the damped inverse J^# of the tool Jacobian at its configuration, n x 6
row-major), Eq. 41 with it.

With ``active`` connected and below 0.5 the proxy ignores the wrench and the desired speed and brakes with
its own damping (Eq. 49 with F = 0 and s_dot_d = 0: time constant m_s / b_s). The Buzz-Wire selector
keeps it inactive at the wire's start until the ring is on the wire; when the ring leaves, the on-wire
guide fades out while the proxy brakes, instead of its velocity dropping to zero in one step.

The law of one tick is the compiled kernel :func:`vg_drake.paths.proxy_law.proxy_law`.

The bound acts on the speed reached after one step (``time_step``, or ``braking_time`` in continuous
time), so ``|s_dot| <= s_dot_max`` at every step; near the ends the speed towards them is also capped at
``end_gain * distance``, so s never leaves [0, s_max] (with ``end_gain * time_step <= 1``). These are the
bounds of :class:`vg_drake.robot.kinematics.JointLimits` applied to the one coordinate s. Before that the
speed towards an end is capped at ``sqrt(2 end_deceleration distance)``: the proxy brakes at that
deceleration and does not arrive at a path end at full speed (with a 0.4 m/s operator the end stop took
8.5 m/s^2, and the ring's commanded acceleration 9.4 m/s^2, as it left the wire at its start).

.. pydrake_system::

    name: PathProxy
    input_ports:
    - wrench (optional)
    - J_pinv (optional)
    - virtual_tool (optional)
    - active (optional)
    output_ports:
    - X_WP
    - V_WP
    - A_WP
    - s
    - s_dot
    - s_dot_max
    - proxy_state

``virtual_tool`` (the virtual robot's output of that name), when connected, gives both the wrench and J^#
in one port, instead of ``wrench`` and ``J_pinv``; one of ``wrench`` or ``virtual_tool`` must be connected.
``proxy_state`` packs what the guide selector reads into one vector (in discrete time a state output that
the update writes with the state, so reading it costs no Python call):
``[R_WP row-major (9) | p_WP (3) | V_WP (6) | A_WP (6) | s (1)]`` (slices ``PROXY_R``, ``PROXY_P``,
``PROXY_V``, ``PROXY_A``, ``PROXY_S``).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from vg_drake import paper
from vg_drake.paths.proxy_law import PROXY_SETTINGS, PROXY_STATE, proxy_law, proxy_state_into, proxy_update
from vg_drake.paths.rbf_path import POINT, POINT_SIZE, RbfPath
from vg_drake.robot.models import ARM_URLS, add_arm_with_tool
from vg_drake.systems.virtual_robot import TOOL_F, TOOL_J_PINV, virtual_tool_size
from vg_drake.validation import require_positive


@dataclass
class PathProxyConfig:
    """Settings of :class:`PathProxy`.

    Attributes:
        mass: m_s [kg]. damping: b_s [N s/m]. force_gain: k_s [-]. desired_speed: s_dot_d [m/s].
        path_speed_max_m_per_s: p_dot_max of Eq. 37 [m/s] (the paper's Fig. 9 bound: 0.25 m/s).
        angular_speed_max: w_max of Eq. 37 [rad/s].
        joint_speed_limit: q_dot_max of Eq. 39 [rad/s]; empty for the arm model's limits (used only when
            ``J_pinv`` is connected).
        arm: the arm whose J^# ``J_pinv`` carries (its joint count and default speed limits).
        time_step: update period [s]; 0 for continuous time.
        end_gain: speed cap towards a path end per metre of distance [1/s].
        end_deceleration: the largest deceleration [m/s^2] with which the proxy brakes towards a path end
            (its speed there is capped at sqrt(2 end_deceleration distance)); ``inf``: no such cap.
        braking_time: continuous time: time within which an excess speed is removed [s].
        s0: initial s [m].
    """

    mass: float = 0.5
    damping: float = paper.DAMPING_N_S_PER_M
    force_gain: float = 1.0
    desired_speed: float = 0.0
    path_speed_max_m_per_s: float = paper.PATH_SPEED_MAX_M_PER_S
    angular_speed_max: float = 2.0
    joint_speed_limit: list[float] = field(default_factory=list)
    arm: str = "lwr4"
    time_step: float = 0.001
    end_gain: float = 50.0
    end_deceleration: float = 2.0
    braking_time: float = 0.001
    s0: float = 0.0

    def validate(self, path: RbfPath) -> None:
        """Raises ValueError naming the first bad field and its value."""
        require_positive(
            self, "mass", "damping", "path_speed_max_m_per_s", "angular_speed_max", "end_gain", "braking_time"
        )
        if not (self.end_deceleration > 0):  # inf allowed: no braking cap
            raise ValueError(
                f"end_deceleration must be > 0 [m/s^2] (inf: none), got {self.end_deceleration!r}"
            )
        for name in ("force_gain", "desired_speed"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        if self.arm not in ARM_URLS:
            raise ValueError(f"arm must be one of {sorted(ARM_URLS)}, got {self.arm!r}")
        if not (math.isfinite(self.time_step) and self.time_step >= 0):
            raise ValueError(f"time_step must be >= 0, got {self.time_step!r}")
        if self.time_step * self.end_gain > 1.0:
            raise ValueError(
                "end_gain * time_step must be <= 1 so s never passes an end, got "
                f"end_gain={self.end_gain!r}, time_step={self.time_step!r}"
            )
        if not (0.0 <= self.s0 <= path.length):
            raise ValueError(f"s0 must lie on the path, in [0, {path.length!r}] m, got {self.s0!r}")


# Parts of a packed path point (paths/rbf_path.py).
_P_WP, _J_S, _DJ_S, _R_WP = (POINT.slice(field) for field in ("p_WP", "J_s", "dJ_s", "R_WP"))
# Parts of the proxy_state output (paths/proxy_law.py).
PROXY_R, PROXY_P, PROXY_V, PROXY_A = (PROXY_STATE.slice(field) for field in ("R_WP", "p_WP", "V_WP", "A_WP"))
PROXY_S = PROXY_STATE.offset("s")
PROXY_STATE_SIZE = PROXY_STATE.size


class PathProxy(LeafSystem):
    """Eq. 49 on an :class:`RbfPath`; the law and the ports are in the module doc."""

    def __init__(self, path: RbfPath, config: PathProxyConfig | None = None):
        super().__init__()
        self._config = config = config if config is not None else PathProxyConfig()
        if not isinstance(path, RbfPath):
            raise ValueError(f"path must be an RbfPath, got {path!r}")
        config.validate(path)
        self._path = path
        plant = MultibodyPlant(time_step=0.0)
        add_arm_with_tool(plant, config.arm)
        plant.Finalize()
        n = plant.num_positions()
        speed = (
            np.asarray(config.joint_speed_limit, dtype=float)
            if len(config.joint_speed_limit) > 0
            else plant.GetVelocityUpperLimits()
        )
        if speed.shape != (n,) or np.any(speed <= 0):
            raise ValueError(
                f"joint_speed_limit must be {n} positive speeds [rad/s] (or none), "
                f"got {config.joint_speed_limit!r}"
            )
        self._joint_speed = speed
        self._no_pinv = np.zeros((n, 6))
        self._scratch_point, self._next = np.zeros(POINT_SIZE), np.zeros(3)
        self._scratch_state_point = np.zeros(POINT_SIZE)
        self._settings = PROXY_SETTINGS.pack(
            mass=config.mass,
            damping=config.damping,
            force_gain=config.force_gain,
            desired_speed=config.desired_speed,
            path_speed_max_m_per_s=config.path_speed_max_m_per_s,
            angular_speed_max=config.angular_speed_max,
            step=config.time_step if config.time_step > 0 else config.braking_time,
            end_gain=config.end_gain,
            length=path.length,
            end_deceleration=config.end_deceleration,
            closed=float(path.closed),
        )
        self._continuous = config.time_step == 0.0
        if self._continuous:
            self.DeclareContinuousState(BasicVector([config.s0, 0.0]))
            state_ticket = self.all_state_ticket()
        else:
            # [s, s_dot, s_ddot]: the last acceleration is kept so that every output depends on state only;
            # and its packed state (proxy_state), which the update writes with it: a state output.
            self._motion_index = self.DeclareDiscreteState([config.s0, 0.0, 0.0])
            self._packed_state = np.zeros(PROXY_STATE_SIZE)
            self._pack(config.s0, 0.0, 0.0, self._packed_state)
            self._packed_index = self.DeclareDiscreteState(self._packed_state)
            self.DeclarePeriodicDiscreteUpdateEvent(config.time_step, 0.0, self._discrete_update)
            state_ticket = self.xd_ticket()
        self._declare_ports(n, state_ticket)

    def _declare_ports(self, n: int, state_ticket) -> None:
        """The input ports, the two cache entries (the path point at s, the law) and the output ports."""
        self._wrench_port = self.DeclareVectorInputPort("wrench", 6)
        self._pinv_port = self.DeclareVectorInputPort("J_pinv", 6 * n)
        self._tool_port = self.DeclareVectorInputPort("virtual_tool", virtual_tool_size(n))
        self._active_port = self.DeclareVectorInputPort("active", 1)
        self._point_cache = self.DeclareCacheEntry(
            "path point at s",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(POINT_SIZE)), calc=self._calc_point),
            {state_ticket},
        )
        self._control_cache = self.DeclareCacheEntry(
            "proxy law",
            ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(2)), calc=self._calc_control),
            {self.all_sources_ticket()},
        )
        acceleration_ticket = self._control_cache.ticket() if self._continuous else state_ticket
        self.DeclareAbstractOutputPort(
            "X_WP",
            lambda: AbstractValue.Make(RigidTransform()),
            lambda context, output: output.set_value(self._pose(self._point_cache.Eval(context))),
            {self._point_cache.ticket()},
        )
        self.DeclareVectorOutputPort(
            "V_WP",
            6,
            lambda context, output: output.SetFromVector(
                self._point_cache.Eval(context)[_J_S] * self._s_dot(context)
            ),
            {self._point_cache.ticket(), state_ticket},
        )
        self.DeclareVectorOutputPort(
            "A_WP", 6, self._calc_acceleration, {self._point_cache.ticket(), acceleration_ticket}
        )
        self.DeclareVectorOutputPort(
            "s", 1, lambda context, output: output.SetFromVector([self._state(context)[0]]), {state_ticket}
        )
        self.DeclareVectorOutputPort(
            "s_dot", 1, lambda context, output: output.SetFromVector([self._s_dot(context)]), {state_ticket}
        )
        self.DeclareVectorOutputPort(
            "s_dot_max",
            1,
            lambda context, output: output.SetFromVector(self._control_cache.Eval(context)[:1]),
            {self._control_cache.ticket()},
        )
        if self._continuous:
            self.DeclareVectorOutputPort(
                "proxy_state", PROXY_STATE_SIZE, self._calc_proxy_state, {state_ticket, acceleration_ticket}
            )
        else:
            self.DeclareStateOutputPort("proxy_state", self._packed_index)

    @property
    def path(self) -> RbfPath:
        return self._path

    def _state(self, context) -> np.ndarray:
        if self._continuous:
            return context.get_continuous_state_vector().CopyToVector()
        return context.get_discrete_state(self._motion_index).value()

    def _s_dot(self, context) -> float:
        return float(self._state(context)[1])

    def _calc_point(self, context, value) -> None:
        self._path.packed_point(self._state(context)[0], value.get_mutable_value())

    @staticmethod
    def _pose(point: np.ndarray) -> RigidTransform:
        return RigidTransform(RotationMatrix(point[_R_WP].reshape(3, 3)), point[_P_WP])

    def _inputs(self, context) -> tuple[np.ndarray, np.ndarray, bool, bool]:
        """The hand wrench F_T_W, J^# (n x 6; zeros when not connected), whether J^# is given, and whether
        the proxy is inactive, from ``virtual_tool`` or the separate ports."""
        inactive = self._active_port.HasValue(context) and self._active_port.Eval(context)[0] < 0.5
        if self._tool_port.HasValue(context):
            tool = self._tool_port.Eval(context)
            return tool[TOOL_F], tool[TOOL_J_PINV].reshape(-1, 6), True, inactive
        if not self._wrench_port.HasValue(context):
            raise RuntimeError("PathProxy needs its wrench or virtual_tool input connected")
        has_pinv = self._pinv_port.HasValue(context)
        J_pinv = self._pinv_port.Eval(context).reshape(-1, 6) if has_pinv else self._no_pinv
        return self._wrench_port.Eval(context), J_pinv, has_pinv, inactive

    def _calc_control(self, context, value) -> None:
        """``[bound, s_ddot]`` of :func:`proxy_law` at this context."""
        s, s_dot = self._state(context)[:2]
        F, J_pinv, has_pinv, inactive = self._inputs(context)
        proxy_law(
            self._settings,
            s,
            s_dot,
            self._point_cache.Eval(context)[_J_S],
            F,
            J_pinv,
            self._joint_speed,
            has_pinv,
            inactive,
            value.get_mutable_value(),
        )

    def _discrete_update(self, context, discrete_state) -> None:
        # One kernel call for the whole step (the control cache serves the continuous mode and s_dot_max).
        F, J_pinv, has_pinv, inactive = self._inputs(context)
        proxy_update(
            self._settings,
            context.get_discrete_state(self._motion_index).value(),
            *self._path.packed(),
            F,
            J_pinv,
            self._joint_speed,
            has_pinv,
            inactive,
            self._config.time_step,
            self._scratch_point,
            self._next,
        )
        self._pack(*self._next, self._packed_state)
        discrete_state.set_value(self._motion_index, self._next)
        discrete_state.set_value(self._packed_index, self._packed_state)

    def _calc_proxy_state(self, context, output) -> None:
        """proxy_state in continuous time (in discrete time the update writes it: a state output)."""
        x = self._state(context)
        self._pack(x[0], x[1], self._control_cache.Eval(context)[1], output.get_mutable_value())

    def _pack(self, s: float, s_dot: float, s_ddot: float, out: np.ndarray) -> None:
        """The packed ``proxy_state`` at (s, s_dot, s_ddot) into ``out``."""
        proxy_state_into(*self._path.packed(), s, s_dot, s_ddot, self._scratch_state_point, out)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if not self._continuous:
            return
        s_ddot = self._control_cache.Eval(context)[1]
        derivatives.get_mutable_vector().SetFromVector([self._s_dot(context), s_ddot])

    def _calc_acceleration(self, context, output) -> None:
        point = self._point_cache.Eval(context)
        s_dot = self._s_dot(context)
        s_ddot = self._control_cache.Eval(context)[1] if self._continuous else self._state(context)[2]
        output.SetFromVector(point[_J_S] * s_ddot + point[_DJ_S] * s_dot**2)
