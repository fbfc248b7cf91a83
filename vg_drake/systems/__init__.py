"""The LeafSystems of the paper's Fig. 1 and the station's sensors, one per module."""
