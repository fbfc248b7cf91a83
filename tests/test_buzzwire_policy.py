"""The Buzz-Wire zones and guides (paper Sec. 4): the zone sequence and its hysteresis, each zone's command,
and the GuideSelector system that tracks the zone and blends its commands."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from vg_drake.guides.deadzone import stiffness_term
from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.systems.guide_selector import GuideSelector
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.zones import BuzzWirePolicy, ProxyState, Zone

SCENARIO = load_scenario()
PATH = SCENARIO.wire.make_path()
Q_OPT = tool_pose_configuration("lwr4", PATH.point(PATH.length / 2).X_WP)


def policy(guides="admittance"):
    return BuzzWirePolicy(replace(SCENARIO, guides=guides), PATH, Q_OPT)


def ring_route(policy):
    """A ring trajectory: from 10 cm above p_A down to p_A, along t_0 onto the wire, 10 cm along the wire,
    back to the start, off it and up again (positions, 1 mm apart)."""
    p_A, p_0 = policy.p_A, policy.p_0
    above = p_A + np.array([0.0, 0.0, 0.1])
    legs = [np.linspace(above, p_A, 100), np.linspace(p_A, p_0, 20)]
    s = np.linspace(0.0, 0.1, 100)
    on_wire = PATH.positions(s)
    legs += [on_wire, on_wire[::-1], np.linspace(p_0, p_A, 20), np.linspace(p_A, above, 100)]
    return np.concatenate(legs)


def test_zone_sequence_is_a_b_c_b_a():
    """Along the route the zones run A, B, C, B, A and nothing else."""
    rule = policy()
    zone, visited = Zone.A, [Zone.A]
    for p in ring_route(rule):
        zone = rule.next_zone(zone, p)
        if zone != visited[-1]:
            visited.append(zone)
    assert visited == [Zone.A, Zone.B, Zone.C, Zone.B, Zone.A]


def test_hovering_at_a_boundary_does_not_chatter():
    """A ring oscillating +-2 mm (less than the 3 mm hysteresis) about the zone-B radius switches once."""
    rule = policy()
    direction = np.array([0.0, 0.0, 1.0])
    zone, switches = Zone.A, 0
    for phase in np.linspace(0, 20 * np.pi, 2000):
        radius = SCENARIO.zones.approach_distance_m - 0.003 + 0.002 * np.sin(phase)
        next_zone = rule.next_zone(zone, rule.p_0 + radius * direction)
        switches += next_zone != zone
        zone = next_zone
    assert switches == 1 and zone == Zone.B


def ring_at(rule, measure: str, value: float) -> np.ndarray:
    """The ring at ``value`` [m] of one zone measure: ``"distance"`` from p_0 (above it, along W z) or
    ``"along"`` t_0 from p_0 (on the line through p_0 and p_A)."""
    direction = np.array([0.0, 0.0, 1.0]) if measure == "distance" else rule.t_0
    return rule.p_0 + value * direction


@pytest.mark.parametrize(
    "measure, start, crossed, boundary, before, after",
    [
        ("distance", 0.030, 0.014, 0.020, Zone.A, Zone.B),  # A -> B, then hovering about r
        ("distance", 0.012, 0.026, 0.020, Zone.B, Zone.A),  # B -> A, then hovering about r
        ("along", -0.006, 0.006, 0.0, Zone.B, Zone.C),  # B -> C, then hovering about p_0
        ("along", 0.006, -0.006, 0.0, Zone.C, Zone.B),  # C -> B, then hovering about p_0
    ],
)
def test_hovering_about_each_boundary_switches_once(measure, start, crossed, boundary, before, after):
    """A ring that crosses a zone boundary clearly and then hovers +-2 mm (less than the 3 mm hysteresis)
    about the boundary itself (r = 20 mm from p_0, or the plane through p_0 across t_0) switches once:
    without the hysteresis it would switch at every crossing."""
    rule = policy()
    crossing = np.linspace(start, crossed, 200)
    hovering = boundary + 0.002 * np.sin(np.linspace(0, 20 * np.pi, 2000))
    zone, switches = before, 0
    for value in np.concatenate([crossing, np.linspace(crossed, boundary, 50), hovering]):
        next_zone = rule.next_zone(zone, ring_at(rule, measure, value))
        switches += next_zone != zone
        zone = next_zone
    assert (switches, zone) == (1, after)


def test_zone_a_keeps_the_tool_above_the_wire_plane():
    """Zone A: no position spring, but a tool 1 cm below the wire's plane is pushed up by the wall, at
    2000 N/m; orientation left to the secondary task (S = positions)."""
    rule = policy()
    p = rule.p_A + np.array([-0.05, 0.0, -0.01])
    command = rule.command(Zone.A, RigidTransform(rule.R_0, p), 0.0)
    e_x = np.r_[0, 0, 0, command.desired_position() - p]
    u = stiffness_term(e_x, command, p)
    np.testing.assert_allclose(u[3:], [0.0, 0.0, 2000.0 * 0.01], atol=1e-9)
    assert not command.selection.selects_all()
    # Above the plane nothing pulls the tool anywhere.
    p_above = p + np.array([0.0, 0.0, 0.05])
    u_above = stiffness_term(np.r_[0, 0, 0, command.desired_position() - p_above], command, p_above)
    np.testing.assert_allclose(u_above[3:], 0.0, atol=1e-12)


def test_zone_b_is_the_line_guide_of_the_paper():
    """Zone B: K = 100 diag(0, 1, 1, 1, 1, 1) in a task frame whose x axis is the wire's start tangent."""
    command = policy().command(Zone.B, RigidTransform(), 0.0)
    np.testing.assert_allclose(command.stiffness.translational, [0.0, 100.0, 100.0])
    np.testing.assert_allclose(command.stiffness.rotational, [100.0] * 3)
    np.testing.assert_allclose(command.R_WK_translation.matrix()[:, 0], policy().t_0, atol=1e-12)


def test_zone_c_tangent_guide_and_its_roll_dead_zone():
    """Zone C (admittance): no stiffness along the tangent at the projection, K across; the roll about the
    wire is free within k_alpha s."""
    s = 0.12
    command = policy().command(Zone.C, RigidTransform(), s)
    point = PATH.point(s)
    np.testing.assert_allclose(command.desired_position(), point.X_WP.translation())
    np.testing.assert_allclose(
        command.R_WK_translation.matrix()[:, 0], point.J_s[3:] / np.linalg.norm(point.J_s[3:]), atol=1e-3
    )
    np.testing.assert_allclose(command.stiffness.translational, [0.0, 2000.0, 2000.0])
    (roll,) = command.regions
    np.testing.assert_allclose(roll.upper.rotational[0], SCENARIO.zones.roll_gain_rad_per_m * s)


def test_zone_c_proxy_guide_tracks_the_proxy():
    """Zone C (proxy): the proxy's pose, velocity and acceleration are the desired motion, tracked stiffly."""
    proxy = ProxyState(PATH.point(0.1).X_WP, np.r_[0, 0, 0.1, 0.02, 0.1, 0], np.r_[0, 0, 0, 0.1, 0, 0], 0.1)
    command = policy("proxy").command(Zone.C, RigidTransform(), 0.0, proxy)
    np.testing.assert_allclose(command.X_WD.GetAsMatrix4(), proxy.X_WP.GetAsMatrix4())
    np.testing.assert_allclose(command.desired_velocity(), proxy.V_WP)
    np.testing.assert_allclose(command.stiffness.translational, [2000.0] * 3)
    with pytest.raises(ValueError, match="needs the path proxy's state"):
        policy("proxy").command(Zone.C, RigidTransform(), 0.0, None)


class PoseScript(LeafSystem):
    """X_WV following ``positions`` (one per millisecond) with the ring's start orientation, and V_WV (the
    positions' differences over a millisecond)."""

    def __init__(self, positions, R):
        super().__init__()
        velocities = np.vstack([np.diff(positions, axis=0) / 0.001, np.zeros((1, 3))])  # per millisecond

        def index(context):
            return min(int(context.get_time() * 1000), len(positions) - 1)

        self.DeclareAbstractOutputPort(
            "X_WV",
            lambda: AbstractValue.Make(RigidTransform()),
            lambda c, o: o.set_value(RigidTransform(R, positions[index(c)])),
        )
        self.DeclareVectorOutputPort(
            "V_WV", 6, lambda c, o: o.SetFromVector(np.concatenate([np.zeros(3), velocities[index(c)]]))
        )


def test_selector_tracks_zones_and_blends_after_a_switch():
    """The GuideSelector's zone output runs A, B, C, B, A along the route, travelled at 0.1 m/s (a switch
    waits for the blend before it, so a ring crossing zone B's 2 cm in less than the blend time would be
    seen in B late); right after each switch its command blends the old zone's into the new one's."""
    rule = policy()
    route = np.repeat(ring_route(rule), 10, axis=0)
    builder = DiagramBuilder()
    selector = builder.AddSystem(GuideSelector(rule))
    script = builder.AddSystem(PoseScript(route, rule.R_0))
    builder.Connect(script.GetOutputPort("X_WV"), selector.GetInputPort("X_WV"))
    builder.Connect(script.GetOutputPort("V_WV"), selector.GetInputPort("V_WV"))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(zero.get_output_port(), selector.GetInputPort("wrench"))
    simulator = Simulator(builder.Build())
    context = selector.GetMyContextFromRoot(simulator.get_mutable_context())
    zones, blends = [0], 0
    for k in range(1, len(route) + 5):
        simulator.AdvanceTo(k * 0.001)
        zone = int(selector.GetOutputPort("zone").Eval(context)[0])
        guide = selector.GetOutputPort("guide_command").Eval(context).array
        if zone != zones[-1]:
            zones.append(zone)
            blends += 0.0 <= guide[0] < 1.0
    assert zones == [0, 1, 2, 1, 0]
    assert blends == 4
