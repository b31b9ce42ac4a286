"""The QP's robustness measures (module docstrings of pushrec_cosim.wbc.qp / .controller):
soft joint limits, COP margin, minimum normal force, contact velocity gain, energy horizon.
Each is off at build_qp's defaults; these tests switch them on one at a time."""

import dataclasses

import numpy as np
import pytest

from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.dynamics import DynamicsComputer
from pushrec_cosim.wbc.qp import JointLimits, QPSolver, QPWeights, build_qp, residuals

DT = 0.01


def _state(test_model, seed=0):
    rng = np.random.default_rng(seed)
    model = test_model.model
    q = test_model.q_standing.copy()
    q[7:] += rng.normal(scale=0.02, size=model.nv - 6)
    v = rng.normal(scale=0.1, size=model.nv)
    return q, v


def _build(test_model, q, v, *, margin=0.0, limits=None, weights=None, **kw):
    model = test_model.model
    frames = test_model.sole_frames
    terms = DynamicsComputer(model, list(frames.values())).compute(q, v)
    contacts = {k: (frames[k], SupportSurface(cop_margin_m=margin)) for k in sorted(frames)}
    limits = limits or JointLimits(q_min=np.array(model.lowerPositionLimit[7:]),
                                   q_max=np.array(model.upperPositionLimit[7:]),
                                   tau_max=np.array(model.effortLimit[6:]))
    p = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts, limits=limits,
                 weights=weights or QPWeights(), **kw)
    return p, terms


def _x(res, p):
    s = np.array([res.joint_limit_slack.get(int(j), 0.0) for j in p.soft_joints])
    return np.concatenate([res.vdot, res.lam, s])


@pytest.mark.parametrize("solver", ["daqp", "proxsuite"])
def test_joint_beyond_its_limit_gets_a_slack_and_the_qp_stays_feasible(test_model, solver):
    model = test_model.model
    q, v = _state(test_model)
    j = 3                                   # an actuated joint, pushed past its lower limit
    q[7 + j] = model.lowerPositionLimit[7 + j] - 0.05
    v[6 + j] = -2.0                         # and still moving outwards
    p, _ = _build(test_model, q, v)
    assert j in p.soft_joints.tolist()
    res = QPSolver(solver).solve(p)
    r = residuals(p, _x(res, p))
    assert max(r.values()) <= 1e-6
    # the bound asks for a positive acceleration (accel_cap); with slack the row holds
    k = p.soft_joints.tolist().index(j)
    assert res.vdot[6 + j] + p.soft_sign[k] * res.joint_limit_slack.get(j, 0.0) \
        >= p.l[model.nv - 6 + k] - 1e-6
    # slack_weight = 0: the same bound is hard (no slack variable)
    hard = dataclasses.replace(
        JointLimits(q_min=np.array(model.lowerPositionLimit[7:]),
                    q_max=np.array(model.upperPositionLimit[7:]),
                    tau_max=np.array(model.effortLimit[6:])), slack_weight=0.0)
    p_hard, _ = _build(test_model, q, v, limits=hard)
    assert p_hard.soft_joints.size == 0 and p_hard.n == p.n - p.soft_joints.size


def test_cop_margin_and_minimum_normal_force(test_model):
    q, v = _state(test_model, 1)
    margin, f_min = 0.02, 50.0
    p, terms = _build(test_model, q, v, margin=margin, min_normal_force_N=f_min)
    res = QPSolver("daqp").solve(p)
    for limb, frame in zip(p.contacts, p.frames, strict=True):
        fs = terms.frames[frame]
        w = res.wrenches[limb]
        assert np.array([0.0, 0.0, 1.0]) @ w[:3] >= f_min - 1e-6   # surface normal
        ns = fs.rotation_world[:, 2]                                # corners: sole plane
        cop = fs.rotation_world.T @ (np.cross(ns, w[3:]) / (ns @ w[:3]))
        assert abs(cop[0]) <= 0.045 - margin + 1e-6
        assert -0.05 + margin - 1e-6 <= cop[1] <= 0.17 - margin + 1e-6


def test_contact_velocity_gain_brings_a_moving_contact_to_rest(test_model):
    q, v = _state(test_model, 2)
    k_c = 10.0
    p, terms = _build(test_model, q, v, contact_velocity_gain=k_c)
    res = QPSolver("daqp").solve(p)
    for frame in p.frames:
        fs = terms.frames[frame]
        np.testing.assert_allclose(fs.jacobian @ res.vdot + fs.drift,
                                   -k_c * fs.twist_world, atol=1e-6)


def test_energy_horizon_of_one_period_is_the_default(test_model):
    q, v = _state(test_model, 3)
    p0, _ = _build(test_model, q, v)
    p1, _ = _build(test_model, q, v, weights=QPWeights(energy_horizon_s=DT))
    np.testing.assert_array_equal(p0.H, p1.H)
    np.testing.assert_array_equal(p0.g, p1.g)
    # a longer horizon weighs the quadratic (velocity-creating) part more
    p2, _ = _build(test_model, q, v, weights=QPWeights(energy_horizon_s=2 * DT))
    nv = p0.nv
    d0, d2 = np.diag(p0.H)[:nv], np.diag(p2.H)[:nv]
    assert np.all(d2 >= d0 - 1e-12) and d2.sum() > 3.5 * d0.sum()
