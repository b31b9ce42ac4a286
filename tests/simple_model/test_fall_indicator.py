"""Fall indicator: coplanar consistency with the capture point, and the small push."""

from __future__ import annotations

import math

import numpy as np

from pushrec_cosim.geometry.polygon import halfplanes_of_polygon
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import table1_contacts
from pushrec_cosim.simple_model.fall_indicator import FallIndicatorConfig, solve_fall_indicator

M = 79.0
#: Band (m) around the support-polygon boundary where the discretised fall indicator
#: (T = 0.02 s, the moment imposed at the start of each period) may disagree with the
#: continuous capture-point test.
BAND_M = 0.02


def test_agrees_with_capture_point_on_level_ground():
    contacts = table1_contacts(M)
    com = np.array([0.0, 0.06, 0.86])
    omega = math.sqrt(9.81 / com[2])
    hull = np.array([[-0.145, -0.05], [0.145, -0.05], [0.145, 0.17], [-0.145, 0.17]])
    a, b = halfplanes_of_polygon(hull)
    cfg = FallIndicatorConfig(period_s=0.02, hold_height=True)
    compared = skipped = 0
    for vx in np.linspace(-0.8, 0.8, 17):
        for vy in np.linspace(-0.8, 0.8, 17):
            if abs(vx) + abs(vy) < 1e-9:
                continue
            cp = com[:2] + np.array([vx, vy]) / omega
            margin = float(np.max(a @ cp - b))  # > 0: capture point outside
            if abs(margin) < BAND_M:
                skipped += 1
                continue
            res = solve_fall_indicator(contacts, M, com, np.array([vx, vy, 0.0]), cfg)
            assert res.support_change == (margin > 0), (vx, vy, margin, res.reason)
            compared += 1
    assert compared > 200 and skipped < 60


def test_small_forward_push_needs_no_support_change():
    p = plan("env1", (0.0, 0.0, 0.86), (0.0, 0.1, 0.0))
    assert not p.support_change and p.P is None and p.status == "stable"


def test_a_measured_vertical_velocity_is_taken_as_the_papers_negligible_one():
    """With hold_height, a sinking COM (re-planning reads measured states) is judged by its
    horizontal motion: a still COM sinking at 0.3 m/s needs no step, as a still one."""
    contacts = table1_contacts(79.0)
    com = np.array([0.0, 0.06, 0.86])
    for vel in ([0.0, 0.05, -0.3], [0.0, 0.05, 0.0]):
        res = solve_fall_indicator(contacts, 79.0, com, np.array(vel))
        assert res.status == "stable" and res.reason == "stopped_inside"
