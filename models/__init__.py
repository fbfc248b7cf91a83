"""Installed as the package ``vg_drake_models`` so ``importlib.resources`` finds the model files (URDF, CSV,
YAML, ``package.xml``) in any install, which ``package://vg_drake/...`` resolves to offline."""
