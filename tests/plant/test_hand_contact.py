"""A hand on a wall is reported like a sole: contact flag, wrench about the palm origin."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.holding_pd import GravityCompensatingPD

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.plant.base import PushSpec
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant

PUSH_N = 80.0


def _palm_on_wall(plant: PyBulletPlant, model: pin.Model) -> np.ndarray:
    """The standing q with the right arm abducted 60 deg, the wrist bent 60 deg (the palm
    vertical, clear of the forearm), moved so the palm is 0.5 mm into env3's wall."""
    vh, data = plant.vh, model.createData()
    q = plant.standing_q()
    q[7 + vh.joint_index("right_shoulder_abduction")] = np.radians(60.0)
    q[7 + vh.joint_index("right_wrist_flexion")] = np.radians(60.0)
    pin.framesForwardKinematics(model, data, q)
    palm = data.oMf[model.getFrameId("right_palm")]
    np.testing.assert_allclose(palm.rotation[:, 2], [-1.0, 0.0, 0.0], atol=1e-9)
    q[0] += 0.5 - palm.translation[0] - 5e-4
    q[2] += 0.01   # the soles clear of the ground: the hand is the only contact
    return q


def test_a_hand_pressed_on_the_wall_carries_the_push_along_the_wall_normal():
    """No gravity, the joints held, 80 N on the hand towards env3's wall for 1 s.

    The hand is the only link touching; its force balances the push along the wall's
    normal (-x) and its COP lies on the wall, inside the palm-side face; no fall.
    """
    model, _ = load_pinocchio()
    model.gravity = pin.Motion.Zero()
    with PyBulletPlant(load_environment("env3"), gravity_world=(0.0, 0.0, 0.0)) as plant:
        q = _palm_on_wall(plant, model)
        plant.reset(q)
        pd = GravityCompensatingPD(model, q)
        plant.set_push(PushSpec("right_hand", (PUSH_N, 0.0, 0.0), 0.0, 10.0))
        forces, obs = [], plant.observe()
        for k in range(1000):
            obs = plant.observe()
            plant.step(pd(obs.q, obs.v), 1)
            if k >= 500:
                assert obs.touching_links == ("right_hand",)
                assert obs.sole_in_contact == {"left_foot": False, "right_foot": False,
                                               "left_hand": False, "right_hand": True}
                assert not obs.fallen
                forces.append(obs.sole_wrench_world["right_hand"])
        w = np.mean(forces, axis=0)
        assert w[0] == pytest.approx(-PUSH_N, rel=0.03)      # along the wall normal
        assert np.hypot(w[1], w[2]) < 0.03 * PUSH_N          # little friction
        cop = obs.sole_cop_world["right_hand"]
        assert cop[0] == pytest.approx(0.5, abs=1e-3)        # on the wall's face
        data = model.createData()
        pin.framesForwardKinematics(model, data, obs.q)
        palm = data.oMf[model.getFrameId("right_palm")]
        local = palm.rotation.T @ (cop - palm.translation)
        # inside the hand box's face (width 0.08 m, from the wrist to the fingertips)
        assert abs(local[0]) < 0.04 and -0.12 < local[1] < 0.04
        # the torque is about the palm origin: the moment of the force at the COP, plus
        # the small torsion of the patch
        last = obs.sole_wrench_world["right_hand"]
        np.testing.assert_allclose(last[3:5], np.cross(cop - palm.translation, last[:3])[:2],
                                   atol=0.5)
