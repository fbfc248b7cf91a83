"""The simulated operator of Fig. 1: a hand impedance between the intended hand motion and the tool.

Law (translation only: the operator steers the ring's position, the robot its orientation, as in Sec. 4)::

    x_hand = r(sigma) + lateral(e(t), t_hand) + tremor(t) + c
    F      = K_h (x_hand - x_T) + B_h (v_hand - v_T)
    sigma_dot = v_pref max(0, 1 - |r(sigma) - x_T| / lead)
    tau_m v_hand' = r'(sigma) sigma_dot - v_hand,   tau_m t_hand' = r'(sigma) - t_hand  (then normalized)
    c_dot  = k_v lateral(r(sigma(t - tau)) - x_T(t - tau)),  |c| <= c_max

Symbols: r(sigma) the task route (:class:`TaskRoute`) at route length sigma [m], x_T and v_T the tool frame's
position and velocity [m, m/s], K_h [N/m] and B_h [N s/m] the hand impedance, v_hand the hand's intended
velocity and t_hand the direction the operator means to move in, which follow the route's through the
motor lag tau_m (so they turn smoothly at the route's corners and at the wire's end, where r' turns at
once: a hand is no step source), e(t) the seeded lateral
tracking error and tremor(t) the tremor (:class:`Imperfections`), lateral() the part across the route, c the
operator's visual correction of the ring's lateral error, seen with the delay tau [s] and corrected at
k_v [1/s]; the intended point waits for a ring that lags (``lead`` [m]). The wrench on the tool is
``[0; F]`` at T in W.

.. pydrake_system::

    name: HumanOperator
    input_ports:
    - X_WT
    - V_WT
    output_ports:
    - applied_wrench
    - progress
    - phase
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.buzzwire.operator import PHASES, Imperfections, TaskRoute, lateral
from vg_drake.buzzwire.scenario import OperatorConfig
from vg_drake.robot.spatial import norm


class HumanOperator(LeafSystem):
    """The seeded operator doing the Buzz-Wire task; the law and ports are in the module doc."""

    def __init__(
        self, route: TaskRoute, config: OperatorConfig, *, duration_s: float, time_step: float = 0.001
    ):
        super().__init__()
        config.validate()
        self._route, self._config, self._h = route, config, time_step
        self._imperfections = Imperfections(config.imperfections, config.seed, duration_s + 1.0, time_step)
        self._delay_steps = max(1, round(config.visual_delay_s / time_step))
        start, start_tangent = route.at(0.0)
        # Discrete state: [sigma, sigma_dot, correction (3), step count, v_hand (3), t_hand (3), then per
        # delayed step the seen tool position (3) and the route point and tangent it was compared with (6)],
        # a ring buffer.
        self._history = slice(12, 12 + 9 * self._delay_steps)
        self._motor_decay = np.exp(-time_step / config.motor_time_constant_s)
        initial = np.zeros(12 + 9 * self._delay_steps)
        initial[9:12] = start_tangent
        seen = np.tile(np.r_[start, start, 1.0, 0.0, 0.0], self._delay_steps)
        initial[self._history] = seen
        self._state_index = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self._pose_port = self.DeclareAbstractInputPort("X_WT", AbstractValue.Make(RigidTransform()))
        self._velocity_port = self.DeclareVectorInputPort("V_WT", 6)
        self.DeclareVectorOutputPort("applied_wrench", 6, self._calc_wrench)
        self.DeclareVectorOutputPort(
            "progress", 1, lambda c, o: o.SetFromVector([self._state(c)[0]]), {self.xd_ticket()}
        )
        self.DeclareVectorOutputPort(
            "phase",
            1,
            lambda c, o: o.SetFromVector([PHASES.index(self._route.phase(self._state(c)[0]))]),
            {self.xd_ticket()},
        )

    @property
    def route(self) -> TaskRoute:
        return self._route

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).value()

    def _calc_wrench(self, context, output) -> None:
        config, state, t = self._config, self._state(context), context.get_time()
        sigma, correction, v_hand, t_hand = state[0], state[2:5], state[6:9], state[9:12]
        point, _ = self._route.at(sigma)
        hand = point + lateral(self._imperfections.lateral_error(t), t_hand) + self._imperfections.tremor(t)
        hand = hand + correction
        p_T = self._pose_port.Eval(context).translation()
        v_T = self._velocity_port.Eval(context)[3:]
        force = config.hand_stiffness * (hand - p_T) + config.hand_damping * (v_hand - v_T)
        output.SetFromVector(np.concatenate([(0.0, 0.0, 0.0), force]))

    def _update(self, context, discrete_state) -> None:
        config, h = self._config, self._h
        state = self._state(context).copy()
        sigma, correction, step = state[0], state[2:5], int(state[5])
        p_T = self._pose_port.Eval(context).translation()
        point, tangent = self._route.at(sigma)
        sigma_dot = config.preferred_speed_m_per_s * max(0.0, 1.0 - norm(point - p_T) / config.lead_m)
        if sigma >= self._route.length:
            sigma_dot = 0.0
        # What the operator sees now happened visual_delay_s ago: the slot about to be overwritten.
        history = state[self._history].reshape(self._delay_steps, 9)  # a view: writing it writes the state
        slot = step % self._delay_steps
        seen_tool, seen_point, seen_tangent = history[slot, :3], history[slot, 3:6], history[slot, 6:]
        correction = correction + h * config.correction_gain_per_s * lateral(
            seen_point - seen_tool, seen_tangent
        )
        length = norm(correction)
        if length > config.correction_limit_m:
            correction *= config.correction_limit_m / length
        history[slot] = np.concatenate([p_T, point, tangent])
        state[0] = min(sigma + h * sigma_dot, self._route.length)
        state[1] = sigma_dot
        state[2:5] = correction
        state[5] = step + 1
        decay = self._motor_decay  # the exact step of the first-order motor lag
        state[6:9] = decay * state[6:9] + (1.0 - decay) * tangent * sigma_dot
        direction = decay * state[9:12] + (1.0 - decay) * tangent
        length = norm(direction)
        if length > 1e-9:  # (a reversal passes through zero: keep the last direction for that step)
            state[9:12] = direction / length
        discrete_state.set_value(self._state_index, state)
