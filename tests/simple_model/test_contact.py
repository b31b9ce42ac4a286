"""Contact wrench constraints vs closed forms and the corner generators.

The default model (``"corners"``) is the exact contact wrench cone (CWC) of the polygon:
point contacts at its vertices in the project's k-facet inner pyramid. Checked:

* against Caron, Pham, Nakamura (ICRA 2015), "Stability of surface contacts for humanoid
  robots: closed-form formulae of the contact wrench cone for rectangular support areas":
  for a rectangle of half-lengths X, Y and the wrench at its centre,
  ``|fx|, |fy| <= mu_c fz``, ``|tau_x| <= Y fz``, ``|tau_y| <= X fz`` and
  ``tau_min <= tau_z <= tau_max`` with
  ``tau_min = -mu_c (X + Y) fz + |Y fx - mu_c tau_x| + |X fy - mu_c tau_y|``,
  ``tau_max = mu_c (X + Y) fz - |Y fx + mu_c tau_x| - |X fy + mu_c tau_y|`` (16 rows);
  equal cones (LP both ways), with our 4-facet pyramid and ``mu = mu_c / cos(pi/4)``
  (the inscribed square pyramid ``|fx|, |fy| <= mu cos(pi/4) fz`` is Caron's for mu_c);
* against the span of the corner generators, written here from scratch, for random
  convex polygons, k = 3, 4, 8 and mu = 0 (support function in random directions);
* the ``"torsion"`` option: its rows against ``|tau_z| + mu ||tau_t|| <= alpha mu fz``
  by sampling, without torsion rows its friction and COP rows against Caron's 8.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.simple_model.contact import (
    ContactSurface,
    torsion_constraints_local,
    wrench_constraints_local,
)
from pushrec_cosim.simple_model.dynamics import skew
from pushrec_cosim.simple_model.wrench_cone import torsion_length

MU_C = 0.7


def caron_friction_cop(X: float, Y: float, mu: float) -> np.ndarray:
    """Rows U (8, 6), U w <= 0, for the wrench at the rectangle's centre."""
    return np.array([
        [1, 0, -mu, 0, 0, 0], [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0], [0, -1, -mu, 0, 0, 0],
        [0, 0, -Y, 1, 0, 0], [0, 0, -Y, -1, 0, 0],
        [0, 0, -X, 0, 1, 0], [0, 0, -X, 0, -1, 0],
    ], dtype=float)


def caron_cwc(X: float, Y: float, mu: float) -> np.ndarray:
    """Caron et al.'s 16 rows (module docstring), wrench at the centre."""
    rows = list(caron_friction_cop(X, Y, mu))
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1.0])  # tau_min
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1.0])  # tau_max
    return np.array(rows)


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


def _corner_wrenches(verts: np.ndarray, mu: float, k: int) -> np.ndarray:
    """Generators written independently: each corner's pyramid edges, unit normal force."""
    out = []
    for x, y in verts:
        for j in range(k):
            a = math.pi * (2 * j + 1) / k  # the edges between facets at 2 pi j / k
            f = np.array([mu * math.cos(a), mu * math.sin(a), 1.0])
            out.append(np.concatenate([f, np.cross([x, y, 0.0], f)]))
    return np.array(out)


@pytest.mark.parametrize("frame", ["centre", "ankle"])
def test_corner_cone_equals_caron_closed_form(frame):
    """Sole rectangle (0.09 x 0.22 m); our frame at its centre or at the ankle."""
    sole = sole_rectangle_local()  # about the ankle: x in [-0.045, 0.045], y in [-0.05, 0.17]
    X, Y = 0.045, 0.11
    centre = np.array([0.0, 0.06, 0.0]) if frame == "ankle" else np.zeros(3)
    verts = sole if frame == "ankle" else sole - np.array([0.0, 0.06])
    ours, b = wrench_constraints_local(verts, MU_C / math.cos(math.pi / 4))
    assert np.all(b == 0.0)  # a cone without f_max
    assert len(ours) == 16 + 1  # Caron's 16 faces and f_z >= 0
    caron = shift_to(caron_cwc(X, Y, MU_C), centre)
    for row in ours:
        assert _max_over(caron, row) <= 1e-9
    for row in caron:
        assert _max_over(ours, row) <= 1e-9


def _random_polygon(rng, n: int) -> np.ndarray:
    pts = rng.uniform(-0.15, 0.15, (n, 2)) + rng.uniform(-0.1, 0.1, 2)
    return pts[ConvexHull(pts).vertices]  # counter-clockwise


@pytest.mark.parametrize("k", [3, 4, 8])
@pytest.mark.parametrize("mu", [0.0, 0.5, 1.1])
def test_corner_cone_equals_the_span_of_its_generators(k, mu):
    """Support function of {A w <= 0, fz <= 1} = that of conv(0, generators), both ways."""
    rng = np.random.default_rng(100 * k + int(10 * mu))
    for n in (3, 5, 8):
        verts = _random_polygon(rng, n)
        a, _ = wrench_constraints_local(verts, mu, n_facets=k)
        gens = _corner_wrenches(verts, mu, k)
        assert np.max(a @ gens.T) <= 1e-12  # the generators are in the face form
        for _ in range(40):
            c = rng.normal(size=6)
            want = max(0.0, float(np.max(gens @ c)))
            assert _max_over(a, c) == pytest.approx(want, abs=1e-9)


def test_f_max_bounds_the_total_normal_force():
    a, b = wrench_constraints_local(sole_rectangle_local(), 0.8, f_max=700.0)
    assert np.isfinite(b).all() and b.max() == 700.0
    res = linprog([0, 0, -1, 0, 0, 0], A_ub=a, b_ub=b, bounds=[(None, None)] * 6,
                  method="highs")
    assert -res.fun == pytest.approx(700.0)


def test_torsion_length_of_a_rectangle():
    X, Y = 0.045, 0.11
    assert torsion_length(sole_rectangle_local(), 0.8, 4) == pytest.approx(
        math.cos(math.pi / 4) * (X + Y), rel=1e-9)
    assert torsion_length(sole_rectangle_local(), 0.0, 4) == 0.0


@pytest.mark.parametrize("frame", ["centre", "ankle"])
def test_torsion_model_without_torsion_rows_is_caron_friction_and_cop(frame):
    sole = sole_rectangle_local()
    X, Y = 0.045, 0.11
    centre = np.array([0.0, 0.06, 0.0]) if frame == "ankle" else np.zeros(3)
    verts = sole if frame == "ankle" else sole - np.array([0.0, 0.06])
    ours, _ = torsion_constraints_local(verts, MU_C / math.cos(math.pi / 4), alpha=math.inf)
    caron = shift_to(caron_friction_cop(X, Y, MU_C), centre)
    for row in ours:
        assert _max_over(caron, row) <= 1e-9
    for row in caron:
        assert _max_over(ours, row) <= 1e-9


@pytest.mark.parametrize("k", [4, 8])
def test_torsion_rows_vs_closed_form(k):
    rng = np.random.default_rng(0)
    mu, alpha = 0.8, 0.6
    verts = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])  # COP rows slack
    a, _ = torsion_constraints_local(verts, mu, alpha=alpha, n_facets=k)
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


def test_torsion_model_default_alpha_is_derived():
    c = ContactSurface("s", np.zeros(3), np.eye(3), sole_rectangle_local(), 0.8, 500.0,
                       model="torsion")
    assert c.alpha_used == pytest.approx(torsion_length(sole_rectangle_local(), 0.8, 4))
    assert ContactSurface("s", np.zeros(3), np.eye(3), sole_rectangle_local(), 0.8).alpha_used \
        is None


def test_bad_model_and_alpha_are_refused():
    with pytest.raises(StudySpecError, match="torsion"):
        ContactSurface("s", np.zeros(3), np.eye(3), sole_rectangle_local(), 0.8, alpha=0.6)
    with pytest.raises(StudySpecError, match="unknown contact model"):
        ContactSurface("s", np.zeros(3), np.eye(3), sole_rectangle_local(), 0.8,
                       model="exact")


def test_world_rows_rotate_with_the_frame():
    th = 0.3
    r = np.array([[1, 0, 0], [0, math.cos(th), -math.sin(th)], [0, math.sin(th), math.cos(th)]])
    c = ContactSurface("s", np.zeros(3), r, sole_rectangle_local(), 0.8, 500.0)
    al, bl = c.constraints_local()
    aw, bw = c.constraints_world()
    w_local = np.array([10.0, -5.0, 300.0, 2.0, -3.0, 1.0])
    w_world = np.concatenate([r @ w_local[:3], r @ w_local[3:]])
    np.testing.assert_allclose(aw @ w_world - bw, al @ w_local - bl, atol=1e-9)


@pytest.mark.parametrize("model", ["corners", "torsion"])
def test_json_record_round_trip(model):
    th = 0.5236
    r = np.array([[1, 0, 0], [0, math.cos(th), -math.sin(th)], [0, math.sin(th), math.cos(th)]])
    c = ContactSurface("left_foot", np.array([-0.1, 0.74, 0.14]), r,
                       sole_rectangle_local() * 0.9, 0.44, 774.99, model=model)
    back = ContactSurface.from_json(c.to_json())
    assert back.model == model and back.n_facets == c.n_facets and back.mu == c.mu
    np.testing.assert_allclose(back.rotation_world, r, atol=1e-6)
    np.testing.assert_allclose(back.vertices_world, c.vertices_world, atol=2e-6)
    if model == "torsion":
        assert back.alpha_used == pytest.approx(c.alpha_used, abs=1e-6)
