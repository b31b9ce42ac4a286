"""The swing sole's apex over the boxes between its start and P (step15: a 0.15 m box whose
near edge is 0.25 m ahead of the ankles, x from -1 to 1 m)."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.config.defaults import SWING_OBSTACLE_MARGIN_M as MARGIN
from pushrec_cosim.geometry import signed_area
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.model.swing_clearance import (
    swept_sole_region,
    swing_apex_height,
    swing_obstacles,
)

LEFT = np.array([-0.1, 0.0, 0.0])


@pytest.fixture(scope="module")
def step15():
    return load_environment("step15")


def test_onto_the_step_the_sole_rises_over_its_top(step15):
    P = np.array([-0.107, 0.672, 0.15])
    assert swing_apex_height(step15, LEFT, P) == pytest.approx(0.15 + MARGIN)
    (box,) = swing_obstacles(step15, LEFT, P)
    assert box.name == "step" and box.top_z_m == pytest.approx(0.15)


def test_in_front_of_the_step_nothing_is_in_the_way(step15):
    # the toe stops 0.25 - 0.05 - 0.17 = 0.03 m short of the box
    assert swing_apex_height(step15, LEFT, np.array([-0.1, 0.05, 0.0])) == 0.0
    # one mm further and the toe passes over the edge
    ahead = 0.25 - bg.SOLE_TOE_M + 0.001
    assert swing_apex_height(step15, LEFT, np.array([-0.1, ahead, 0.0])) == pytest.approx(
        0.15 + MARGIN)


def test_a_sideways_step_beside_the_box_does_not_rise():
    env = load_environment("step_and_wall")  # the wall from x = 0.6 m
    assert swing_apex_height(env, np.array([0.1, 0.0, 0.0]), np.array([0.4, 0.0, 0.0])) == 0.0
    # the sole's half-width is in the swept region: 0.6 - 0.045 + 1 mm
    x = 0.6 - bg.SOLE_HALF_WIDTH_M + 0.001
    assert swing_apex_height(env, np.array([0.1, 0.0, 0.0]), np.array([x, 0.0, 0.0])) \
        == pytest.approx(2.0 + MARGIN)


def test_the_apex_is_above_the_start(step15):
    """From the step's top down to the ground: the step is level with the start."""
    start = np.array([-0.1, 0.6, 0.15])
    assert swing_apex_height(step15, start, np.array([-0.1, 1.5, 0.0])) == pytest.approx(MARGIN)
    assert swing_apex_height(step15, start, np.array([-0.1, 1.5, 0.0]), margin_m=0.0) == 0.0


def test_the_swept_region_is_the_hull_of_the_two_soles():
    r = swept_sole_region(LEFT, np.array([-0.1, 0.5, 0.0]))
    length = 0.5 + bg.SOLE_HEEL_M + bg.SOLE_TOE_M
    assert signed_area(r) == pytest.approx(length * 2 * bg.SOLE_HALF_WIDTH_M)
    yaw = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # toes to -x
    turned = swept_sole_region(LEFT, LEFT, target_rotation=yaw)
    assert turned[:, 0].min() == pytest.approx(-0.1 - bg.SOLE_TOE_M)


def test_the_sole_is_over_the_step_from_its_toe_reaching_the_edge(step15):
    P = np.array([-0.1, 0.672, 0.15])
    (box,) = swing_obstacles(step15, LEFT, P)
    # the toe (0.17 m ahead of the ankle) reaches y = 0.25 after 0.08 m of 0.672 m
    assert box.enter_fraction == pytest.approx((0.25 - bg.SOLE_TOE_M) / 0.672)
    assert box.exit_fraction == 1.0
    # crossing the whole box: the heel leaves y = 1.25 at ankle y = 1.30 of 1.5 m
    (box,) = swing_obstacles(step15, LEFT, np.array([-0.1, 1.5, 0.0]))
    assert box.exit_fraction == pytest.approx((1.25 + bg.SOLE_HEEL_M) / 1.5)
