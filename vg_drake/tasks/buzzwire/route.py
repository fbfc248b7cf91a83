"""The Buzz-Wire operator's route (:func:`buzzwire_route`): from the start to p_A, along the line to p_0,
along the wire to its end and back, back to p_A, home; the operator's law and imperfections are the
framework's (:mod:`vg_drake.human`)."""

import numpy as np

from vg_drake.human.route import Leg, Route
from vg_drake.paths.rbf_path import RbfPath

PHASES = ("reach", "insert", "forward", "back", "remove", "retreat")


def buzzwire_route(path: RbfPath, p_start: np.ndarray, p_A: np.ndarray, width_m: float) -> Route:
    """The ring centre's intended route over the wire ``path``, from ``p_start`` through ``p_A`` [m] (the
    legs are named as :data:`PHASES`). ``width_m`` is the tunnel the ring's centre steers through along the
    wire, twice the clearance (the wire's diameter less the ring's), and the target of the insertion onto
    its end; p_A and the start are points in free space (:data:`~vg_drake.human.route.TARGET_WIDTH_M`)."""
    p_0 = path.point(0.0).X_WP.translation()
    reach, insert, forward, back, remove, retreat = PHASES
    return Route(
        [
            Leg.line(reach, p_start, p_A),
            Leg.line(insert, p_A, p_0, width=width_m),
            Leg.along_path(forward, 0.0, path.length, width=width_m),
            Leg.along_path(back, path.length, 0.0, width=width_m),
            Leg.line(remove, p_0, p_A),
            Leg.line(retreat, p_A, p_start),
        ],
        path,
    )
