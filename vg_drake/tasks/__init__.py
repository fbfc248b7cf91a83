"""Tasks on top of the framework, each a package of its own: its scenario (composed of the blocks' config
dataclasses), its guide policy, its operator's route, its diagram, recorder and metrics, and its figures.

- :mod:`vg_drake.tasks.buzzwire`: the paper's Section 4 experiment.
- :mod:`vg_drake.tasks.approach`: the paper's Section 3.2 (Figs. 4-5): an approach through a workspace
  bounded by three planes, then tracking a path with the proxy.

Nothing below this floor imports a task."""
