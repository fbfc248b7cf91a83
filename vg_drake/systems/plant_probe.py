"""A private plant context that systems use to evaluate kinematics and dynamics of a plant's state."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant


class PlantProbe:
    """Holds one context of ``plant`` and loads a state vector ``[q; v]`` into it."""

    def __init__(self, plant: MultibodyPlant):
        self.plant = plant
        self.context = plant.CreateDefaultContext()

    def load(self, x: np.ndarray):
        """Sets ``[q; v]`` and returns the context."""
        self.plant.SetPositionsAndVelocities(self.context, x)
        return self.context
