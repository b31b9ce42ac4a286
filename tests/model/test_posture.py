"""The quiet-stance initial posture (pushrec_cosim.model.posture)."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.body_geometry import ANKLE_LEFT_WORLD_M, ANKLE_RIGHT_WORLD_M
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import (
    QUIET_STANCE_COM_AHEAD_M,
    quiet_stance_configuration,
    quiet_stance_lean_rad,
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
    q = quiet_stance_configuration(vh, com_ahead_m=float(vh.com_position_world_m[1]))
    np.testing.assert_allclose(pin.centerOfMass(m, d, q), vh.com_position_world_m, atol=1e-9)
    with pytest.raises(ValueError):
        quiet_stance_lean_rad(vh, com_ahead_m=2.0)
