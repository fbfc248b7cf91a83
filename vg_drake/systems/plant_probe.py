"""A private plant context that systems use to evaluate kinematics and dynamics of a plant's state."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant


class PlantProbe:
    """Holds one context of ``plant`` and loads a state vector ``[q; v]`` into it.

    Systems that read the same plant state may share one probe (the station's sensors do): loading the
    state the probe already holds keeps its context, and with it the plant's cached kinematics.
    """

    def __init__(self, plant: MultibodyPlant):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self._loaded = None

    def load(self, x: np.ndarray):
        """Sets ``[q; v]`` (unless the context holds exactly these values) and returns the context."""
        values = x.tolist()
        if values != self._loaded:
            self.plant.SetPositionsAndVelocities(self.context, x)
            self._loaded = values
        return self.context
