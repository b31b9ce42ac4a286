"""Hill's force-velocity relation of the joints' muscles (pushrec_cosim.model.muscle)."""

import numpy as np
import pytest

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.model.muscle import clip_one, hill_fraction, torque_bounds
from pushrec_cosim.plant import PyBulletPlant


def test_hill_fraction_falls_from_one_at_rest_to_zero_at_the_shortening_limit():
    f = hill_fraction(np.array([0.0, 25.0, 50.0, 80.0]), 50.0, 0.25)
    # (1 - x) / (1 + x / 0.25) at x = 0, 0.5, 1, 1 (clipped)
    assert f == pytest.approx([1.0, 0.5 / 3.0, 0.0, 0.0])
    assert hill_fraction(np.array([25.0]), 50.0, np.inf) == pytest.approx([0.5])


def test_only_concentric_torques_are_clipped():
    tau = np.array([80.0, -80.0, 80.0, 10.0, 250.0])
    v = np.array([21.0, 21.0, 0.0, 21.0, -5.0])
    effort = np.array([80.0, 80.0, 80.0, 80.0, 250.0])
    out = [clip_one(*x, 50.0, 0.25) for x in zip(tau, v, effort, strict=True)]
    cap = 80.0 * 0.58 / (1.0 + 0.42 / 0.25)          # 17.3 N m at 21 rad/s
    assert out == pytest.approx([cap, -80.0, 80.0, 10.0, 250.0])


def _wrist_rate_change(tau_wrist, **kw):
    """A right wrist flexing at 40 rad/s, one 1 ms step with ``tau_wrist`` N m: its rate change."""
    with PyBulletPlant(load_environment("env1"), **kw) as p:
        j = p.vh.joint_index("right_wrist_flexion")
        v = np.zeros(6 + p.vh.n_joints)
        v[6 + j] = 40.0
        p.reset(p.standing_q(), v)
        tau = np.zeros(p.vh.n_joints)
        tau[j] = tau_wrist
        p.step(tau, 1)
        return p.observe().v[6 + j] - 40.0


def test_the_plant_delivers_what_the_muscles_can_at_the_joints_rate():
    hill = {"muscle_max_speed_rad_s": 50.0, "muscle_curvature": 0.25}
    off = {"muscle_max_speed_rad_s": 0.0}
    free = _wrist_rate_change(0.0, **off)
    full = _wrist_rate_change(20.0, **off) - free              # 20 N m (the wrist's effort)
    assert full > 5.0                                          # rad/s in 1 ms
    ratio = 0.2 / (1.0 + 0.8 / 0.25)                           # Hill at 40 of 50 rad/s: 0.048
    assert (_wrist_rate_change(20.0, **hill) - free) / full == pytest.approx(ratio, rel=0.1)
    braking = _wrist_rate_change(-20.0, **hill) - free         # against the rate: all of it
    assert braking / full == pytest.approx(-1.0, rel=0.02)


def test_the_qp_torque_bounds_shrink_on_the_side_the_joint_turns_to():
    effort = np.array([80.0, 80.0, 250.0])
    lo, hi = torque_bounds(effort, np.array([21.0, -21.0, 0.0]), 50.0, 0.25)
    cap = 80.0 * 0.58 / (1.0 + 0.42 / 0.25)
    assert hi == pytest.approx([cap, 80.0, 250.0])
    assert lo == pytest.approx([-80.0, -cap, -250.0])
    lo, hi = torque_bounds(effort, np.array([21.0, -21.0, 0.0]), 0.0, 0.25)   # off
    assert (lo, hi) == (pytest.approx(-effort), pytest.approx(effort))
