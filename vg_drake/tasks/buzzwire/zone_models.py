"""Linear models of the Buzz-Wire zones: the virtual robot with each zone's command
(:func:`vg_drake.analysis.subsystems.zone_models` at a pose in each zone)."""

import numpy as np
from pydrake.math import RigidTransform

from vg_drake.analysis.linearize import LinearModel
from vg_drake.analysis.subsystems import zone_models
from vg_drake.guides.policy import ProxyState
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup
from vg_drake.tasks.buzzwire.zones import Zone


def buzzwire_zone_models(scenario: BuzzWireScenario, time_step: float = 0.0) -> dict[str, LinearModel]:
    """The virtual robot (velocity level with the force filter, as Buzz-Wire runs it; continuous or sampled
    at ``time_step``) linearised with each zone's command of ``scenario``'s policy, at a pose in that zone:
    "A" at the operator's start, "B" halfway from p_A to p_0, "C" at the wire's middle (the on-wire guide
    of the scenario's mode; in proxy mode the proxy held there: its own dynamics are
    :func:`~vg_drake.analysis.subsystems.path_proxy_model`'s). Each pose is reached by inverse kinematics
    from the scenario's start."""
    setup = buzzwire_setup(scenario)
    policy, path = setup.policy, setup.path
    middle = path.point(path.length / 2)
    poses = {
        Zone.A: RigidTransform(policy.R_0, setup.p_start),
        Zone.B: RigidTransform(policy.R_0, 0.5 * (policy.p_A + policy.p_0)),
        Zone.C: middle.X_WP,
    }
    proxy = ProxyState(middle.X_WP, np.zeros(6), np.zeros(6), path.length / 2)
    return zone_models(policy, scenario.arm, poses, setup.q0, time_step, path.length / 2, proxy)
