"""Soft-tissue contact of the VH's links (pushrec_cosim.plant.pybullet_plant)."""

import numpy as np
import pytest

from pushrec_cosim.config import defaults as D
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.plant import PyBulletPlant
from pushrec_cosim.plant.pybullet_plant import (
    SELF_PENETRATION_TOLERANCE_M,
    TISSUE_PENETRATION_TOLERANCE_M,
    pb,
)

SOFT = {"tissue_stiffness_N_m": 1e5, "tissue_damping_N_s_m": 500.0}


def _crossed_shanks(plant, angle=0.15):
    """Left hip adducted until the shanks interpenetrate; the depth (m) and the force (N)."""
    q = plant.standing_q()
    q[7 + plant.vh.joint_index("left_hip_adduction")] = angle
    plant.reset(q)
    depth = -plant.min_self_distance()[0]
    plant.step(np.zeros(plant.vh.n_joints), 1)
    force = sum(cp[9] for cp in pb.getContactPoints(bodyA=plant.body, bodyB=plant.body,
                                                    physicsClientId=plant._cid))
    return depth, force


def test_every_shaped_link_but_the_soles_hands_and_forearms_is_soft():
    with PyBulletPlant(load_environment("env1"), **SOFT) as p:
        soft = {p.link_names[i] for i in p.tissue_links}
        for i in soft | {"left_sole", "right_hand", "left_forearm"}:
            info = pb.getDynamicsInfo(p.body, p.link_index[i], physicsClientId=p._cid)
            damping, stiffness = info[8], info[9]
            if i in soft:
                assert (stiffness, damping) == (1e5, 500.0)
            else:
                assert stiffness < 0.0 and damping < 0.0   # PyBullet's rigid contact
    assert {"pelvis", "abdomen", "thorax", "head"} <= soft
    for s in ("left", "right"):
        assert {f"{s}_thigh", f"{s}_shank", f"{s}_upper_arm"} <= soft
        assert not {f"{s}_sole", f"{s}_hand", f"{s}_forearm"} & soft


def test_a_soft_contact_presses_with_the_stiffnesses_in_series():
    with PyBulletPlant(load_environment("env1"), **SOFT) as p:
        depth, force = _crossed_shanks(p)
    k_series = SOFT["tissue_stiffness_N_m"] / 2.0
    assert 0.005 < depth < 0.01
    assert force == pytest.approx(k_series * depth, rel=0.3)


def test_rigid_contacts_press_harder_on_the_same_interpenetration():
    with PyBulletPlant(load_environment("env1"), **SOFT) as p:
        _, soft = _crossed_shanks(p)
    with PyBulletPlant(load_environment("env1")) as p:   # the default: rigid
        assert p.tissue_links == []
        _, rigid = _crossed_shanks(p)
    assert rigid > 1.8 * soft


def test_a_tissue_contact_is_a_fall_only_beyond_the_tissue_tolerance():
    assert TISSUE_PENETRATION_TOLERANCE_M > SELF_PENETRATION_TOLERANCE_M
    with PyBulletPlant(load_environment("env1"), **SOFT) as p:
        assert p._self_tolerance_m("left_shank", "right_shank") == TISSUE_PENETRATION_TOLERANCE_M
        assert p._self_tolerance_m("left_hand", "right_thigh") == TISSUE_PENETRATION_TOLERANCE_M
        assert p._self_tolerance_m("left_sole", "right_sole") == SELF_PENETRATION_TOLERANCE_M
        assert p._self_tolerance_m("left_hand", "right_hand") == SELF_PENETRATION_TOLERANCE_M
    with PyBulletPlant(load_environment("env1")) as p:
        assert p._self_tolerance_m("left_shank", "right_shank") == SELF_PENETRATION_TOLERANCE_M


def test_negative_tissue_parameters_are_refused():
    from pushrec_cosim.errors import StudySpecError

    with pytest.raises(StudySpecError, match="plant.tissue"):
        PyBulletPlant(load_environment("env1"), tissue_damping_N_s_m=-1.0)


def test_the_study_setting_reaches_the_plant_and_defaults_to_rigid():
    from pushrec_cosim.plant.factory import plant_for_run
    from pushrec_cosim.study import parse_study

    assert D.PLANT_TISSUE_STIFFNESS_N_M == 0.0
    base = {"study": {"name": "m"}, "scenario": {"push": {"force": [0.0, 600.0, 0.0]}}}
    rigid = parse_study(base).base_run()
    soft = parse_study({**base, "plant": {"tissue_stiffness": 1e5}}).base_run()
    assert rigid.key != soft.key
    for run, n in ((rigid, 0), (soft, 10)):
        plant = plant_for_run(run)
        try:
            assert len(plant.tissue_links) == n
        finally:
            plant.close()
