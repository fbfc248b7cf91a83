# The approach task (the paper's Sec. 3.2, Figs. 4-5): what its guides buy, ten operators with them and
# without. Run: vg-drake study models/studies/approach.yaml --out out/approach --workers 2
name: approach
task: approach
grid:
  guides: [none, guided]
  operator.seed: {range: [0, 10]}
