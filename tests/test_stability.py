"""The sampled-stability check of guides: analytic limits, the virtual robot's own sampled response on both
sides of the limit, and the refusal of unstable guides with the largest stable value."""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.guides.library import plane_wall
from vg_drake.guides.stability import (
    UnstableGuideError,
    check_sampled_stability,
    largest_stable_stiffness,
    spectral_radius,
)
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig
from vg_drake.tasks.buzzwire.diagram import make_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

Q0 = np.array([0.1, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])
H = 0.001


def test_largest_stable_stiffness_is_the_analytic_limit():
    """Velocity level: 2 D / h; acceleration level (semi-implicit Euler, Jury's criterion):
    (4 - 2 h D / M) M / h^2; the spectral radius crosses 1 there."""
    M, D = 0.05, 20.0
    assert largest_stable_stiffness("velocity", M, D, H) == pytest.approx(2 * D / H, rel=1e-12)
    limit = (4 - 2 * H * D / M) * M / H**2
    assert largest_stable_stiffness("acceleration", M, D, H) == pytest.approx(limit, rel=1e-9)
    for level, K in (("velocity", 2 * D / H), ("acceleration", limit)):
        assert spectral_radius(level, M, D, 0.999 * K, H) < 1.0 < spectral_radius(level, M, D, 1.001 * K, H)


@pytest.mark.parametrize("factor, grows", [(0.98, False), (1.02, True)])
def test_the_virtual_robot_diverges_exactly_beyond_the_limit(factor, grows):
    """The 1 kHz velocity-level robot pulled by a spring of factor x 2 D / h towards a pose 0.1 mm away (with
    allow_unstable_gains, and no acceleration bound to slow the divergence): below the limit the error
    shrinks over 60 ticks, above it it grows."""
    D = 20.0
    X0 = tool_pose("lwr4", Q0)
    target = RigidTransform(X0.rotation(), X0.translation() + np.array([1e-4, 0.0, 0.0]))
    command = GuideCommand(
        X_WD=target, damping=AxisGains(D, 2.0), stiffness=AxisGains(factor * 2 * D / H, 0.0)
    )
    robot = AdmittanceVirtualRobot(
        VirtualRobotConfig(
            wrench_frame="world", allow_unstable_gains=True, joint_acceleration_limit=[np.inf] * 7
        ),
        q0=Q0,
        command=command,
    )
    context = robot.CreateDefaultContext()
    robot.GetInputPort("measured_wrench").FixValue(context, np.zeros(6))
    for _ in range(60):
        context.SetDiscreteState(robot.EvalUniquePeriodicDiscreteUpdate(context))
    error = np.linalg.norm(robot.GetOutputPort("X_WV").Eval(context).translation() - target.translation())
    assert (error > 1e-4) == grows
    assert error > 2e-4 if grows else error < 0.5e-4


def test_an_unstable_guide_is_refused_at_construction_naming_the_gain_and_the_limit():
    """K = 2e9 N/m with D = 20 N s/m at 1 kHz: refused, with the largest stable value 40000 N/m; a wall
    region's stiffness adds to the spring's (2000 + 1e6 N/m); continuous time and allow_unstable_gains
    accept it."""
    X0 = tool_pose("lwr4", Q0)
    stiff = GuideCommand(X_WD=X0, stiffness=AxisGains(2e9, 50.0))
    with pytest.raises(
        UnstableGuideError, match=r"2e\+09 N/m on the translational axes.*largest stable value is 40000 N/m"
    ):
        AdmittanceVirtualRobot(VirtualRobotConfig(), q0=Q0, command=stiff)
    wall = plane_wall(X0.translation(), np.array([0.0, 0.0, 1.0]), stiffness=1e6)
    with pytest.raises(UnstableGuideError, match=r"1.002e\+06 N/m"):
        check_sampled_stability(GuideCommand(X_WD=X0, regions=(wall,)), "velocity", H)
    AdmittanceVirtualRobot(VirtualRobotConfig(time_step=0.0), q0=Q0, command=stiff)
    AdmittanceVirtualRobot(VirtualRobotConfig(allow_unstable_gains=True), q0=Q0, command=stiff)


def test_a_buzzwire_scenario_with_an_unstable_zone_guide_is_refused():
    """The zone templates are checked when the Buzz-Wire diagram is built (the selector sends them packed)."""
    scenario = load_scenario(duration_s=0.1)
    scenario.zones.wall_stiffness = 2e9
    with pytest.raises(UnstableGuideError, match="largest stable value"):
        make_buzzwire(scenario)
