"""Meshcat drawing of the Buzz-Wire scene: the arm and the hand force
(:func:`vg_drake.diagrams.visualization.add_arm_visuals`), the wire as a tube, the zone-B sphere around p_0,
the zone-A wall in the wire's plane; the camera on the wire's middle."""

from pydrake.geometry import Box, Rgba, Sphere
from pydrake.math import RigidTransform

from vg_drake.diagrams.visualization import add_arm_visuals, draw_path, frame_the_task

ZONE_B_COLOR = Rgba(0.2, 0.6, 1.0, 0.25)
WALL_COLOR = Rgba(0.9, 0.2, 0.2, 0.15)


def add_buzzwire_visuals(builder, station, human, setup, meshcat) -> None:
    """Connects the arm's visualizer and the force arrow, and draws the static scene."""
    add_arm_visuals(builder, station, human, meshcat, "buzzwire")
    scenario, policy = setup.scenario, setup.policy
    draw_path(meshcat, setup.path, scenario.wire.wire_radius_m, "buzzwire/wire")
    meshcat.SetObject("buzzwire/zone_B", Sphere(scenario.zones.approach_distance_m), ZONE_B_COLOR)
    meshcat.SetTransform("buzzwire/zone_B", RigidTransform(policy.p_0))
    meshcat.SetObject("buzzwire/zone_A_wall", Box(0.5, 0.5, 0.0005), WALL_COLOR)
    meshcat.SetTransform("buzzwire/zone_A_wall", RigidTransform(policy.wall.R_WR_translation, policy.p_A))
    frame_the_task(meshcat, setup.path.point(setup.path.length / 2).X_WP.translation())
