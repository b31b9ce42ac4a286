"""The plant builds walls and rails as the boxes of Environment.solids."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant


@pytest.mark.parametrize("env_name, lo, hi", [
    ("env3", [0.5, -2.0, 0.0], [0.7, 2.0, 2.0]),      # the wall behind its face x = 0.5
    ("env4", [-1.0, 0.40, 0.75], [1.0, 0.50, 0.80]),  # the rail's thin box
])
def test_the_plant_builds_the_solid_where_the_file_puts_it(env_name, lo, hi):
    env = load_environment(env_name)
    plant = PyBulletPlant(env)
    try:
        assert len(plant._env_bodies) == len(env.surfaces)
        body = plant._env_bodies[1]
        a, b = pb.getAABB(body, physicsClientId=plant._cid)
        # PyBullet pads AABBs by its contact margin (a few mm)
        np.testing.assert_allclose(a, lo, atol=0.03)
        np.testing.assert_allclose(b, hi, atol=0.03)
        mu = pb.getDynamicsInfo(body, -1, physicsClientId=plant._cid)[1]
        assert mu == pytest.approx(env.surfaces[1].mu)
        # the VH stands clear of it
        assert not pb.getContactPoints(bodyA=plant.body, bodyB=body,
                                       physicsClientId=plant._cid)
    finally:
        plant.close()
