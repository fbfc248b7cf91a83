"""The simulated operator's models, task-free: the route a hand means to take (:class:`Route`, legs over lines
and an :class:`~vg_drake.paths.RbfPath`, each with the width the hand keeps to), the motor-control laws its
intention follows (:mod:`vg_drake.human.motor`: minimum jerk, Fitts' law, the steering law, the power law of
curvature), its seeded imperfections (:class:`Imperfections`), its settings (:class:`OperatorConfig`, the
median of a population from which each seed draws a person: :mod:`vg_drake.human.population`) and the
compiled kernels of its law (:mod:`vg_drake.human.law`), which
:class:`vg_drake.systems.human.HumanOperator` runs; and a person's hand from a gamepad or the keyboard
(:mod:`vg_drake.human.teleop`, :class:`TeleopConfig`), which :class:`vg_drake.systems.interactive_hand.
TeleopHand` runs."""

from vg_drake.human.config import OperatorConfig
from vg_drake.human.imperfections import Imperfections, ImperfectionSettings
from vg_drake.human.route import Leg, Route
from vg_drake.human.teleop import TeleopConfig

__all__ = ["ImperfectionSettings", "Imperfections", "Leg", "OperatorConfig", "Route", "TeleopConfig"]
