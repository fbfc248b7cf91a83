"""Model files of vg_drake (URDF, package.xml), installed as the package data ``vg_drake_models``."""
