"""A person's hand at the Meshcat page, in place of the simulated operator.

:class:`TeleopHand` (the default of ``vg-drake buzzwire --interactive``): the person pushes the tool with a
gamepad's sticks or the keyboard (:mod:`vg_drake.human.teleop`: the force, its gain, ceiling and lag), in
the task's frame; its ``applied_wrench`` is that force ``[0; F]`` at T in W.

:class:`InteractiveHand` / :class:`SliderHand` (``--hand sliders``, and the cell's ``--interactive``): three
sliders set the hand's offset from where the ring started, and the same impedance as the simulated
operator's acts between that hand and the ring. Law: ``F = K_h (p_0 + offset - x_T) - B_h v_T`` [N];
``offset`` is read from the sliders "hand x [m]", "hand y [m]", "hand z [m]" (+-``span_m``, default 0.5 m,
1 mm steps) whenever the output is evaluated.

.. pydrake_system::

    name: InteractiveHand (TeleopHand alike)
    input_ports:
    - tool_motion
    output_ports:
    - applied_wrench

``tool_motion`` is the station's packed tool motion (see :class:`HumanOperator`).
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from vg_drake.human.teleop import (
    KEYS,
    KeyHold,
    TeleopConfig,
    gamepad_force,
    key_button,
    key_force,
    lagged,
    limit_force,
)
from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_V, TOOL_MOTION_SIZE

SLIDERS = ("hand x [m]", "hand y [m]", "hand z [m]")
SLIDER_SPAN_M = 0.5  # the sliders' range, +- [m]: the arm's reach around the task


class SliderHand:
    """The sliders and the impedance of the module doc, without a system: ``wrench(p_T, v_T)`` is the hand's
    wrench on the tool ``[0; F]`` at T in W. :class:`InteractiveHand` is this as a LeafSystem; on a real
    cell the controller adds it to the F/T reading (`vg-drake controller --interactive
    --allow-slider-hand`)."""

    def __init__(
        self,
        meshcat,
        p_start_W: np.ndarray,
        *,
        stiffness: float = 300.0,
        damping: float = 15.0,
        span_m: float = SLIDER_SPAN_M,
    ):
        if not (np.isfinite(stiffness) and stiffness > 0 and np.isfinite(damping) and damping >= 0):
            raise ValueError(f"stiffness must be > 0 and damping >= 0, got {stiffness!r} and {damping!r}")
        if not (np.isfinite(span_m) and span_m > 0):
            raise ValueError(f"span_m must be a positive number [m], got {span_m!r}")
        self._meshcat, self._p_start = meshcat, np.asarray(p_start_W, dtype=float)
        self._stiffness, self._damping = stiffness, damping
        for name in SLIDERS:
            meshcat.AddSlider(name, -span_m, span_m, 0.001, 0.0)

    def target(self) -> np.ndarray:
        """Where the sliders put the hand [m]."""
        return self._p_start + np.array([self._meshcat.GetSliderValue(name) for name in SLIDERS])

    def wrench(self, p_T: np.ndarray, v_T: np.ndarray) -> np.ndarray:
        force = self._stiffness * (self.target() - p_T) - self._damping * v_T
        return np.concatenate([(0.0, 0.0, 0.0), force])


class InteractiveHand(LeafSystem):
    """The hand of a person at the Meshcat page (see the module doc)."""

    def __init__(self, meshcat, p_start_W: np.ndarray, *, stiffness: float = 300.0, damping: float = 15.0):
        super().__init__()
        self._hand = SliderHand(meshcat, p_start_W, stiffness=stiffness, damping=damping)
        self._motion = self.DeclareVectorInputPort("tool_motion", TOOL_MOTION_SIZE)
        self.DeclareVectorOutputPort("applied_wrench", 6, self._calc)

    def target(self) -> np.ndarray:
        """Where the sliders put the hand [m]."""
        return self._hand.target()

    def _calc(self, context, output) -> None:
        motion = self._motion.Eval(context)
        output.SetFromVector(self._hand.wrench(motion[MOTION_P], motion[MOTION_V][3:]))


class TeleopHand(LeafSystem):
    """A person's hand from a gamepad or the keyboard at the Meshcat page (:mod:`vg_drake.human.teleop`):
    every ``poll_period_s`` it reads the page's gamepad and its key buttons, and its ``applied_wrench`` (a
    state output) is the force they ask for in the task's frame, expressed in W, lagged and limited. The key
    buttons (each bound to its key) are "push +x (D)", "push -x (A)", "push +y (W)", "push -y (S)", "push +z
    (E)", "push -z (Q)". ``R_W_task`` [3x3] is the task frame's orientation in W (the axes the person pushes
    along)."""

    def __init__(self, meshcat, R_W_task, config: TeleopConfig | None = None):
        super().__init__()
        self._config = config = config if config is not None else TeleopConfig()
        config.validate()
        R = np.asarray(R_W_task, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9):
            raise ValueError(f"R_W_task must be a 3x3 rotation matrix, got {R_W_task!r}")
        self._meshcat, self._R = meshcat, R
        self._keys = [(key_button(code, axis, sign), KeyHold(config)) for code, axis, sign in KEYS]
        for (name, _), (code, _, _) in zip(self._keys, KEYS, strict=True):
            meshcat.AddButton(name, code)
        self.device = "none"  # the input the person used last: "gamepad", "keyboard" or "none"
        self.DeclareVectorInputPort("tool_motion", TOOL_MOTION_SIZE)
        state = self.DeclareDiscreteState(np.zeros(6))
        self.DeclareStateOutputPort("applied_wrench", state)
        self.DeclarePeriodicDiscreteUpdateEvent(config.poll_period_s, 0.0, self._poll)

    def task_force(self, t: float) -> np.ndarray:
        """The force [N] the devices ask for now, in the task frame (before the lag), limited."""
        held = [hold.update(self._meshcat.GetButtonClicks(name), t) for name, hold in self._keys]
        gamepad = self._meshcat.GetGamepad()
        stick = gamepad_force(gamepad.axes, self._config) if gamepad.index is not None else np.zeros(3)
        keys = key_force(held, self._config)
        if np.any(stick):
            self.device = "gamepad"
        elif np.any(keys):
            self.device = "keyboard"
        return limit_force(stick + keys, self._config.max_force_N)

    def _poll(self, context, discrete_state) -> None:
        target_W = self._R @ self.task_force(context.get_time())
        force_W = context.get_discrete_state(0).value()[3:]
        config = self._config
        wrench = np.zeros(6)
        wrench[3:] = lagged(force_W, target_W, config.poll_period_s, config.force_time_constant_s)
        discrete_state.set_value(0, wrench)
