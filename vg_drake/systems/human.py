"""The simulated operator of Fig. 1: a hand impedance between the intended hand motion and the tool, the
intention following the motor-control laws of :mod:`vg_drake.human.motor`, the person drawn from a population
by the seed (:mod:`vg_drake.human.population`).

Law (translation only: the operator steers the ring's position, the robot its orientation, as in Sec. 4)::

    x_hand = r(sigma) + lateral(e(t), t_hand) + tremor(t) + c
    F      = f K_h (x_hand - x_T) + sqrt(f) B_h (v_hand - v_T),   then  F + k |F| n(t)  (n unit noise)
    line leg:  sigma = sigma_0 + D mj(t / T),   T = a_F + b_F log2(D / W + 1)
    path leg:  sigma_dot = min(min(v_pref, W_seen / b_s) (1 + kappa / alpha)^(-beta) w, v_corner(sigma))
               w = clip(2 (1 - |r(sigma) - x_T| / lead), 0, 1)
    W_seen = W / clip(rms(ring lateral error seen) / rms(own lateral offset), 0.1, 1)
    tau_cc f' = 1 + g_cc min(1, W_c / W_seen) - f
    tau_m v_hand' = r'(sigma) sigma_dot - v_hand,   tau_m t_hand' = r'(sigma) - t_hand  (then normalized)
    c_dot  = k_v lateral(r(sigma(t - tau)) - x_T(t - tau)),  |c| <= c_max

Symbols: r(sigma) the task's route (:class:`vg_drake.human.route.Route`) at route length sigma [m], its legs
each of width W (a line's target, a path's tunnel), x_T and v_T the tool frame's position and velocity [m,
m/s], K_h [N/m] and B_h [N s/m] the relaxed hand's impedance and f its co-contraction (Burdet et al. 2001),
k n(t) the signal-dependent noise (Harris and Wolpert 1998), mj the minimum-jerk profile (Flash and Hogan
1985) of a line leg of length D, timed by Fitts' law (a_F, b_F), b_s the steering law's time (Accot and Zhai
1997), kappa the route's curvature and alpha, beta the power law of curvature's onset and exponent
(Lacquaniti et al. 1983, Viviani and Stucchi 1992), W_seen the width the operator perceives: the path's,
widened where a guide keeps the ring closer to the path than the operator's own hand (rms over
``guidance_time_s``). v_hand is the hand's intended velocity and t_hand the direction it means to move in,
which follow the route's through the motor lag tau_m (so they turn smoothly at the route's corners and at
the wire's end: a hand is no step source); e(t) the seeded lateral tracking error and tremor(t) the tremor
(:class:`Imperfections`), lateral() the part across the route, c the operator's visual correction of the
ring's lateral error, seen with the delay tau [s] and corrected at k_v [1/s]. Along a path the intended
point waits for a ring that lags by more than half of ``lead`` [m] (w; the lag of pushing the ring along,
``D v / K_h``, some 1 cm, does not slow it) and slows into the route's corners: v_corner
(:func:`corner_speed_bound`) is ``sqrt(v_c^2 + 2 a_c d)`` at a distance d from a corner that turns the route
by theta, ``v_c = a_c tau_m / (2 sin(theta / 2))``; at a stop (a corner of 60 degrees or more: the reversal
at a path's end, a reach's end) it waits until the ring is within half the arriving leg's width of the
corner along that leg (half the lead at most), for half a second at most, before it goes on. The wrench on
the tool is ``[0; F]`` at T in W. The law runs in the compiled kernels of :mod:`vg_drake.human.law`; the
person's traits are :meth:`OperatorConfig.individual` of the config given (the run uses that person,
``operator`` the property).

.. pydrake_system::

    name: HumanOperator
    input_ports:
    - tool_motion
    output_ports:
    - applied_wrench
    - progress
    - phase

``tool_motion`` is the tool frame's packed motion ``[p_WT | R_WT | V_WT]`` (the station's output of that name,
:class:`vg_drake.systems.tool_interface.ToolInterface`); the operator reads x_T and v_T from it.
``applied_wrench`` is a state output: each periodic update writes the wrench of the next sample time (from
the operator's next state and the tool's motion it sees, which is already the stepped plant's), and an
initialization event the first, so at every sample time it is the law above at that time, as the discrete
plant reads it (tests/test_operator.py). ``progress`` is sigma [m], ``phase`` the index of the route's leg
that holds it.
"""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from vg_drake.human.config import OperatorConfig
from vg_drake.human.imperfections import Imperfections
from vg_drake.human.law import (
    CO_CONTRACTION,
    OPERATOR_SETTINGS,
    OPERATOR_STATE,
    SEEN,
    SIGMA,
    operator_update,
    operator_wrench,
)
from vg_drake.human.motor import fitts_duration
from vg_drake.human.route import LINE, Route
from vg_drake.jit import read_only
from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_V, TOOL_MOTION_SIZE


class HumanOperator(LeafSystem):
    """The seeded operator following a task's route; the law and ports are in the module doc."""

    def __init__(self, route: Route, config: OperatorConfig, *, duration_s: float, time_step: float = 0.001):
        super().__init__()
        config.validate()
        config = config.individual()  # (valid: its traits are the valid medians times positive factors)
        self._route, self._config, self._h = route, config, time_step
        self._imperfections = Imperfections(config.imperfections, config.seed, duration_s + 1.0, time_step)
        self._delay_steps = max(1, round(config.visual_delay_s / time_step))
        start, start_tangent = route.at(0.0)
        # Discrete state: OPERATOR_STATE, then per delayed step a SEEN slot (the seen tool position, the
        # route point and tangent it was compared with), a ring buffer (human/law.py).
        self._history = slice(OPERATOR_STATE.size, OPERATOR_STATE.size + SEEN.size * self._delay_steps)
        self._motor_decay = np.exp(-time_step / config.motor_time_constant_s)
        initial = np.zeros(OPERATOR_STATE.size + SEEN.size * self._delay_steps)
        initial[OPERATOR_STATE.slice("t_hand")] = start_tangent
        initial[CO_CONTRACTION] = 1.0
        seen = SEEN.pack(tool=start, point=start, tangent=[1.0, 0.0, 0.0])
        initial[self._history] = np.tile(seen, self._delay_steps)
        self._state_index = self.DeclareDiscreteState(initial)
        self._next = initial.copy()
        self._next_seen = read_only(self._next)  # (the kernel reads states read-only: vg_drake.jit)
        self._route_arrays, self._imperfection_arrays = route.packed(), self._imperfections.packed()
        self._settings = OPERATOR_SETTINGS.pack(
            time_step=time_step,
            preferred_speed=config.preferred_speed_m_per_s,
            lead=config.lead_m,
            correction_gain=config.correction_gain_per_s,
            correction_limit=config.correction_limit_m,
            motor_decay=self._motor_decay,
            corner_speed_scale=config.corner_acceleration_m_per_s2 * config.motor_time_constant_s,
            corner_acceleration=config.corner_acceleration_m_per_s2,
            steering_time=config.steering_time_s,
            curvature_onset=config.curvature_onset_per_m,
            power_exponent=config.power_law_exponent,
            guidance_decay=np.exp(-time_step / config.guidance_time_s),
            co_contraction_gain=config.co_contraction_gain,
            co_contraction_width=config.co_contraction_width_m,
            co_contraction_decay=np.exp(-time_step / config.co_contraction_time_s),
        )
        self._profile = route.profile()
        self._durations = np.array(
            [
                fitts_duration(
                    leg.length(), leg.width, config.fitts_intercept_s, config.fitts_slope_s_per_bit
                )
                if leg.kind == LINE
                else 0.0
                for leg in route.legs
            ]
        )
        # The wrench the plant's next step applies, written by each update (see _update).
        self._wrench_index = self.DeclareDiscreteState(np.zeros(6))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self._motion_port = self.DeclareVectorInputPort("tool_motion", TOOL_MOTION_SIZE)
        self.DeclareStateOutputPort("applied_wrench", self._wrench_index)
        self.DeclareVectorOutputPort(
            "progress", 1, lambda c, o: o.SetFromVector([self._state(c)[SIGMA]]), {self.xd_ticket()}
        )
        self.DeclareVectorOutputPort(
            "phase",
            1,
            lambda c, o: o.SetFromVector([self._route.leg_index(self._state(c)[SIGMA])]),
            {self.xd_ticket()},
        )

    @property
    def route(self) -> Route:
        return self._route

    @property
    def operator(self) -> OperatorConfig:
        """The person this operator is: the config's :meth:`~OperatorConfig.individual`."""
        return self._config

    def leg_durations(self) -> np.ndarray:
        """Per leg of the route, its line's Fitts duration [s] (0 for a path leg)."""
        return self._durations.copy()

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).value()

    def _wrench(self, state: np.ndarray, t: float, motion: np.ndarray) -> np.ndarray:
        config = self._config
        return operator_wrench(
            state,
            t,
            self._route_arrays,
            self._imperfection_arrays,
            motion[MOTION_P],
            motion[MOTION_V][3:],
            config.hand_stiffness,
            config.hand_damping,
        )

    def _initialize(self, context, discrete_state) -> None:
        discrete_state.set_value(
            self._wrench_index,
            self._wrench(self._state(context), context.get_time(), self._motion_port.Eval(context)),
        )

    def _update(self, context, discrete_state) -> None:
        """The operator's step to the next sample time t', and the wrench at t' (a state output: no Python
        call to read it). The wrench at t' needs the tool's motion at t', which this update already sees:
        the discrete plant steps by an unrestricted update, which Drake applies before the discrete updates
        of the same time, so the tool motion read here is the plant's state at t' (tests/test_station.py
        checks that order)."""
        motion = self._motion_port.Eval(context)
        operator_update(
            self._state(context),
            context.get_time(),
            self._route_arrays,
            self._route.turn_sizes(),
            self._profile,
            self._durations,
            self._imperfection_arrays,
            motion[MOTION_P],
            self._settings,
            self._delay_steps,
            self._next,
        )
        discrete_state.set_value(self._state_index, self._next)
        t_next = next_sample_time(context.get_time(), self._h)
        discrete_state.set_value(self._wrench_index, self._wrench(self._next_seen, t_next, motion))


def next_sample_time(t: float, period: float) -> float:
    """The time of a periodic event's next sample after t (offset 0), computed as Drake's LeafSystem does,
    so that the value is the simulator's next time to the bit."""
    k = math.floor(t / period)
    t_next = (k + 1) * period
    return t_next if t_next > t else (k + 2) * period
