"""Checks of a whole-body QP solution shared by the QP tests."""

from __future__ import annotations

import numpy as np

from pushrec_cosim.wbc.qp import residuals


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
