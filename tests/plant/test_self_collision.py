"""Self-collision of the VH in the plant (pushrec_cosim.plant.pybullet_plant)."""

import re

import numpy as np
import pytest

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.plant import PyBulletPlant
from pushrec_cosim.plant.pybullet_plant import SELF_PENETRATION_TOLERANCE_M


@pytest.fixture(scope="module")
def plant():
    with PyBulletPlant(load_environment("env1")) as p:
        yield p


def _names(p, pairs):
    return {frozenset((p.link_names[a], p.link_names[b])) for a, b in pairs}


def test_adjacent_bodies_are_the_shaped_parents_through_auxiliary_links(plant):
    adjacent = _names(plant, plant.adjacent_pairs)
    expected = {("pelvis", "abdomen"), ("abdomen", "thorax"), ("thorax", "head")}
    for s in ("left", "right"):
        expected |= {("pelvis", f"{s}_thigh"), (f"{s}_thigh", f"{s}_shank"),
                     (f"{s}_shank", f"{s}_sole"), ("thorax", f"{s}_upper_arm"),
                     (f"{s}_upper_arm", f"{s}_forearm"), (f"{s}_forearm", f"{s}_hand")}
    assert adjacent == {frozenset(p) for p in expected}
    pairs = _names(plant, plant.self_collision_pairs)
    assert not pairs & adjacent
    for a, b in [("left_shank", "right_shank"), ("left_thigh", "right_thigh"),
                 ("left_sole", "right_sole"), ("left_hand", "pelvis"),
                 ("right_forearm", "abdomen"), ("left_upper_arm", "abdomen"),
                 ("left_forearm", "left_thigh"), ("right_hand", "right_thigh")]:
        assert frozenset((a, b)) in pairs
    assert len(pairs) == 16 * 15 // 2 - len(adjacent)


def test_quiet_stance_starts_without_self_contact(plant):
    plant.reset()
    d, a, b = plant.min_self_distance()
    # the arms' rest abduction leaves the closest arm pair 9 mm apart (model/posture.py)
    assert d > 0.009, (a, b)
    plant.step(np.zeros(39), 1)
    assert plant.self_contacts() == []
    obs = plant.observe()
    assert obs.extras["self_penetration_m"] == 0.0


def test_overlapping_adjacent_bodies_do_not_collide(plant):
    # the upper arm's cylinder starts inside the thorax box (shoulder joint 3 cm inside its
    # width): an adjacent pair, filtered out
    plant.reset()
    th, ua = plant.link_index["thorax"], plant.link_index["left_upper_arm"]
    from pushrec_cosim.plant.pybullet_plant import pb
    cp = pb.getClosestPoints(plant.body, plant.body, 0.1, linkIndexA=th, linkIndexB=ua,
                             physicsClientId=plant._cid)
    assert min(c[8] for c in cp) < -0.01
    plant.step(np.zeros(39), 2)
    assert all({a, b} != {"thorax", "left_upper_arm"} for a, b, _ in plant.self_contacts())


def _crossed(plant, angle):
    q = plant.standing_q()
    q[7 + plant.vh.joint_index("left_hip_adduction")] = angle
    plant.reset(q)


def test_interpenetration_beyond_the_tolerance_is_a_fall(plant):
    _crossed(plant, 0.25)
    d, a, b = plant.min_self_distance()
    assert d < -SELF_PENETRATION_TOLERANCE_M and {a, b} == {"left_shank", "right_shank"}
    plant.step(np.zeros(39), 1)
    obs = plant.observe()
    assert obs.fallen
    m = re.fullmatch(r"self_collision: (\w+)/(\w+) (\d+\.\d) mm", obs.fall_reason)
    assert m and {m[1], m[2]} == {"left_shank", "right_shank"}
    assert float(m[3]) == pytest.approx(-1e3 * d, abs=0.5)


def test_a_touch_within_the_tolerance_is_not_a_fall(plant):
    _crossed(plant, 0.0)
    lo, hi = 0.0, 0.25   # bisect the adduction giving a 2 mm interpenetration
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        _crossed(plant, mid)
        lo, hi = (mid, hi) if plant.min_self_distance()[0] > -0.002 else (lo, mid)
    _crossed(plant, lo)
    plant.step(np.zeros(39), 1)
    contacts = plant.self_contacts()
    assert contacts and 0.0 < contacts[0][2] < SELF_PENETRATION_TOLERANCE_M
    assert not plant.observe().fallen


def test_self_collision_off_gives_the_old_plant():
    with PyBulletPlant(load_environment("env1"), self_collision=False) as p:
        _crossed(p, 0.25)
        assert p.min_self_distance()[0] < -0.05   # the helper works all the same
        p.step(np.zeros(39), 1)
        assert p.self_contacts() == []
        obs = p.observe()
        assert not obs.fallen and "self_penetration_m" not in obs.extras


def test_the_study_setting_defaults_to_on():
    from pushrec_cosim.config import defaults as D
    from pushrec_cosim.config.settings import PlantSettings

    assert D.PLANT_SELF_COLLISION is True
    assert PlantSettings().self_collision is True
    assert PlantSettings(self_collision=False).self_collision is False


def test_the_study_setting_reaches_the_resolved_run():
    from pushrec_cosim.study import parse_study

    base = {"study": {"name": "m"}, "scenario": {"push": {"force": [0.0, 600.0, 0.0]}}}
    on = parse_study(base).base_run()
    off = parse_study({**base, "plant": {"self_collision": False}}).base_run()
    assert on.plant.self_collision is True and off.plant.self_collision is False
    assert on.key != off.key
