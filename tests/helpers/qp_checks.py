"""Test states and checks of a whole-body QP solution shared by the QP tests."""

from __future__ import annotations

import numpy as np

from pushrec_cosim.wbc.dynamics import DynamicsComputer
from pushrec_cosim.wbc.qp import JointLimits, residuals


def perturbed_state(test_model, rng, v_scale: float):
    """``(q, v, terms)``: the standing pose with joints moved by N(0, 0.02 rad), a random
    velocity N(0, v_scale), and the dynamics there (q first, then v, from ``rng``)."""
    model = test_model.model
    q = test_model.q_standing.copy()
    q[7:] += rng.normal(scale=0.02, size=model.nv - 6)
    v = rng.normal(scale=v_scale, size=model.nv)
    terms = DynamicsComputer(model, list(test_model.sole_frames.values())).compute(q, v)
    return q, v, terms


def position_limits(model) -> JointLimits:
    """The model's position and torque limits as the QP's joint limits (defaults else)."""
    return JointLimits(q_min=np.array(model.lowerPositionLimit[7:]),
                       q_max=np.array(model.upperPositionLimit[7:]),
                       tau_max=np.array(model.effortLimit[6:]))


def assert_solution_satisfies_the_dynamics(problem, terms, res, tol: float = 1e-6) -> None:
    """The problem's rows hold at ``res`` and so does the full dynamics (1) with its torques
    and contact wrenches, to ``tol``."""
    slack = [res.joint_limit_slack.get(int(j), 0.0) for j in problem.soft_joints]
    r = residuals(problem, np.concatenate([res.vdot, res.lam, slack]))
    assert r["equality"] <= tol and r["inequality"] <= tol and r["bounds"] <= tol
    gen = sum(terms.frames[f].jacobian.T @ res.wrenches[k]
              for k, f in zip(problem.contacts, problem.frames, strict=True))
    lhs = terms.M @ res.vdot + terms.h
    rhs = np.concatenate([np.zeros(6), res.tau]) + gen
    assert np.abs(lhs - rhs).max() <= tol
