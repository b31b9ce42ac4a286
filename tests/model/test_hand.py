"""The hand's reach set and palm against Pinocchio's kinematics of the VH."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import hand
from pushrec_cosim.model.pinocchio_model import load_pinocchio, standing_configuration
from pushrec_cosim.model.vh import build_vh

ARM_JOINTS = ("clavicle_elevation", "clavicle_protraction", "shoulder_flexion",
              "shoulder_abduction", "shoulder_rotation", "elbow", "forearm_pronation",
              "wrist_flexion", "wrist_deviation")


def _points(model, data, q, name):
    """(shoulder joint centre, palm centre axis point, palm surface normal side), world, m."""
    side = hand.HANDS[name]
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    shoulder = data.oMi[model.getJointId(f"{side}_shoulder_flexion")].translation.copy()
    m_hand = data.oMf[model.getFrameId(f"{side}_hand")]
    palm = m_hand.act(np.array([0.0, 0.0, -hand.PALM_CENTRE_FROM_WRIST_M]))
    return shoulder, palm


@pytest.mark.parametrize("name", sorted(hand.HANDS))
def test_no_arm_configuration_reaches_beyond_the_reach_and_the_straight_arm_does(name):
    model, data = load_pinocchio()
    vh = build_vh()
    side = hand.HANDS[name]
    idx = [vh.joint_index(f"{side}_{j}") for j in ARM_JOINTS]
    q0 = standing_configuration(model)
    reach = hand.arm_reach_m()
    # the straight arm (every arm joint at zero) attains it
    s, p = _points(model, data, q0, name)
    assert np.linalg.norm(p - s) == pytest.approx(reach, abs=1e-12)
    rng = np.random.default_rng(18)
    worst = 0.0
    for _ in range(500):
        q = q0.copy()
        u = rng.uniform(vh.lower_rad[idx], vh.upper_rad[idx])
        if rng.random() < 0.3:  # near-straight elbows and wrists: the tight cases
            u[5:] *= 0.02
        q[7 + np.array(idx)] = u
        q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(*rng.uniform(-0.5, 0.5, 3))).coeffs()
        s, p = _points(model, data, q, name)
        d = float(np.linalg.norm(p - s))
        assert d <= reach + 1e-12, (d, u)
        worst = max(worst, d)
    assert worst > reach - 0.01  # the sample did come near the bound


def test_reach_is_the_de_leva_arm():
    want = (anth.segment_length_m("upper_arm") + anth.segment_length_m("forearm")
            + 0.5 * anth.segment_length_m("hand"))
    assert hand.arm_reach_m() == pytest.approx(want, abs=1e-15)
    assert hand.arm_reach_m() == pytest.approx(0.498, abs=5e-4)
    assert hand.max_rise_m() == pytest.approx(-0.5 * hand.arm_reach_m())  # cos 60 deg


@pytest.mark.parametrize("name", sorted(hand.HANDS))
def test_shoulder_offset_is_pinocchios_at_zero_angles(name):
    model, data = load_pinocchio()
    q = standing_configuration(model)
    s, _ = _points(model, data, q, name)
    com = pin.centerOfMass(model, data, q)
    np.testing.assert_allclose(hand.shoulder_offset_from_com_m(name), s - com, atol=1e-9)
    sign = -1.0 if name == "left_hand" else 1.0  # x right positive
    assert sign * hand.shoulder_offset_from_com_m(name)[0] > 0.15


def test_palm_is_the_hand_between_the_wrist_and_met3():
    palm = hand.palm_rectangle_local()
    lo, hi = palm.min(axis=0), palm.max(axis=0)
    np.testing.assert_allclose(hi - lo, [0.08, anth.segment_length_m("hand")], atol=1e-15)
    np.testing.assert_allclose(palm.mean(axis=0), [0.0, 0.0], atol=1e-15)
    # the palm fits on the hand's collision box face, and its centre is on the hand axis
    from pushrec_cosim.model import body_geometry as bg

    assert hi[1] - lo[1] <= bg.HAND_LENGTH_M and hi[0] - lo[0] <= bg.HAND_WIDTH_M
    assert hand.PALM_OFFSET_M == pytest.approx(bg.HAND_THICKNESS_M / 2)


def test_unknown_hand_is_refused():
    with pytest.raises(ValueError, match="unknown hand"):
        hand.shoulder_offset_from_com_m("left_foot")
