"""Fig. 1 without guides: a scripted hand drives the virtual robot, which drives the stiff arm."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vg_drake.diagrams.admittance_loop import make_admittance_loop, make_scripted_wrench
from vg_drake.diagrams.station import StationConfig
from vg_drake.guides.command import AxisGains, GuideCommand
from vg_drake.robot.models import tool_pose
from vg_drake.systems.virtual_robot import VirtualRobotConfig

# Push 4 N along -W x (towards the base, away from the stretched singularity), then 4 N along W y,
# then let go; free translation with D = 20 N s/m.
TIMES = [0.0, 0.2, 1.0, 1.2, 2.0, 2.2, 3.0]
PUSH = np.array(
    [[0, 0, 0, f_x, f_y, 0] for f_x, f_y in [(0, 0), (-4, 0), (-4, 0), (0, 4), (0, 4), (0, 0), (0, 0)]],
    dtype=float,
)


def free_motion_command(arm: str, q0) -> GuideCommand:
    return GuideCommand(X_WD=tool_pose(arm, q0), stiffness=AxisGains(0.0, 50.0))


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_real_tool_follows_virtual_tool(level):
    """Throughout a 3 s push the arm's tool stays within 1 mm of the virtual tool, and moves far more."""
    station_config = StationConfig()
    diagram = make_admittance_loop(
        make_scripted_wrench(TIMES, PUSH),
        command=free_motion_command("lwr4", station_config.q0),
        station_config=station_config,
        robot_config=VirtualRobotConfig(level=level),
    )
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    start = diagram.GetOutputPort("X_WT").Eval(context).translation().copy()
    worst, travelled = 0.0, 0.0
    for t in np.arange(0.01, 3.0, 0.01):
        simulator.AdvanceTo(t)
        p_T = diagram.GetOutputPort("X_WT").Eval(context).translation()
        p_V = diagram.GetOutputPort("X_WV").Eval(context).translation()
        worst = max(worst, np.linalg.norm(p_T - p_V))
        travelled = max(travelled, np.linalg.norm(p_T - start))
        if np.isclose(t, 0.9) or np.isclose(t, 1.9):
            # Mid-push, the hand force reaches the law only through the simulated sensor, and the
            # virtual tool moves at F / D = 0.2 m/s along the push (within 1 %).
            V_WV = diagram.GetOutputPort("V_WV").Eval(context)
            expected = PUSH[2, 3:] / 20.0 if t < 1.5 else PUSH[4, 3:] / 20.0
            np.testing.assert_allclose(V_WV[3:], expected, atol=0.002)
    assert worst < 1e-3
    assert travelled > 0.2  # 4 N / 20 N s/m = 0.2 m/s for about 2 s


def test_loop_rejects_mismatched_arms():
    """The virtual robot's kinematic model must be the station's arm."""
    with pytest.raises(ValueError, match=r"robot_config.arm 'iiwa14' must equal station_config.arm 'lwr4'"):
        make_admittance_loop(make_scripted_wrench(TIMES, PUSH), robot_config=VirtualRobotConfig(arm="iiwa14"))


@pytest.mark.parametrize(
    "times, wrenches, message",
    [
        ([0.0], np.zeros((1, 6)), "times_s must be at least two increasing times"),
        ([0.0, 0.0], np.zeros((2, 6)), "times_s must be at least two increasing times"),
        (
            [0.0, 1.0],
            np.zeros((2, 3)),
            r"wrenches_W must be 2 rows of six finite numbers, got shape \(2, 3\)",
        ),
    ],
)
def test_bad_scripted_wrench_is_rejected(times, wrenches, message):
    """Bad scripts raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=message):
        make_scripted_wrench(times, wrenches)
