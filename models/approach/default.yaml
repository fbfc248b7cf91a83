# The approach task of the paper's Sec. 3.2 (Figs. 4-5). Units: SI; see vg_drake/tasks/approach/scenario.py.
path_points_W: [[0.55, -0.15, 0.35], [0.58, -0.05, 0.35], [0.56, 0.05, 0.35], [0.50, 0.12, 0.35]]
start_W: [0.50, -0.12, 0.42]
walls:
  # A: the floor (aligned with W), B: in front (aligned with W), C: behind, turned 30 deg about W z (F_R).
  - {point_W: [0.55, -0.15, 0.30], normal_W: [0.0, 0.0, -1.0]}
  - {point_W: [0.62, -0.15, 0.35], normal_W: [1.0, 0.0, 0.0]}
  - {point_W: [0.55, -0.21, 0.35], normal_W: [-0.5, -0.8660254, 0.0]}
