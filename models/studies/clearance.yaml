# What guides buy a person as the task gets harder: three guide modes x four ring sizes x 20 operators (each
# seed a person drawn from the population, vg_drake/human/population.py), each run until the task is done.
# The ring's inner radius R sets the tunnel the ring's centre steers through along the 1.5 mm wire,
# W = 2 (R - 1.5 mm): 6, 9, 13 (the default ring) and 20 mm. Results: README.md and docs/studies.md.
# Run: vg-drake study models/studies/clearance.yaml --out out/clearance --workers 2
name: clearance
until_complete: true
base:
  duration_s: 60.0
grid:
  guides: [none, admittance, proxy]
  wire.ring_inner_radius_m: [0.0045, 0.006, 0.008, 0.0115]
  operator.seed: {range: [0, 20]}
