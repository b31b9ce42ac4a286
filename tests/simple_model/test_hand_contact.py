"""Contact addition of a hand (issue 18): reach, palm on the wall, static region, limb=auto."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers.static_lp import independent_support

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.model import hand
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import contact_on_patch, table1_contacts
from pushrec_cosim.simple_model.limb_choice import hands_in_reach
from pushrec_cosim.simple_model.static_region import solve_static_region
from pushrec_cosim.simple_model.support_change import hand_limb

M = 79.0
COM = [0.02, 0.06, 0.86]


def _wall_contact(z=0.95, y=0.06):
    wall = load_environment("env3").patch("wall.front")
    return contact_on_patch("right_hand", wall, np.array([0.5, y, z]),
                            hand.palm_rectangle_local(), 0.5 * M * 9.81)


@pytest.mark.parametrize("z, y, mu", [(0.95, 0.06, 0.6), (1.2, -0.2, 0.3), (0.7, 0.4, 1.0)])
def test_static_region_with_a_wall_contact_equals_the_independent_lp(z, y, mu):
    contacts = [*table1_contacts(M, 9.81),
                dataclasses.replace(_wall_contact(z, y), mu=mu)]
    reg = solve_static_region(contacts, M)
    assert reg.bounded
    worst = 0.0
    for th in np.radians(np.arange(0, 360, 2)):
        a = np.array([np.cos(th), np.sin(th)])
        want = independent_support(contacts, a)
        assert want is not None
        worst = max(worst, abs(float(np.max(reg.vertices @ a)) - want))
    assert worst <= 1e-6, worst
    # the wall widens the region towards it (the feet alone end at x = 0.145)
    assert reg.vertices[:, 0].max() > 0.2


def test_hand_addition_puts_the_palm_on_the_wall_within_reach():
    p = plan("env3", COM, [0.7, 0.0, 0.0], limb="right_hand")
    assert p.support_change and p.limb == "right_hand" and p.surface == "wall.front"
    assert p.stance == ("left_foot", "right_foot")  # an addition: both feet stay
    new = p.new_contact
    np.testing.assert_allclose(new.normal_world, [-1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(new.vertices_local, hand.palm_rectangle_local(), atol=1e-12)
    assert new.f_max == pytest.approx(0.5 * M * GRAVITY_MPS2)
    wall = load_environment("env3").patch("wall.front")
    for corner in new.vertices_world:  # the whole palm on the wall
        assert wall.contains(corner, tol_m=1e-6)
    # reach from the shoulder at t_E, and the height cap below the shoulder
    li = p.landing_inputs
    shoulder = np.asarray(li["com_world"]) + np.asarray(hand.shoulder_offset_from_com_m(
        "right_hand"))
    axis = p.P + hand.PALM_OFFSET_M * new.normal_world
    assert np.linalg.norm(axis - shoulder) <= hand.arm_reach_m() + 1e-6
    assert axis[2] <= shoulder[2] + hand.max_rise_m() + 1e-6
    assert li["limb"]["kind"] == "hand" and li["limb"]["max_rise_m"] == hand.max_rise_m()
    # the planned final COM is at rest inside the static region with the hand
    assert p.region_after is not None and p.region_after.bounded
    from pushrec_cosim.simple_model.limb_choice import static_margin_m

    assert static_margin_m(p) > 0.0


def test_no_hand_candidate_without_a_surface_in_reach():
    stance = table1_contacts(M)
    for env in ("env1", "env2", "step15"):
        patches = load_environment(env).contact_patches()
        assert hands_in_reach(stance, patches, np.array(COM), np.array([1.0, 0.5, 0]), 0.2,
                              M) == {}
    patches = load_environment("env3").contact_patches()
    near = hands_in_reach(stance, patches, np.array(COM), np.array([0.3, 0, 0]), 0.2, M)
    assert list(near) == ["right_hand"] and near["right_hand"].startswith("wall.front")
    # a wall beyond the arm's reach plus the COM travel is no candidate
    shoulder_x = COM[0] + hand.shoulder_offset_from_com_m("right_hand")[0]
    assert 0.5 - hand.PALM_OFFSET_M - shoulder_x > hand.arm_reach_m() - 0.25
    far = hands_in_reach(stance, patches, np.array([-0.3, 0.06, 0.86]), np.zeros(3), 0.2, M)
    assert far == {}


def test_hand_unreachable_wall_is_infeasible():
    from pushrec_cosim.errors import PlannerInfeasible

    with pytest.raises(PlannerInfeasible):
        plan("env1", COM, [0.7, 0.0, 0.0], limb="right_hand")


def test_auto_chooses_the_hand_towards_the_wall_and_says_why():
    p = plan("env3", COM, [0.7, 0.0, 0.0], limb="auto")
    rec = p.limb_choice
    assert p.limb == rec["chosen"] == "right_hand" and p.surface == "wall.front"
    assert "right_hand" in rec["hands_in_reach"]
    # the feet alone have no P: the ground ends before the wall, the rest is behind it
    feet = [c for c in rec["candidates"] if c["limb"].endswith("foot")]
    assert [c["feasible"] for c in feet] == [False, False]
    assert all("no stabilising support change" in c["reason"] for c in feet)
    assert rec["runner_up"] is None
    # a softer push: the right foot steps in front of the wall, the hand has the margin
    p = plan("env3", COM, [0.5, 0.0, 0.0], limb="auto")
    margins = {c["limb"]: c["margin_m"] for c in p.limb_choice["candidates"]}
    assert p.limb == "right_hand" and p.limb_choice["runner_up"] == "right_foot"
    assert margins["right_hand"] > margins["right_foot"] > 0


def test_auto_away_from_the_wall_keeps_the_feet_choice():
    """env1 has no hand surface: the record is the feet's alone. In env3 the wall is in
    the arm's reach of the standing VH, so the right hand is a candidate, but a push away
    from it keeps env1's foot step."""
    v = [-0.6, 0.1, 0.0]
    p1 = plan("env1", [-0.02, 0.05, 0.86], v, limb="auto")
    assert set(p1.limb_choice) == {"criterion", "candidates", "chosen", "runner_up"}
    assert [c["limb"] for c in p1.limb_choice["candidates"]] == ["left_foot", "right_foot"]
    p3 = plan("env3", [-0.02, 0.05, 0.86], v, limb="auto")
    assert list(p3.limb_choice["hands_in_reach"]) == ["right_hand"]
    assert p3.limb == p1.limb == "left_foot"
    np.testing.assert_allclose(p3.P, p1.P, atol=1e-6)


def test_the_hand_limb_is_the_vhs():
    limb = hand_limb("left_hand")
    assert limb.kind == "hand" and limb.reach_m == hand.arm_reach_m()
    assert limb.hip_offset_from_com_m == hand.shoulder_offset_from_com_m("left_hand")


def test_a_forward_push_puts_a_hand_on_env4s_rail():
    p = plan("env4", [0.0, 0.06, 0.86], [0.0, 0.6, 0.0], limb="auto")
    assert p.limb in hand.HANDS and p.surface == "rail.top"
    assert set(p.limb_choice["hands_in_reach"]) == set(hand.HANDS)
    rail = load_environment("env4").patch("rail.top")
    assert all(rail.contains(c, tol_m=1e-6) for c in p.new_contact.vertices_world)
    assert p.P[2] == pytest.approx(0.80, abs=1e-9)


def test_a_hand_does_not_reach_across_the_body():
    """With the wall 0.4 m to the right, the COM at 0.7 m/s brings it within the left
    hand's reach ball by t_E (through the chest): that addition is refused (across_body);
    the right hand's is planned."""
    from pathlib import Path

    from pushrec_cosim.errors import PlannerInfeasible

    env = Path(__file__).parents[2] / "studies/hands/environments/env3_wall040.toml"
    with pytest.raises(PlannerInfeasible, match="beyond the body's midline") as exc:
        plan(env, COM, [0.7, 0.0, 0.0], limb="left_hand")
    assert exc.value.reason == "across_body"
    assert plan(env, COM, [0.7, 0.0, 0.0], limb="right_hand").limb == "right_hand"
