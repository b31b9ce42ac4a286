"""The planner in front of a box (studies/environments/step15.toml): P on the box's top or
on the ground in front of it, never on the ground under it.

The ground patch is cut by the box's footprint (pushrec_cosim.model.environment); without
the cut, the push of 0.5 m/s plans P on the ground inside the box."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.config.defaults import OBSTACLE_CLEARANCE_M
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import table1_contacts
from pushrec_cosim.simple_model.landing_region import landing_region_from_t_br
from pushrec_cosim.simple_model.support_change import SupportChangeConfig, default_limb

BOX_X, BOX_Y, TOP = (-1.0, 1.0), (0.25, 1.25), 0.15
COM = [0.0, 0.11, 0.86]


def _sole_hits_box(P: np.ndarray) -> bool:
    """The sole at P (level, world axes) overlaps the box's volume."""
    sole = bg.sole_rectangle_local() + P[:2]
    overlaps_xy = (sole[:, 0].max() > BOX_X[0] and sole[:, 0].min() < BOX_X[1]
                   and sole[:, 1].max() > BOX_Y[0] and sole[:, 1].min() < BOX_Y[1])
    return overlaps_xy and P[2] < TOP - 1e-6


@pytest.fixture(scope="module")
def step15():
    return load_environment("step15")


@pytest.mark.parametrize("vy", [0.5, 0.83])
def test_p_is_on_the_step_or_in_front_never_inside(step15, vy):
    p = plan(step15, COM, [0.01, vy, 0.0])
    assert p.P is not None and not _sole_hits_box(p.P)
    if p.surface == "step.top":
        assert p.P[2] == pytest.approx(TOP)
    else:
        assert p.surface.startswith("ground") and p.P[1] + bg.SOLE_TOE_M <= BOX_Y[0] + 1e-9


def test_no_feasible_landing_point_under_the_box(step15):
    lr = landing_region_from_t_br(table1_contacts(79.0), 79.0, np.array(COM),
                                  np.array([0.01, 0.5, 0.0]), step15.contact_patches(),
                                  default_limb(), 0.2, SupportChangeConfig(), spacing_m=0.1)
    ground = [k for k in lr.points_world if k.startswith("ground")]
    assert "step.top" in lr.feasible_points() and len(lr.feasible_points()["step.top"])
    for name in ground:
        for P in lr.points_world[name]:  # every tested ground sample keeps the sole off
            assert not _sole_hits_box(P), (name, P)
            assert P[1] + bg.SOLE_TOE_M <= BOX_Y[0] - OBSTACLE_CLEARANCE_M + 1e-9 or \
                P[1] - bg.SOLE_HEEL_M >= BOX_Y[1] or abs(P[0]) > 1.0
