"""The relaxed QP (pushrec_cosim.wbc.qp.relax): always feasible, hard rows kept, and the
same answer as the normal QP when that one is feasible."""

import dataclasses

import numpy as np
import pytest
from helpers.qp_checks import perturbed_state, position_limits

from pushrec_cosim.errors import ControllerQPFailed
from pushrec_cosim.wbc import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.dynamics import DynamicsComputer
from pushrec_cosim.wbc.qp import (
    QPSolver,
    QPWeights,
    build_qp,
    build_relaxed_qp,
    installed_solvers,
    joint_limit_bounds,
)

DT = 0.01
SOLVERS = [s for s in ("daqp", "clarabel") if s in installed_solvers()]


def _setup(test_model, seed=0, margin=0.02):
    q, v, terms = perturbed_state(test_model, np.random.default_rng(seed), 0.1)
    frames = test_model.sole_frames
    contacts = {k: (frames[k], SupportSurface(cop_margin_m=margin)) for k in sorted(frames)}
    limits = position_limits(test_model.model)
    kw = dict(time_s=0.0, dt=DT, contacts=contacts, limits=limits, weights=QPWeights(),
              contact_velocity_gain=10.0)
    return q, v, terms, kw


def _check_hard_rows(p, res, terms, tau_max):
    """Floating-base dynamics, torque bounds, friction pyramid (unshrunk sole)."""
    gen = sum(terms.frames[f].jacobian.T @ res.wrenches[k]
              for k, f in zip(p.contacts, p.frames, strict=True))
    lhs = terms.M @ res.vdot + terms.h
    rhs = np.concatenate([np.zeros(6), res.tau]) + gen
    assert np.abs(lhs - rhs).max() <= 1e-8 * max(1.0, np.abs(lhs).max())
    assert np.all(np.abs(res.tau) <= tau_max * (1 + 1e-6) + 1e-4)   # DAQP: ~1e-5 N m
    assert res.lam.min() >= -1e-5       # DAQP bound tolerance on kN-sized intensities
    for k, f in zip(p.contacts, p.frames, strict=True):
        force, torque = res.wrenches[k][:3], res.wrenches[k][3:]
        fn = force[2]
        assert fn >= -1e-6
        assert np.linalg.norm(force[:2]) <= 0.8 * fn + 1e-6
        if fn > 1.0:
            R = terms.frames[f].rotation_world
            cop = R.T @ (np.cross(R[:, 2], torque) / (R[:, 2] @ force))
            assert abs(cop[0]) <= 0.045 + 1e-6 and -0.05 - 1e-6 <= cop[1] <= 0.17 + 1e-6


@pytest.mark.parametrize("solver", SOLVERS)
def test_relaxed_qp_equals_the_normal_one_when_that_is_feasible(test_model, solver):
    q, v, terms, kw = _setup(test_model)
    kw["min_normal_force_N"] = 50.0
    hard = QPSolver(solver).solve(build_qp(terms, v, q[7:], **kw))
    p = build_relaxed_qp(terms, v, q[7:], **kw)
    res = QPSolver(solver).solve(p)
    assert res.status == "relaxed" and hard.status == "solved"
    assert res.relaxation == {}
    np.testing.assert_allclose(res.tau, hard.tau, atol=1e-3)
    # the same minimiser up to the solvers' tolerances (DAQP: the relaxed problem's
    # large linear penalties cost it some accuracy)
    assert res.objective == pytest.approx(hard.objective, rel=1e-3)


@pytest.mark.parametrize("solver", SOLVERS)
def test_impossible_minimum_force_is_given_up_and_hard_rows_hold(test_model, solver):
    q, v, terms, kw = _setup(test_model, seed=1)
    kw["min_normal_force_N"] = 2e4                  # far beyond what the torques can press
    with pytest.raises(ControllerQPFailed):
        QPSolver(solver).solve(build_qp(terms, v, q[7:], **kw))
    p = build_relaxed_qp(terms, v, q[7:], **kw)
    res = QPSolver(solver).solve(p)
    assert res.status == "relaxed"
    assert res.relaxation["min_normal_force_N"] > 1e3
    _check_hard_rows(p, res, terms, kw["limits"].tau_max)


@pytest.mark.parametrize("solver", SOLVERS)
def test_joint_beyond_its_upper_limit_with_hard_limits_is_relaxed(test_model, solver):
    model = test_model.model
    q, v, terms, kw = _setup(test_model, seed=2)
    j = 3
    q[7 + j] = model.upperPositionLimit[7 + j] + 0.3
    v[6 + j] = 30.0                                 # fast, outwards
    terms = DynamicsComputer(model, list(test_model.sole_frames.values())).compute(q, v)
    tau_max = kw["limits"].tau_max.copy()
    tau_max[j] = 1.0                                # too weak to brake it
    weak = dataclasses.replace(kw["limits"], slack_weight=0.0, tau_max=tau_max)
    kw["limits"] = weak
    with pytest.raises(ControllerQPFailed):
        QPSolver(solver).solve(build_qp(terms, v, q[7:], **kw))
    p = build_relaxed_qp(terms, v, q[7:], **kw)
    res = QPSolver(solver).solve(p)
    assert res.status == "relaxed" and res.joint_limit_slack
    _check_hard_rows(p, res, terms, weak.tau_max)


def test_every_bound_soft_puts_the_slack_on_the_tighter_side(test_model):
    model = test_model.model
    q, v, _, kw = _setup(test_model, seed=3)
    lim = dataclasses.replace(kw["limits"], soft_accel_threshold=np.inf)
    q[7 + 3] = model.upperPositionLimit[7 + 3] + 0.1     # beyond the upper limit
    q[7 + 4] = model.lowerPositionLimit[7 + 4] - 0.1     # beyond the lower limit
    _, _, soft_lo, soft_hi = joint_limit_bounds(lim, q[7:], v[6:], DT)
    assert soft_hi[3] and not soft_lo[3]
    assert soft_lo[4] and not soft_hi[4]
    assert np.all(soft_lo | soft_hi) and not np.any(soft_lo & soft_hi)


def test_controller_solves_the_relaxed_qp_when_the_qp_is_infeasible(test_model):
    ctrl = WholeBodyController(test_model.model, test_model.sole_frames,
                               ControllerParams(min_normal_force_N=1e6))
    out = ctrl.step(0.0, test_model.q_standing, np.zeros(test_model.model.nv),
                    dict.fromkeys(test_model.sole_frames, True))
    assert out.result.status == "relaxed"
    assert "min_normal_force_N" in out.result.relaxation
    assert ctrl.stats["relaxed_steps"] == 1 and ctrl.stats["relaxed_min_normal_force_N"] == 1
    assert np.all(np.isfinite(out.tau))


@pytest.mark.parametrize("solver", SOLVERS)
def test_the_relaxed_qp_keeps_the_clearance_rows_soft(test_model, solver):
    """A relaxed step keeps the arm-body clearance rows at their weight: a row asking a
    joint to accelerate 50 rad/s^2 more than the relaxed problem without it does holds (to
    its small slack), and its slack is in the cost."""
    from pushrec_cosim.wbc.clearance import ClearanceRows
    from pushrec_cosim.wbc.qp.problem import cost_terms

    q, v, terms, kw = _setup(test_model, seed=1)
    kw["min_normal_force_N"] = 2e4                  # the normal QP is infeasible
    j = 6 + 3
    row = np.zeros(test_model.model.nv)
    row[j] = 1.0
    free = QPSolver(solver).solve(build_relaxed_qp(terms, v, q[7:], **kw))
    a_min = free.vdot[j] + 50.0
    rows = ClearanceRows(J=row[None], a_min=np.array([a_min]), weight=1e6)
    p = build_relaxed_qp(terms, v, q[7:], clearance=rows, **kw)
    res = QPSolver(solver).solve(p)
    assert res.status == "relaxed" and res.vdot[j] >= a_min - 1e-3
    _check_hard_rows(p, res, terms, kw["limits"].tau_max)
    # the slack sits after the joint-limit slacks, >= 0, and the cost counts it
    k = p.relaxed.clearance_slack
    assert k.stop - k.start == 1 and p.lb[k.start] == 0.0
    x = np.zeros(p.n)
    x[k.start] = 2.0
    assert cost_terms(p, x)["objective"] - cost_terms(p, 0.0 * x)["objective"] == (
        pytest.approx(0.5 * 1e6 * 4.0))
