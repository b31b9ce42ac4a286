"""The velocity-acceleration barrier of the joint-limit bounds (JointLimits.braking_accel)."""

import numpy as np

from pushrec_cosim.wbc.qp import JointLimits, joint_limit_bounds


def _limits(**kw) -> JointLimits:
    return JointLimits(q_min=np.array([-1.0]), q_max=np.array([1.0]), tau_max=np.array([10.0]),
                       **kw)


def test_barrier_brakes_a_fast_joint_before_the_position_horizon_does():
    dt = 0.01
    q, v = np.array([0.0]), np.array([20.0])        # 1 rad from the limit at 20 rad/s
    _, hi_off, _, _ = joint_limit_bounds(_limits(braking_accel=0.0), q, v, dt)
    _, hi_on, _, _ = joint_limit_bounds(_limits(braking_accel=None), q, v, dt)
    assert hi_off[0] > 0.0                          # the horizon still lets it speed up
    d = 1.0 - dt * 20.0
    assert np.isclose(hi_on[0], max((np.sqrt(2.0 * 200.0 * d) - 20.0) / dt, -200.0))
    assert hi_on[0] < 0.0                           # the barrier already brakes
    # then the joint stops before its limit under the bounds with deceleration <= cap
    q, v, qmax = 0.0, 20.0, 0.0
    lim = _limits(braking_accel=None)
    for _ in range(200):
        lo, hi, _, _ = joint_limit_bounds(lim, np.array([q]), np.array([v]), dt)
        a = float(np.clip(0.0, lo[0], hi[0]))       # the least acceleration allowed
        v += dt * a
        q += dt * v
        qmax = max(qmax, q)
    assert qmax <= 1.0 + 1e-6
    assert abs(v) < 1.0


def test_barrier_is_loose_far_from_the_limits_and_symmetric():
    dt = 0.01
    lo, hi, soft_lo, soft_hi = joint_limit_bounds(_limits(braking_accel=None), np.array([0.0]),
                                                  np.array([0.0]), dt)
    assert lo[0] <= -200.0 and hi[0] >= 200.0
    assert not soft_lo[0] and not soft_hi[0]
    on = _limits(braking_accel=None)
    lo_n, _, _, _ = joint_limit_bounds(on, np.array([0.0]), np.array([-20.0]), dt)
    _, hi_p, _, _ = joint_limit_bounds(on, np.array([0.0]), np.array([20.0]), dt)
    assert np.isclose(lo_n[0], -hi_p[0])


def test_barrier_is_off_by_default():
    """Default: the position horizon only (the barrier broke libcosim's Table IV run)."""
    q, v, dt = np.array([0.0]), np.array([20.0]), 0.01
    on = joint_limit_bounds(_limits(braking_accel=None), q, v, dt)[1]
    off = joint_limit_bounds(_limits(braking_accel=0.0), q, v, dt)[1]
    default = joint_limit_bounds(_limits(), q, v, dt)[1]
    assert np.array_equal(default, off) and not np.array_equal(default, on)
