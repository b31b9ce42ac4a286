"""The plant's passive joint damping is the model's: the same joint accelerations."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant
from pushrec_cosim.study import load_study


@pytest.mark.parametrize("joint, speed", [("right_elbow", 5.0), ("left_wrist_flexion", -8.0),
                                           ("left_knee", 3.0)])
def test_one_physics_step_gives_the_damped_accelerations_of_pinocchio(joint, speed):
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    data = model.createData()
    env = load_study("studies/paper/table4.toml").base_run().environment()
    plant = PyBulletPlant(env, vh, self_collision=False)
    try:
        q = plant.observe().q.copy()
        q[2] += 0.5  # in the air: no contact
        v = np.zeros(model.nv)
        v[6 + vh.joint_names.index(joint)] = speed
        plant.reset(q, v)
        before = plant.observe()
        plant.step(np.zeros(vh.n_joints), 1)
        a_plant = (plant.observe().v - before.v) / plant.time_step_s
    finally:
        plant.close()
    assert vh.damping_Nms_rad.min() > 0.0 and np.array_equal(model.damping[6:],
                                                              vh.damping_Nms_rad)
    damped = pin.aba(model, data, before.q, before.v, -model.damping * before.v)
    free = pin.aba(model, data, before.q, before.v, np.zeros(model.nv))
    assert np.abs(a_plant[6:] - damped[6:]).max() < 1e-6 * np.abs(damped[6:]).max()
    assert np.abs(a_plant[6:] - free[6:]).max() > 10.0  # the damping is there, and it matters
