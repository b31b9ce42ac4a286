"""Static stability region (Bretl and Lall) against closed forms and a brute-force LP."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from pushrec_cosim.geometry.polygon import halfplanes_of_polygon
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.contact import contact_on_patch, table1_contacts
from pushrec_cosim.simple_model.dynamics import skew
from pushrec_cosim.simple_model.static_region import static_region

M = 79.0


def _same_polygon(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    assert len(a) == len(b), (a, b)
    for p in a:
        assert np.min(np.linalg.norm(b - p, axis=1)) <= tol, (p, b)


def brute_force_static(contacts, com_xy, mass=M, g0=9.81) -> bool:
    """Independent check (scipy HiGHS): is a static equilibrium possible at com_xy?"""
    n = len(contacts)
    a_eq = np.zeros((6, 6 * n))
    for i, c in enumerate(contacts):
        a_eq[:3, 6 * i:6 * i + 3] = np.eye(3)
        a_eq[3:, 6 * i:6 * i + 3] = skew(c.origin_world - np.array([*com_xy, 0.0]))
        a_eq[3:, 6 * i + 3:6 * i + 6] = np.eye(3)
    b_eq = np.array([0, 0, mass * g0, 0, 0, 0])
    rows, rhs = [], []
    for i, c in enumerate(contacts):
        a, b = c.constraints_world()
        blk = np.zeros((len(a), 6 * n))
        blk[:, 6 * i:6 * i + 6] = a
        rows.append(blk)
        rhs.append(b)
    res = linprog(np.zeros(6 * n), A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), A_eq=a_eq,
                  b_eq=b_eq, bounds=[(None, None)] * (6 * n), method="highs")
    return res.status == 0


def test_two_level_soles_give_their_convex_hull():
    v = static_region(table1_contacts(M), M)
    hull = np.array([[-0.145, -0.05], [0.145, -0.05], [0.145, 0.17], [-0.145, 0.17]])
    _same_polygon(v, hull, 1e-6)


def test_one_sole_gives_its_rectangle():
    right = table1_contacts(M)[1]
    v = static_region([right], M)
    _same_polygon(v, right.vertices_world[:, :2], 1e-6)


def test_sole_plus_slope_contact_agrees_with_brute_force():
    slope = load_environment("env2").patch("slope")
    right = table1_contacts(M)[1]
    p = np.array([-0.1, 0.7, 0.2 * np.tan(np.radians(30.0))])  # on the slope plane
    p[2] = (p[1] - 0.5) * np.tan(np.radians(30.0))
    left = contact_on_patch("left_foot", slope, p, right.vertices_local, M * 9.81)
    contacts = [right, left]
    v = static_region(contacts, M)
    a, b = halfplanes_of_polygon(v)
    lo, hi = v.min(axis=0) - 0.05, v.max(axis=0) + 0.05
    checked = 0
    for x in np.linspace(lo[0], hi[0], 15):
        for y in np.linspace(lo[1], hi[1], 15):
            margin = np.max(a @ np.array([x, y]) - b)  # > 0 outside, < 0 inside
            if abs(margin) < 2e-3:
                continue  # too close to the boundary for a yes/no check
            assert brute_force_static(contacts, (x, y)) == (margin < 0), (x, y, margin)
            checked += 1
    assert checked > 150
