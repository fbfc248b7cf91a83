# The Buzz-Wire scenario of the paper (Sec. 4). Units: SI; see vg_drake/tasks/buzzwire/scenario.py for every field.
guides: proxy
duration_s: 25.0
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
  switch_energy_max_J: 0.005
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
  enforce_joint_speed: true  # false: the paper's Eq. 41 alone (task motion bounded, null-space motion not)
  joint_acceleration_max_rad_per_s2: 30.0  # a safety bound on the commanded joint acceleration (.inf: none)
operator:
  seed: 0
  preferred_speed_m_per_s: 0.08
  hand_stiffness: 300.0       # K_h [N/m]
  hand_damping: 15.0          # B_h [N s/m]
  motor_time_constant_s: 0.04
  lead_m: 0.02
  visual_delay_s: 0.15
  correction_gain_per_s: 2.0
  correction_limit_m: 0.01
  start_offset_m: [0.06, 0.05]
  imperfections:
    tracking_error_m: 0.003
    tracking_error_time_s: 0.5
    tremor_amplitude_m: 0.0003
driver:  # vg-drake controller / robot-sim only (docs/real_cell.md)
  lcm_url: udpm://239.255.76.67:7667?ttl=0  # Drake's default; ttl=0 keeps the traffic on this host
  status_channel: IIWA_STATUS
  command_channel: IIWA_COMMAND
  ft_channel: FT_SENSOR
  status_period_s: 0.005     # drake-iiwa-driver's default; the controller runs at it
  ft_period_s: 0.005
  max_status_age_s: 0.05     # hold when no new status for this long
  max_wrench_age_s: 0.05     # hold when no new F/T reading for this long
  start_tolerance_rad: 0.1   # start only within this of the scenario's start posture (every joint)
  start_timeout_s: 10.0
