# The README's comparison of the guide modes: ten simulated operators (seeds 0-9) with each mode on the
# default scenario, 25 s each (the whole run, as docs/buzzwire.md's table reports).
# Run: vg-drake study models/studies/ten_operators.yaml --out out/ten_operators
name: ten_operators
until_complete: false
grid:
  guides: [none, admittance, proxy]
  operator.seed: {range: [0, 10]}
