"""The physics plant: the only layer that imports pybullet.

:class:`PyBulletPlant` is imported lazily, so that ``plant.base`` (the interface and
:func:`steps_per_period`) can be used without loading pybullet.
"""

from pushrec_cosim.plant.base import Plant, PlantObservation, PushSpec, steps_per_period


def __getattr__(name: str):
    if name == "PyBulletPlant":
        from pushrec_cosim.plant.pybullet_plant import PyBulletPlant

        return PyBulletPlant
    raise AttributeError(f"module 'pushrec_cosim.plant' has no attribute {name!r}")


__all__ = ["Plant", "PlantObservation", "PushSpec", "PyBulletPlant", "steps_per_period"]
