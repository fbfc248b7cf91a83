"""vg_drake: the unified virtual guides framework (Zlajpah & Petric, Robotica 2020) as Drake systems."""

__version__ = "0.1.0"
