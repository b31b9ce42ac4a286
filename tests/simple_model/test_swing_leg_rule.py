"""The planner's swing-leg rule: no landing that makes the swing leg pass through the
stance leg (pushrec_cosim.simple_model.support_change.separating_halfplanes)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pushrec_cosim.geometry.polygon import counterclockwise, halfplanes_of_polygon
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.support_change import default_limb, separating_halfplanes
from pushrec_cosim.simple_model.timeline import TimelineConfig

C = 0.02  # the default clearance of the rule, m
R2_FLAT = np.eye(3)[:, :2]


def _stance(origin=(0.1, 0.0, 0.0), yaw_deg=0.0) -> ContactSurface:
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return ContactSurface("right_foot", np.asarray(origin, float), rot,
                          bg.sole_rectangle_local(), 0.8, 775.0)


def _edges(ref):
    return halfplanes_of_polygon(counterclockwise(ref.vertices_world[:, :2]))


def _allowed(P_xy, ref, limb, r2=R2_FLAT) -> bool:
    return any(g @ np.asarray(P_xy) >= h - 1e-12
               for g, h in separating_halfplanes(ref, limb, r2, _edges(ref)))


def test_the_default_limb_has_the_rule_with_the_vh_footprint():
    limb = default_limb()
    assert limb.swing_leg_clearance_m == pytest.approx(C)
    assert limb.leg_footprint_m == (0.05, 0.05, 0.17)  # sole widened to the shank radius


def test_without_the_rule_the_candidates_are_the_stance_edges():
    ref, limb = _stance(), replace(default_limb(), swing_leg_clearance_m=None)
    seps = separating_halfplanes(ref, limb, R2_FLAT, _edges(ref))
    assert len(seps) == 4
    assert _allowed((0.1 + 0.09 + limb.clearance_m + 1e-9, 0.0), ref, limb)  # lateral beside


@pytest.mark.parametrize("P, ok, why", [
    ((-0.1, 0.0), True, "the standing position, medial"),
    ((-0.02, 0.0), True, "medial, footprints 0.1 m + clearance apart"),
    ((-0.01, 0.0), False, "medial, within the clearance of the stance leg's corridor"),
    ((0.30, 0.06), False, "lateral beside the stance foot: through the stance leg"),
    ((0.30, 0.23), False, "lateral, heel 1 cm short of the toe + clearance"),
    ((0.30, 0.24), True, "crossover in front: heel 0.05 behind P, toe 0.17 + 0.02"),
    ((0.30, -0.24), True, "crossover behind: toe 0.17 ahead of P, heel 0.05 + 0.02"),
    ((0.30, -0.23), False, "crossover behind, 1 cm short"),
    ((0.10, 0.5), True, "straight ahead of the stance foot"),
])
def test_hand_made_landings_of_the_left_foot(P, ok, why):
    assert _allowed(P, _stance(), default_limb("left_foot")) is ok, why


def test_the_rule_is_mirrored_for_the_right_foot():
    ref = _stance(origin=(-0.1, 0.0, 0.0))
    limb = default_limb("right_foot")
    assert _allowed((0.02, 0.0), ref, limb) and not _allowed((0.01, 0.0), ref, limb)
    assert not _allowed((-0.30, 0.06), ref, limb)
    assert _allowed((-0.30, 0.24), ref, limb)


def test_the_rule_turns_with_the_stance_foot():
    yaw = 30.0
    ref = _stance(yaw_deg=yaw)
    t1 = np.array([np.cos(np.radians(yaw)), np.sin(np.radians(yaw))])
    t2 = np.array([-t1[1], t1[0]])
    o = ref.origin_world[:2]
    # a swing sole turned like the stance one (a patch frame of the same yaw)
    r2 = ref.rotation_world[:, :2]
    limb = default_limb()
    assert _allowed(o + 0.24 * t2 + 0.2 * t1, ref, limb, r2)
    assert not _allowed(o + 0.23 * t2 + 0.2 * t1, ref, limb, r2)
    assert _allowed(o - 0.12 * t1, ref, limb, r2)
    assert not _allowed(o - 0.11 * t1, ref, limb, r2)


def test_a_push_to_the_right_gives_a_crossover_in_front_not_beside():
    com, vel = (0.02, 0.06, 0.86), (0.55, 0.0, 0.0)
    cfg = TimelineConfig(max_support_changes=1)
    old = plan("env1", com, vel, config=cfg,
               limb=replace(default_limb(), swing_leg_clearance_m=None))
    new = plan("env1", com, vel, config=cfg)
    assert old.support_change and new.support_change
    # without the rule: beside the stance foot, the swing leg through the stance leg
    assert old.P[0] > 0.1 + 0.09 and abs(old.P[1]) < 0.1
    # with it: entirely in front of the stance toe (or behind its heel) by the clearance
    assert new.P[0] > 0.1 and (new.P[1] >= 0.24 - 1e-6 or new.P[1] <= -0.24 + 1e-6)
