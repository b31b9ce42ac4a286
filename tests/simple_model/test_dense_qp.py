"""The simple model's dense QP front-end: DAQP's optimum against an independent solver."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.simple_model._qp import solve_dense_qp, solve_qp
from pushrec_cosim.simple_model.contact import ContactSurface, stacked_constraints
from pushrec_cosim.simple_model.dynamics import GRAVITY_WORLD, period_maps
from pushrec_cosim.simple_model.kinetic import solve_kinetic_steps


def _random_qp(rng: np.random.Generator, n: int = 8, m_eq: int = 2, m_ub: int = 12):
    L = rng.normal(size=(n, n))
    P = L @ L.T + 0.1 * np.eye(n)
    q = rng.normal(size=n)
    x_feas = rng.normal(size=n)
    A_eq = rng.normal(size=(m_eq, n))
    A_ub = rng.normal(size=(m_ub, n))
    # feasible by construction: x_feas satisfies all rows with slack
    return P, q, A_eq, A_eq @ x_feas, A_ub, A_ub @ x_feas + rng.uniform(0.0, 0.5, m_ub)


@pytest.mark.parametrize("seed", range(8))
def test_dense_qp_matches_an_independent_solver(seed: int) -> None:
    P, q, A_eq, b_eq, A_ub, b_ub = _random_qp(np.random.default_rng(seed))
    res = solve_dense_qp(P, q, A_eq, b_eq, A_ub, b_ub)
    x = cp.Variable(len(q))
    prob = cp.Problem(cp.Minimize(0.5 * cp.quad_form(x, cp.psd_wrap(P)) + q @ x),
                      [A_eq @ x == b_eq, A_ub @ x <= b_ub])
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
    assert res.ok
    assert res.x is not None
    np.testing.assert_allclose(res.x, x.value, atol=1e-6)
    assert res.objective == pytest.approx(prob.value, abs=1e-8)
    assert np.max(A_ub @ res.x - b_ub) <= 1e-8
    np.testing.assert_allclose(A_eq @ res.x, b_eq, atol=1e-8)


def test_an_infeasible_qp_is_told_by_the_fallback() -> None:
    P = np.eye(2)
    A_ub = np.array([[1.0, 0.0], [-1.0, 0.0]])
    res = solve_dense_qp(P, np.zeros(2), np.zeros((0, 2)), np.zeros(0), A_ub,
                         np.array([-1.0, -1.0]))  # x <= -1 and x >= 1
    assert not res.ok
    assert res.x is None


def test_kinetic_step_qp_is_the_interior_points_optimum() -> None:
    """On a stance foot's kinetic-energy QP, DAQP's and Clarabel's optima agree."""
    foot = ContactSurface("left_foot", np.array([0.0, 0.1, 0.0]), np.eye(3),
                          sole_rectangle_local(), 0.8 * 0.55)
    mass, T = 79.0, 0.05
    x, v = np.array([0.0, 0.06, 0.86]), np.array([0.1, 0.8, 0.0])
    a_ub, b_ub = stacked_constraints([foot], mass * 9.81)
    maps = period_maps(np.array([foot.origin_world]), x)
    F = maps.force_sum * 9.81
    r0 = v + T * GRAVITY_WORLD
    P = T**2 * F.T @ F + 1e-9 * np.eye(6)
    q = T * F.T @ r0
    a = solve_dense_qp(P, q, maps.moment * mass * 9.81, np.zeros(3), a_ub, b_ub)
    b = solve_qp(P, q, maps.moment * mass * 9.81, np.zeros(3), a_ub, b_ub)
    assert a.ok and b.ok
    assert a.x is not None and b.x is not None
    # the COM's acceleration (what the plan keeps) agrees; DAQP's cost is not above Clarabel's
    np.testing.assert_allclose(F @ a.x, F @ b.x, atol=1e-5)
    assert a.objective <= b.objective + 1e-10
    res = solve_kinetic_steps([foot], mass, x, v, 0.2)
    assert np.all(np.isfinite(res.com_world))
