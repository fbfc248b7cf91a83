# The Buzz-Wire scenario of the paper (Sec. 4). Units: SI; see vg_drake/scenario.py for every field.
guides: proxy
duration_s: 30.0
arm: lwr4
wire:
  csv: package://vg_drake/buzzwire/wire_default.csv
  start_W: [0.55, -0.2, 0.35]
  yaw_rad: 1.5707963267948966
  normal_W: [0.0, 0.0, 1.0]
  stem_direction_W: [0.0, 0.0, -1.0]
  wire_radius_m: 0.0015
  ring_inner_radius_m: 0.008
  num_kernels: 40
zones:
  approach_distance_m: 0.02
  hysteresis_m: 0.003
  blend_time_s: 0.15
  orientation_gain_rad_per_m: 5.0
  roll_gain_rad_per_m: 2.0
  approach_stiffness: 100.0
  wall_stiffness: 2000.0
  approach_damping_towards: 14.0
  approach_damping_away: 30.0
admittance:
  damping: 20.0               # D [N s/m]
  stiffness: 2000.0           # K [N/m]
  filter_cutoff_per_s: 400.0  # D/M [1/s]
  rotational_damping: 2.0
  rotational_stiffness: 50.0
  path_speed_max_m_per_s: 0.25
  joint_speed_max_rad_per_s: 1.0
  enforce_joint_speed: false
