"""The physics plant: the only layer that imports pybullet."""

from pushrec_cosim.plant.base import Plant, PlantObservation, PushSpec, steps_per_period
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant

__all__ = ["Plant", "PlantObservation", "PushSpec", "PyBulletPlant", "steps_per_period"]
