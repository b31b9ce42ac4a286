"""The swing path over an obstacle: raised and staggered (rise first) until the sole stays
above the obstacle's height over the part of the travel where it is over it."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.wbc.swing import SwingTrajectory, over_depth, over_obstacle

START = np.array([-0.1, 0.0, 0.0])
P_TOP = np.array([-0.147, 0.664, 0.145])  # on a 0.15 m step, 5 mm below its top


def _traj(target=P_TOP):
    return SwingTrajectory(START, np.eye(3), target, np.eye(3), 0.1, 0.2, clearance_m=0.05)


def test_a_clear_path_is_returned_unchanged():
    tr = _traj(np.array([-0.1, 0.4, 0.0]))
    assert over_obstacle(tr, -1.0, 0.0, 1.0) is tr


def test_the_path_over_a_step_edge_clears_it():
    tr = _traj()
    assert over_depth(tr, 0.18, 0.12, 0.45) > 0.1  # the straight path hits the edge
    up = over_obstacle(tr, 0.18, 0.12, 0.45)
    assert over_depth(up, 0.18, 0.12, 0.45) <= 0.0
    # same ends, continuous: it still starts at the start and lands on P
    s = np.array([0.0, 1.0])
    assert up.positions(s) == pytest.approx(np.array([START, P_TOP]), abs=1e-12)
    # the sample's velocity and acceleration vanish at both ends
    for t in (up.lift_off_s, up.end_s):
        smp = up.sample(t)
        assert np.abs(smp.velocity[:3]).max() < 1e-9
        assert np.abs(smp.acceleration[:3]).max() < 1e-6


def test_the_positions_and_the_sample_agree():
    up = over_obstacle(_traj(), 0.18, 0.12, 0.45)
    for s in np.linspace(0.0, 1.0, 11):
        t = up.lift_off_s + s * up.duration_s
        assert up.sample(t).position == pytest.approx(up.positions(np.array([s]))[0],
                                                      abs=1e-9)
