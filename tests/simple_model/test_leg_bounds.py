"""The support change keeps the legs physical over the whole post-step
(pushrec_cosim.simple_model.support_change.leg_bounds): every foot within leg reach of its
hip and the COM above the height where the pelvis reaches the run monitor's fall height."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pushrec_cosim.config.constants import FALL_PELVIS_HEIGHT_M
from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.support_change import (
    SupportChangeConfig,
    default_limb,
    leg_bounds,
    solve_support_change,
)

MASS = 79.0
TOL = 1e-6
STANCE = ContactSurface("right_foot", np.array([0.1, 0.0, 0.0]), np.eye(3),
                        bg.sole_rectangle_local(), 0.8, MASS * 9.81)
LIMB = default_limb("left_foot")
#: COM states at t_E (position m, velocity m/s), from mild to beyond one step
STATES = [((0.0, 0.15, 0.84), (0.0, v, -0.05)) for v in (0.6, 0.9, 1.2, 1.5)] + \
         [((-0.05, 0.06, 0.84), (-v, 0.0, -0.05)) for v in (0.6, 0.9, 1.2)]


def _plan(X, V, bounded: bool):
    cfg = SupportChangeConfig(leg_bounds=bounded)
    patches = load_environment("env1").contact_patches()
    try:
        return solve_support_change([STANCE], MASS, np.array(X), np.array(V), patches, LIMB, cfg)
    except PlannerInfeasible:
        return None


def _violation(res) -> float:
    """The largest violation (m) of the leg bounds over the periods after t_E."""
    legs = leg_bounds([STANCE, res.contact])
    worst = 0.0
    for X in res.com_world[1:]:
        worst = max(worst, legs.min_com_height_m - X[2])
        for a, hip, r in zip(legs.ankles_world, legs.hip_offsets_world, legs.reaches_m,
                             strict=True):
            worst = max(worst, float(np.linalg.norm(a - (X + hip))) - r)
    return worst


def test_the_bounds_are_the_vh_legs_and_the_fall_height():
    vh = build_vh()
    legs = leg_bounds([STANCE])
    assert legs.reaches_m[0] == pytest.approx(vh.limbs["right_foot"].reach_m)
    assert legs.ankles_world[0] == pytest.approx([0.1, 0.0, bg.ANKLE_HEIGHT_M])
    # standing, the COM is above the pelvis origin by the same amount as at the fall height
    assert legs.min_com_height_m - FALL_PELVIS_HEIGHT_M == pytest.approx(
        vh.com_position_world_m[2] - vh.standing_base_position_m[2])
    # a contact that is not a foot is not bounded
    hand = replace(STANCE, name="left_hand")
    assert not np.isfinite(leg_bounds([hand]).reaches_m[0])


@pytest.mark.parametrize("X, V", STATES)
def test_a_bounded_plan_keeps_the_legs_within_reach_and_the_com_high(X, V):
    res = _plan(X, V, bounded=True)
    if res is not None:
        assert _violation(res) <= TOL


def test_without_the_bounds_some_plan_breaks_them():
    """The bounds matter: the paper's constraints alone plan a stance the legs cannot hold
    (or one whose pelvis is at the fall height) for some of the states above."""
    broken = [_violation(r) for X, V in STATES if (r := _plan(X, V, bounded=False)) is not None]
    assert max(broken) > 1e-3
