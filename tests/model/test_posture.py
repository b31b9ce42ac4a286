"""The quiet-stance initial posture (pushrec_cosim.model.posture)."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.body_geometry import ANKLE_LEFT_WORLD_M, ANKLE_RIGHT_WORLD_M
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import (
    QUIET_STANCE_COM_AHEAD_M,
    REST_JOINTS,
    REST_SHOULDER_ABDUCTION_RAD,
    quiet_stance_configuration,
    quiet_stance_lean_rad,
    rest_com_world,
)
from pushrec_cosim.model.vh import build_vh


@pytest.fixture(scope="module")
def model():
    vh = build_vh()
    m, d = load_pinocchio(vh)
    return vh, m, d


def test_com_is_above_the_middle_of_the_soles(model):
    vh, m, d = model
    q = quiet_stance_configuration(vh)
    com = pin.centerOfMass(m, d, q)
    assert QUIET_STANCE_COM_AHEAD_M == pytest.approx(0.06)
    # the closed form rotates the feet too; they stay put: 0.06 mm
    assert com[1] == pytest.approx(QUIET_STANCE_COM_AHEAD_M, abs=1e-4)
    assert abs(com[0]) < 1e-9
    assert 0.855 < com[2] < 0.86
    assert np.degrees(quiet_stance_lean_rad(vh)) == pytest.approx(4.22, abs=0.01)


def test_soles_stay_flat_at_the_paper_ankle_positions(model):
    vh, m, d = model
    q = quiet_stance_configuration(vh)
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0)
    pin.framesForwardKinematics(m, d, q)
    for limb, ankle in (("left_foot", ANKLE_LEFT_WORLD_M), ("right_foot", ANKLE_RIGHT_WORLD_M)):
        pose = d.oMf[m.getFrameId(vh.sole_frames[limb])]
        np.testing.assert_allclose(pose.translation, ankle, atol=1e-12)
        np.testing.assert_allclose(pose.rotation, np.eye(3), atol=1e-12)
    j = q[7:]
    assert np.all(j >= vh.lower_rad) and np.all(j <= vh.upper_rad)


def test_zero_lean_target_gives_back_the_upright_com(model):
    vh, m, d = model
    rest = rest_com_world(vh)
    q = quiet_stance_configuration(vh, com_ahead_m=float(rest[1]))
    np.testing.assert_allclose(pin.centerOfMass(m, d, q), rest, atol=1e-9)
    # the arms' rest abduction moves the zero-angle COM by a fraction of a millimetre
    np.testing.assert_allclose(rest, vh.com_position_world_m, atol=5e-4)
    with pytest.raises(ValueError):
        quiet_stance_lean_rad(vh, com_ahead_m=2.0)


def test_the_study_schema_and_the_plant_know_the_same_postures(model):
    from pushrec_cosim.model.posture import POSTURES, initial_configuration
    from pushrec_cosim.study.schema import POSTURES as SCHEMA_POSTURES

    vh, m, d = model
    assert SCHEMA_POSTURES == POSTURES
    com = {p: pin.centerOfMass(m, d, initial_configuration(vh, p)) for p in POSTURES}
    assert com["standing"][1] == pytest.approx(0.06, abs=1e-4)
    np.testing.assert_allclose(com["upright"], rest_com_world(vh), atol=1e-12)
    q = initial_configuration(vh, "upright")
    arms = [vh.joint_index(n) for n in REST_JOINTS]
    assert np.all(q[7:][arms] == REST_SHOULDER_ABDUCTION_RAD)
    assert np.count_nonzero(q[7:]) == len(arms)
    with pytest.raises(ValueError, match="unknown initial posture"):
        initial_configuration(vh, "sitting")


def test_the_plant_starts_in_the_posture_it_is_given():
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.plant import PyBulletPlant

    env = load_environment("env1")
    for posture, y in (("standing", 0.06), ("upright", 0.001)):
        with PyBulletPlant(env, initial_posture=posture) as plant:
            assert plant.observe().com_world[1] == pytest.approx(y, abs=2e-4)


def test_a_run_starts_with_its_studys_initial_com_ahead():
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.plant import PyBulletPlant

    with PyBulletPlant(load_environment("env1"), initial_com_ahead_m=0.03) as plant:
        assert plant.observe().com_world[1] == pytest.approx(0.03, abs=2e-4)
