"""Contact wrench constraints vs closed forms.

Compared with Caron, Pham, Nakamura (ICRA 2015), "Stability of surface contacts for
humanoid robots: closed-form formulae of the contact wrench cone for rectangular support
areas": for a rectangle of half-lengths X, Y and the wrench at its centre,
``|fx|, |fy| <= mu_c fz`` (friction) and ``|tau_x| <= Y fz, |tau_y| <= X fz`` (COP), plus
yaw bounds. Our torsion model differs from Caron's yaw bound, so:

* with torsion disabled (alpha=None), our cone equals Caron's friction + COP rows (8 rows,
  tau_z free), tested by LP both ways (every row of one cone is <= 0 over the other,
  with fz <= 1), with our 4-facet inner pyramid and mu = mu_c / cos(pi/4) (the inscribed
  square pyramid |fx|, |fy| <= mu cos(pi/4) fz is Caron's pyramid for mu_c);
* the extreme rays of Caron's full CWC (the vertex pyramids' edges) satisfy our constraints;
* the torsion rows are checked against |tau_z| + mu ||tau_t|| <= alpha mu fz by sampling.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.simple_model.contact import ContactSurface, wrench_constraints_local
from pushrec_cosim.simple_model.dynamics import skew

MU_C = 0.7


def caron_friction_cop(X: float, Y: float, mu: float) -> np.ndarray:
    """Rows U (8, 6), U w <= 0, for the wrench at the rectangle's centre."""
    return np.array([
        [1, 0, -mu, 0, 0, 0], [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0], [0, -1, -mu, 0, 0, 0],
        [0, 0, -Y, 1, 0, 0], [0, 0, -Y, -1, 0, 0],
        [0, 0, -X, 0, 1, 0], [0, 0, -X, 0, -1, 0],
    ], dtype=float)


def shift_to(rows: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Rows on the wrench at the centre -> rows on the wrench at the frame origin."""
    m = np.eye(6)
    m[3:, :3] = -skew(centre)  # tau_c = tau_o - c x f
    return rows @ m


def _max_over(rows: np.ndarray, a: np.ndarray) -> float:
    """max a.w over {rows w <= 0, fz <= 1}."""
    a_ub = np.vstack([rows, [0, 0, 1, 0, 0, 0]])
    b_ub = np.append(np.zeros(len(rows)), 1.0)
    res = linprog(-a, A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * 6, method="highs")
    assert res.status == 0, res.message
    return -res.fun


@pytest.mark.parametrize("frame", ["centre", "ankle"])
def test_friction_and_cop_equal_caron(frame):
    """Sole rectangle (0.09 x 0.22 m); our frame at its centre or at the ankle."""
    sole = sole_rectangle_local()  # about the ankle: x in [-0.045, 0.045], y in [-0.05, 0.17]
    X, Y = 0.045, 0.11
    centre = np.array([0.0, 0.06, 0.0]) if frame == "ankle" else np.zeros(3)
    verts = sole if frame == "ankle" else sole - np.array([0.0, 0.06])
    ours, b = wrench_constraints_local(verts, MU_C / math.cos(math.pi / 4), alpha=None)
    assert np.all(b == 0.0)  # a cone without f_max
    caron = shift_to(caron_friction_cop(X, Y, MU_C), centre)
    for row in ours:
        assert _max_over(caron, row) <= 1e-9
    for row in caron:
        assert _max_over(ours, row) <= 1e-9


def test_caron_cwc_rays_inside_ours():
    X, Y = 0.045, 0.11
    verts = np.array([[-X, -Y], [X, -Y], [X, Y], [-X, Y]])
    ours, _ = wrench_constraints_local(verts, MU_C / math.cos(math.pi / 4), alpha=None)
    for p in verts:
        for sx in (1, -1):
            for sy in (1, -1):
                f = np.array([sx * MU_C, sy * MU_C, 1.0])
                w = np.concatenate([f, np.cross(np.append(p, 0.0), f)])
                assert np.max(ours @ w) <= 1e-12


@pytest.mark.parametrize("k", [4, 8])
def test_torsion_rows_vs_closed_form(k):
    rng = np.random.default_rng(0)
    mu, alpha = 0.8, 0.6
    verts = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])  # COP rows slack
    a, _ = wrench_constraints_local(verts, mu, alpha=alpha, n_facets=k)
    tors = a[-2 * k:]
    c = math.cos(math.pi / k)
    n_in = n_out = 0
    for _ in range(20000):
        w = np.array([0.0, 0.0, 1.0, *rng.uniform(-0.8, 0.8, 3)])
        tt = np.linalg.norm(w[3:5])
        lin_ok = np.max(tors @ w) <= 0.0
        if lin_ok:  # linearisation is inner (conservative)
            n_in += 1
            assert abs(w[5]) + mu * tt <= alpha * mu * w[2] + 1e-12
        if abs(w[5]) + mu * tt / c <= alpha * mu * w[2]:  # and at most 1/cos(pi/k) tight
            n_out += 1
            assert lin_ok
    assert n_in > 100 and n_out > 100


def test_world_rows_rotate_with_the_frame():
    th = 0.3
    r = np.array([[1, 0, 0], [0, math.cos(th), -math.sin(th)], [0, math.sin(th), math.cos(th)]])
    c = ContactSurface("s", np.zeros(3), r, sole_rectangle_local(), 0.8, 500.0)
    al, bl = c.constraints_local()
    aw, bw = c.constraints_world()
    w_local = np.array([10.0, -5.0, 300.0, 2.0, -3.0, 1.0])
    w_world = np.concatenate([r @ w_local[:3], r @ w_local[3:]])
    np.testing.assert_allclose(aw @ w_world - bw, al @ w_local - bl, atol=1e-9)
