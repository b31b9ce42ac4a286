"""The swing path around the stance leg (pushrec_cosim.wbc.swing.around_stance)."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.model.body_geometry import stance_keep_out_local
from pushrec_cosim.wbc.swing import (
    SwingTrajectory,
    around_stance,
    path_depth,
    stance_keep_out,
)

C = 0.02
KEEP_OUT = stance_keep_out(np.array([0.1, 0.0, 0.0]), np.eye(3), C)   # right foot stance


def _traj(target, start=(-0.1, 0.0, 0.0)) -> SwingTrajectory:
    return SwingTrajectory(np.array(start, float), np.eye(3), np.array(target, float),
                           np.eye(3), lift_off_s=0.1, duration_s=0.2)


def test_keep_out_box_is_the_two_footprints_apart():
    assert stance_keep_out_local(C) == pytest.approx((0.12, 0.24, 0.24))
    d = KEEP_OUT.depth(np.array([[0.1, 0.0, 0.0], [-0.02, 0.0, 0.0], [0.15, 0.24, 0.0]]))
    assert d[0] == pytest.approx(0.12) and d[1] == pytest.approx(0.0, abs=1e-12)
    assert d[2] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("target", [(-0.1, 0.6, 0.05), (-0.1, -0.35, 0.0),
                                    (-0.38, 0.32, 0.0), (-0.3, 0.0, 0.0)])
def test_ordinary_steps_are_bit_identical(target):
    plain = _traj(target)
    bent = around_stance(_traj(target), KEEP_OUT)
    assert bent.stagger == 1.0 and bent.sagittal_world is None
    for t in np.linspace(0.0, 0.4, 81):
        a, b = plain.sample(t), bent.sample(t)
        for x, y in ((a.position, b.position), (a.velocity, b.velocity),
                     (a.acceleration, b.acceleration), (a.rotation, b.rotation)):
            assert np.array_equal(x, y)
    assert around_stance(plain, None) is plain


@pytest.mark.parametrize("target", [(0.25, 0.26, -0.005), (0.3, -0.25, -0.005),
                                    (0.15, 0.3, 0.0)])
def test_crossovers_go_around_the_stance_leg(target):
    straight = _traj(target)
    assert path_depth(straight, KEEP_OUT) > 0.02       # the straight path goes through
    bent = around_stance(straight, KEEP_OUT)
    assert 0.5 <= bent.stagger < 1.0
    ts = np.linspace(bent.lift_off_s, bent.end_s, 2001)
    pos = np.array([bent.sample(t).position for t in ts])
    assert np.max(KEEP_OUT.depth(pos)) <= 1e-9
    s = (ts - bent.lift_off_s) / bent.duration_s
    np.testing.assert_allclose(bent.positions(s), pos, atol=1e-12)   # the checked path
    np.testing.assert_allclose(pos[0], straight.start_position, atol=1e-15)
    np.testing.assert_allclose(pos[-1], target, atol=1e-15)
    for t in (bent.lift_off_s, bent.end_s):
        s = bent.sample(t)
        assert np.allclose(s.velocity, 0.0, atol=1e-12)
        assert np.allclose(s.acceleration, 0.0, atol=1e-9)


def test_bent_path_is_twice_continuously_differentiable():
    bent = around_stance(_traj((0.25, 0.26, 0.0)), KEEP_OUT)
    a, T, t0 = bent.stagger, bent.duration_s, bent.lift_off_s
    h = 1e-7
    for s in np.concatenate([np.linspace(0.01, 0.99, 37), [1 - a, a]]):
        t = t0 + s * T
        lo, mid, hi = bent.sample(t - h), bent.sample(t), bent.sample(t + h)
        np.testing.assert_allclose((hi.position - lo.position) / (2 * h), mid.velocity[:3],
                                   atol=1e-5)
        np.testing.assert_allclose((hi.velocity - lo.velocity) / (2 * h),
                                   mid.acceleration, atol=5e-2)
        # no jump of the acceleration at the breakpoints of the two laws
        np.testing.assert_allclose(hi.acceleration, lo.acceleration, atol=1e-2)


def test_the_gentlest_clear_stagger_is_chosen():
    bent = around_stance(_traj((0.25, 0.26, 0.0)), KEEP_OUT)
    from dataclasses import replace
    gentler = replace(bent, stagger=round(bent.stagger + 0.025, 3))
    assert path_depth(gentler, KEEP_OUT) > 0.0


def test_stagger_is_validated():
    with pytest.raises(ValueError, match="stagger"):
        SwingTrajectory(np.zeros(3), np.eye(3), np.ones(3), np.eye(3), 0.0, 0.2, stagger=0.4)
    with pytest.raises(ValueError, match="sagittal"):
        SwingTrajectory(np.zeros(3), np.eye(3), np.ones(3), np.eye(3), 0.0, 0.2, stagger=0.8)
