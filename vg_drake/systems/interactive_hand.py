"""A hand a person moves from Meshcat: three sliders set the hand's offset from where the ring started, and
the same impedance as the simulated operator's acts between that hand and the ring.

Law: ``F = K_h (p_0 + offset - x_T) - B_h v_T`` [N], the wrench on the tool ``[0; F]`` at T in W; ``offset``
is read from the sliders "hand x [m]", "hand y [m]", "hand z [m]" (+-0.3 m, 1 mm steps) whenever the output
is evaluated.

.. pydrake_system::

    name: InteractiveHand
    input_ports:
    - tool_motion
    output_ports:
    - applied_wrench

``tool_motion`` is the station's packed tool motion (see :class:`HumanOperator`).
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from vg_drake.systems.tool_kinematics import MOTION_P, MOTION_V, TOOL_MOTION_SIZE

SLIDERS = ("hand x [m]", "hand y [m]", "hand z [m]")


class SliderHand:
    """The sliders and the impedance of the module doc, without a system: ``wrench(p_T, v_T)`` is the hand's
    wrench on the tool ``[0; F]`` at T in W. :class:`InteractiveHand` is this as a LeafSystem; on a real
    cell the controller adds it to the F/T reading (`vg-drake controller --interactive
    --allow-slider-hand`)."""

    def __init__(self, meshcat, p_start_W: np.ndarray, *, stiffness: float = 300.0, damping: float = 15.0):
        if not (np.isfinite(stiffness) and stiffness > 0 and np.isfinite(damping) and damping >= 0):
            raise ValueError(f"stiffness must be > 0 and damping >= 0, got {stiffness!r} and {damping!r}")
        self._meshcat, self._p_start = meshcat, np.asarray(p_start_W, dtype=float)
        self._stiffness, self._damping = stiffness, damping
        for name in SLIDERS:
            meshcat.AddSlider(name, -0.3, 0.3, 0.001, 0.0)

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
