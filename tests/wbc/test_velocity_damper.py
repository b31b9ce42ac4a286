"""The joint speed bound of the joint-limit bounds (JointLimits.velocity_max)."""

import numpy as np

from pushrec_cosim.model.joint_limits import VELOCITY_LIMIT_RAD_S
from pushrec_cosim.wbc.qp import JointLimits, joint_limit_bounds


def _limits(**kw) -> JointLimits:
    return JointLimits(q_min=np.array([-10.0]), q_max=np.array([10.0]),
                       tau_max=np.array([10.0]), **kw)


def test_the_damper_bound_is_the_closed_form_inside_the_cap():
    dt, tv, vmax = 0.01, 0.05, 15.0
    lim = _limits(velocity_max=vmax, velocity_horizon_s=tv)
    v = np.array([10.0])
    lo, hi, _, _ = joint_limit_bounds(lim, np.array([0.0]), v, dt)
    assert np.isclose(hi[0], (vmax - 10.0) / tv)               # 100 rad/s^2
    assert lo[0] <= -200.0                                      # the cap, far away
    # a joint above the bound must slow down (at most at the cap's rate)
    lo, hi, _, _ = joint_limit_bounds(lim, np.array([0.0]), np.array([40.0]), dt)
    assert np.isclose(hi[0], -200.0) and lo[0] <= hi[0]


def test_a_joint_driven_at_full_acceleration_never_exceeds_the_bound():
    """Integrate the joint at the largest acceleration the bounds allow: the speed
    approaches v_max from below (first-order, time constant T_v) and stays below it."""
    dt, vmax = 0.01, 15.0
    lim = _limits(velocity_max=vmax)
    q, v, vpeak = 0.0, 0.0, 0.0
    for _ in range(100):
        _, hi, _, _ = joint_limit_bounds(lim, np.array([q]), np.array([v]), dt)
        v += dt * float(hi[0])
        q += dt * v
        vpeak = max(vpeak, v)
    assert vpeak <= vmax + 1e-9
    assert vpeak > 0.95 * vmax


def test_no_bound_by_default_and_the_run_uses_the_urdf_value():
    q, v, dt = np.array([0.0]), np.array([30.0]), 0.01
    off = joint_limit_bounds(_limits(), q, v, dt)
    assert off[1][0] > 0.0                                      # speeds up freely
    on = joint_limit_bounds(_limits(velocity_max=VELOCITY_LIMIT_RAD_S), q, v, dt)
    assert on[1][0] < 0.0
    assert VELOCITY_LIMIT_RAD_S == 15.0
