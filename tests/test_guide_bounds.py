"""The two bounds a guide command may add to the paper's law: ``force_limit`` (the admitted wrench per task
axis) and ``path_speed_limit`` (the tool's own path rate held to Eq. 42), against their closed forms, with
J and J^# from Drake's plant and numpy; and the simulated operator's corner speed bound."""

import math

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from vg_drake.guides.command import AxisBounds, AxisGains, GuideCommand, PathSpeedLimit
from vg_drake.guides.library import path_tangent_guide
from vg_drake.guides.packing import pack_command, unpack_command
from vg_drake.human.route import Leg, Route, corner_speed_bound
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot import models
from vg_drake.robot.speed_bounds import path_speed_bound
from vg_drake.systems.virtual_robot import VirtualRobotConfig
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup

from .conftest import lwr4_jacobian, simulate_virtual_robot

Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
D, K = 20.0, 2000.0  # N s/m, N/m
R_P = RotationMatrix.MakeZRotation(np.radians(30.0))
LAW = {"wrench_frame": "world", "joint_acceleration_limit": [np.inf] * 7}


def command(**kwargs) -> GuideCommand:
    return GuideCommand(
        X_WD=models.tool_pose("lwr4", Q0),
        R_WK_translation=R_P,
        mass=AxisGains(D / 400.0, 0.005),
        damping=AxisGains(D, 2.0),
        stiffness=kwargs.pop("stiffness", AxisGains(K, 50.0)),
        **kwargs,
    )


def task_displacements(result) -> np.ndarray:
    """The virtual tool's displacement from its start in the task frame R_P, per sample [m]."""
    start = models.tool_pose("lwr4", Q0).translation()
    return np.array([R_P.matrix().T @ (X.translation() - start) for X in result.poses])


def test_force_limit_bounds_the_admitted_force_per_task_axis():
    """K = 2000 N/m, a 40 N push along task y and 5 N along task x, the limit 3 N on task y and z (none on x):
    along y the tool settles at 3 N / K (1.5 mm, not the 20 mm of the paper's law), following
    3 N / K (1 - exp(-K t / D)); along x at 5 N / K as without the limit. Within 1 % of each."""
    push = R_P.matrix() @ np.array([5.0, 40.0, 0.0])
    limited = command(force_limit=AxisBounds(translational=[np.inf, 3.0, 3.0], rotational=np.inf))
    config = VirtualRobotConfig(level="velocity", time_step=0.0, **LAW)
    result = simulate_virtual_robot(config, limited, np.r_[0, 0, 0, push], 0.08, q0=Q0)
    e = task_displacements(result)
    t = result.times
    np.testing.assert_allclose(e[:, 1], 3.0 / K * (1 - np.exp(-K * t / D)), atol=0.01 * 3.0 / K)
    np.testing.assert_allclose(e[:, 0], 5.0 / K * (1 - np.exp(-K * t / D)), atol=0.01 * 5.0 / K)
    assert np.max(np.abs(e[:, 2])) < 0.01 * 3.0 / K


@pytest.mark.parametrize("level", ["velocity", "acceleration"])
def test_within_its_force_limit_a_command_is_the_papers_law_to_the_bit(level):
    """A push within the limit on every axis: the same desired states as the command without a limit."""
    push = np.r_[0.1, 0.0, -0.05, R_P.matrix() @ np.array([2.0, -2.5, 1.0])]
    config = VirtualRobotConfig(level=level, time_step=0.001, **LAW)
    runs = [
        simulate_virtual_robot(config, guide, push, 0.1, q0=Q0).states
        for guide in (command(), command(force_limit=AxisBounds(translational=3.0, rotational=0.2)))
    ]
    np.testing.assert_array_equal(runs[0], runs[1])


# A path through the tool's start whose tangent is task x and whose frame turns about W z at 2 rad/m.
J_S = np.r_[0.0, 0.0, 2.0, R_P.matrix()[:, 0]]


def path_rates(result, h=0.001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per logged step: the commanded tool twist J qdot (Drake's J), its path rate along J_S, and numpy's
    pseudo-inverse of Drake's J (for Eq. 42's joint bound), at the q the step started from (the desired
    state holds the stepped q, ``q + h qdot``)."""
    n = 7
    twists, rates, pinvs = [], [], []
    for column in result.states.T:
        q, qdot = column[:n] - h * column[n:], column[n:]
        J = lwr4_jacobian(q)
        V = J @ qdot
        twists.append(V)
        rates.append(J_S[3:] @ V[3:] / (J_S[3:] @ J_S[3:]))
        pinvs.append(np.linalg.pinv(J))
    return np.array(twists), np.array(rates), pinvs


@pytest.mark.parametrize(
    "speeds, binding",
    [((0.05, math.inf, math.inf), "task"), ((math.inf, math.inf, 0.3), "joints")],
    ids=["linear bound", "joint bound"],
)
def test_path_speed_limit_holds_the_path_rate_to_eq_42(speeds, binding):
    """No spring on positions, a 10 N push along the path (0.5 m/s unbounded) and 2 N across it: the
    commanded path rate sits on Eq. 42's bound, ``min(v_max / |p'|, min_i qdot_max_i / |(J^# J_s)_i|)``,
    computed here with numpy's pinv of Drake's J (within 1e-6 relative), and the motion across the path
    is the paper's law's (2 N / D = 0.1 m/s, within 1e-9 m/s)."""
    limit = PathSpeedLimit(J_S, *speeds)
    free = command(stiffness=AxisGains(0.0, 50.0), path_speed_limit=limit)
    push = R_P.matrix() @ np.array([10.0, 2.0, 0.0])
    config = VirtualRobotConfig(level="velocity", time_step=0.001, **LAW)
    result = simulate_virtual_robot(config, free, np.r_[0, 0, 0, push], 0.05, q0=Q0)
    twists, rates, pinvs = path_rates(result)
    expected = np.array(
        [path_speed_bound(J_S, speeds[0], speeds[1], J_pinv, np.full(7, speeds[2])) for J_pinv in pinvs]
    )
    moving = slice(1, None)  # (the first logged step is the initial state)
    np.testing.assert_allclose(rates[moving], expected[moving], rtol=1e-6)
    across = twists[moving, 3:] @ R_P.matrix()[:, 1]
    np.testing.assert_allclose(across, 2.0 / D, atol=1e-9)
    if binding == "task":
        np.testing.assert_allclose(rates[moving], 0.05, rtol=1e-6)
    else:
        assert np.all(expected[moving] < 0.5 / (1 + 1e-3))  # the joints bind, below the unbounded 0.5 m/s
        assert np.max(np.abs(pinvs[-1] @ J_S * rates[-1])) == pytest.approx(0.3, rel=1e-6)


def test_path_speed_limit_at_the_acceleration_level():
    """The acceleration level cuts the acceleration so that the twist one step ahead keeps the bound: the
    path rate reaches 0.05 m/s and stays within 0.1 % of it (the step's prediction is first order)."""
    limit = PathSpeedLimit(J_S, 0.05)
    free = command(stiffness=AxisGains(0.0, 50.0), path_speed_limit=limit)
    push = R_P.matrix() @ np.array([10.0, 0.0, 0.0])
    config = VirtualRobotConfig(level="acceleration", time_step=0.001, **LAW)
    result = simulate_virtual_robot(config, free, np.r_[0, 0, 0, push], 0.3, q0=Q0)
    _, rates, _ = path_rates(result)
    assert np.all(rates <= 0.05 * (1 + 1e-3))
    assert rates[-1] == pytest.approx(0.05, rel=1e-3)


def test_the_library_s_path_tangent_guide_takes_both_bounds():
    """path_tangent_guide with both bounds, pushed 30 N along its tangent and 30 N across: the tool runs
    along the tangent at the 0.05 m/s bound (1e-6) and settles across it at 3 N / K (1 %), as the command's
    fields say; without them the same push drives it at 1.5 m/s along and to 15 mm across."""
    X0 = models.tool_pose("lwr4", Q0)
    tangent = R_P.matrix()[:, 0]
    guide = path_tangent_guide(
        X0,
        tangent,
        stiffness=AxisGains(K, 50.0),
        damping=AxisGains(D, 2.0),
        mass=AxisGains(D / 400.0, 0.005),
        force_limit=AxisBounds(translational=[np.inf, 3.0, 3.0], rotational=np.inf),
        path_speed_limit=PathSpeedLimit(np.r_[0.0, 0.0, 0.0, tangent], 0.05),
    )
    push = R_P.matrix() @ np.array([30.0, 30.0, 0.0])
    config = VirtualRobotConfig(level="velocity", time_step=0.001, **LAW)
    result = simulate_virtual_robot(config, guide, np.r_[0, 0, 0, push], 0.1, q0=Q0)
    _, rates, _ = path_rates(result)
    np.testing.assert_allclose(rates[1:], 0.05, rtol=1e-6)
    across = task_displacements(result)[-1, 1]
    assert across == pytest.approx(3.0 / K, rel=0.01)


def test_the_bounds_survive_packing():
    """pack_command and unpack_command keep both bounds (and their absence)."""
    both = command(
        force_limit=AxisBounds(translational=[np.inf, 3.0, 3.0], rotational=np.inf),
        path_speed_limit=PathSpeedLimit(J_S, 0.25, 2.0, 1.0),
    )
    back = unpack_command(pack_command(both))
    np.testing.assert_array_equal(back.force_limit.vector(), both.force_limit.vector())
    np.testing.assert_array_equal(back.path_speed_limit.J_s, J_S)
    np.testing.assert_array_equal(back.path_speed_limit.speeds(), [0.25, 2.0, 1.0])
    plain = unpack_command(pack_command(command()))
    assert plain.force_limit is None and plain.path_speed_limit is None


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: PathSpeedLimit(np.r_[0, 0, 1.0, 0, 0, 0], 0.1), "p' not zero"),
        (lambda: PathSpeedLimit(np.r_[0, 0, 0, 1.0, np.nan, 0], 0.1), "J_s must be six finite"),
        (lambda: PathSpeedLimit(J_S, 0.0), "linear_speed_max must be positive"),
        (lambda: PathSpeedLimit(J_S, 0.1, joint_speed_max=float("nan")), "joint_speed_max must be positive"),
        (lambda: command(force_limit=AxisBounds(translational=0.0, rotational=1.0)), "force_limit must be"),
        (lambda: command(path_speed_limit=(J_S, 0.1)), "path_speed_limit must be a PathSpeedLimit"),
    ],
)
def test_bad_bounds_are_refused_naming_them(make, message):
    with pytest.raises(ValueError, match=message):
        make()


@pytest.mark.parametrize(
    "setting, value, message",
    [
        ("on_wire_force_limit_N", 0.0, "zones.on_wire_force_limit_N must be positive"),
        ("on_wire_force_limit_N", 20.0, "past its 6.5 mm clearance"),
        ("on_wire_torque_limit_N_m", float("nan"), "zones.on_wire_torque_limit_N_m must be positive"),
        ("on_wire_path_speed_limit", "yes", "zones.on_wire_path_speed_limit must be true or false"),
    ],
)
def test_bad_on_wire_bounds_are_refused_naming_them(setting, value, message):
    scenario = load_scenario()
    setattr(scenario.zones, setting, value)
    with pytest.raises(ValueError, match=message):
        scenario.validate()


def test_infinite_on_wire_limits_are_the_papers_law():
    scenario = load_scenario()
    scenario.zones.on_wire_force_limit_N = scenario.zones.on_wire_torque_limit_N_m = math.inf
    scenario.validate()
    assert buzzwire_setup(scenario).policy.templates()["on-wire proxy"].force_limit is None


# -- the operator's corners -------------------------------------------------------------------------------


def test_corner_speed_bound_is_its_closed_form():
    """Corners of 90 and 180 degrees and a straight join (turn sizes 2 sin(theta / 2) = sqrt 2, 2, 0):
    v_c = a tau / (2 sin(theta / 2)) at each (a tau / sqrt(2), a tau / 2, none), sqrt(v_c^2 + 2 a d) at a
    distance d on either side. A route's turn sizes: a reversal between path legs is 2, a straight join 0,
    and every corner next to a line leg is a stop, 2 (a minimum-jerk reach ends at rest)."""
    a, tau = 4.0, 0.04
    starts = np.array([0.0, 0.1, 0.2, 0.25, 0.3])
    turns = np.array([math.sqrt(2), 2.0, 0.0, 0.0])

    def bound(sigma):
        return corner_speed_bound(sigma, starts, turns, a * tau, a)

    v_90, v_180 = a * tau / math.sqrt(2), a * tau / 2
    assert bound(0.1) == pytest.approx(v_90, rel=1e-6)
    assert bound(0.1 - 0.004) == pytest.approx(math.sqrt(v_90**2 + 2 * a * 0.004))
    assert bound(0.1 + 0.004) == pytest.approx(math.sqrt(v_90**2 + 2 * a * 0.004))
    assert bound(0.2) == pytest.approx(v_180, rel=1e-6)
    assert bound(0.27) == math.inf  # the straight join bounds nothing
    lines = Route(
        [
            Leg.line("out", [0, 0, 0], [0.1, 0, 0]),
            Leg.line("up", [0.1, 0, 0], [0.1, 0.1, 0]),
            Leg.line("on", [0.1, 0.1, 0], [0.1, 0.2, 0]),
        ]
    )
    np.testing.assert_allclose(lines.turn_sizes(), [2.0, 2.0, 0.0])
    path = RbfPath.through_waypoints([[0, 0, 0], [0.1, 0.02, 0], [0.2, 0, 0]], [0, 0, 1])
    half = path.length / 2
    legs = [Leg.along_path("a", 0, half), Leg.along_path("b", half, path.length)]
    along = Route([*legs, Leg.along_path("back", path.length, 0.0)], path)
    np.testing.assert_allclose(along.turn_sizes(), [0.0, 2.0, 0.0], atol=1e-6)


def test_an_operator_slows_into_the_wire_end_and_stops_at_p_A():
    """On the Buzz-Wire route the wire's end reverses the route: at a_c = 3 m/s^2 and tau_m = 40 ms its
    speed is a_c tau_m / 2 = 0.06 m/s. A 0.4 m/s operator's intended point (its recorded route length sigma,
    every 10 ms) moves near the wire's end no faster than the bound allows over each 10 ms (the largest
    bound over the sigma it covered) and slows below 0.07 m/s there; at p_A, between two minimum-jerk
    reaches, it stops (below 1 mm/s)."""
    scenario = load_scenario(guides="proxy", duration_s=4.5)
    scenario.operator.preferred_speed_m_per_s = 0.4
    setup = buzzwire_setup(scenario)
    operator, route = scenario.operator, setup.route
    turns = route.turn_sizes()
    a_c = operator.corner_acceleration_m_per_s2
    scale = a_c * operator.motor_time_constant_s
    assert turns[2] == pytest.approx(2.0) and scale / turns[2] == pytest.approx(0.06)
    starts = np.array([0.0, *np.cumsum([leg.length() for leg in route.legs])])
    _, record, _ = run_buzzwire(scenario)
    sigma, t = record["progress"], record["t"]
    rates = np.diff(sigma) / np.diff(t)
    near = (sigma[1:] > starts[3] - 0.02) & (sigma[:-1] < starts[3] + 0.02)
    assert near.sum() >= 5
    for k in np.flatnonzero(near):
        covered = np.linspace(sigma[k], sigma[k + 1], 50)
        allowed = max(corner_speed_bound(s, starts, turns, scale, a_c) for s in covered)
        assert rates[k] <= allowed + 1e-9
    assert rates[near].min() < 0.07
    at_p_A = (sigma[1:] > starts[1] - 0.005) & (sigma[:-1] < starts[1] + 0.005)
    assert at_p_A.sum() >= 3 and rates[at_p_A].min() < 0.001
