"""Patches behind a tall solid are not offered to a limb (model/blocked.py)."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.geometry.polygon import contains_point
from pushrec_cosim.model.blocked import segment_inside_length, unblocked_patches
from pushrec_cosim.model.environment import load_environment

BODY = np.array([0.02, 0.06, 0.86])


def _covered(patches, xy):
    return [p.name for p in patches if p.normal_world[2] > 0.5
            and contains_point(p.vertices_local, np.asarray(xy) - p.origin_world[:2], 0.0)]


@pytest.mark.parametrize("env", ["env1", "env2", "step15", "env4"])
def test_without_a_tall_box_the_patches_are_the_same_list(env):
    e = load_environment(env)
    patches = e.contact_patches()
    out = unblocked_patches(e, patches, BODY)
    assert len(out) == len(patches) and all(a is b for a, b in zip(out, patches, strict=True))


def test_the_ground_behind_env3s_wall_is_gone_and_the_near_side_kept():
    e = load_environment("env3")
    out = unblocked_patches(e, e.contact_patches(), BODY)
    # behind the wall (x > 0.7, in its shadow): no patch; in front of it: the ground
    for xy in [(0.9, 0.06), (1.5, 1.0), (3.0, -1.5)]:
        assert not _covered(out, xy), xy
    for xy in [(0.3, 0.06), (-1.0, 0.0), (0.9, 4.5), (0.9, -4.5)]:  # past its ends
        assert _covered(out, xy), xy
    names = {p.name for p in out}
    assert "wall.front" in names and "wall.back" not in names
    # the pieces keep their patch's name, normal and mu
    full = {p.name: p for p in e.contact_patches()}
    for p in out:
        np.testing.assert_allclose(p.normal_world, full[p.name].normal_world)
        assert p.mu == full[p.name].mu


def test_a_low_box_does_not_block():
    e = load_environment("step_and_wall")  # a 0.15 m step ahead, a 2 m wall at x 0.6..0.8
    out = unblocked_patches(e, e.contact_patches(), BODY)
    assert _covered(out, (0.0, 0.9))  # the step top, in front
    assert not _covered(out, (1.2, 0.0))  # behind the wall


def test_segment_inside_length():
    A = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    c = np.array([1.0, 0, 1, 0])  # the unit square
    assert segment_inside_length(np.array([-1.0, 0.5]), np.array([2.0, 0.5]), A, c) == \
        pytest.approx(1.0)
    assert segment_inside_length(np.array([-1.0, 0.5]), np.array([0.0, 0.5]), A, c) == 0.0
    assert segment_inside_length(np.array([-1.0, 2.0]), np.array([2.0, 2.0]), A, c) == 0.0


def test_the_foot_no_longer_steps_through_the_wall_and_the_hand_recovers():
    from pushrec_cosim.errors import PlannerInfeasible
    from pushrec_cosim.simple_model.api import plan

    with pytest.raises(PlannerInfeasible):
        plan("env3", BODY, [0.9, 0.0, 0.0], limb="right_foot")
    p = plan("env3", BODY, [0.9, 0.0, 0.0], limb="auto")
    assert p.limb == "right_hand" and p.surface == "wall.front"
    assert p.P[0] == pytest.approx(0.5)
