"""Static stability region (Bretl and Lall) against closed forms and independent LPs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers.polygons import assert_same_polygon
from helpers.static_lp import independent_support
from scipy.optimize import linprog

from pushrec_cosim.errors import StaticRegionUnbounded
from pushrec_cosim.geometry.polygon import convex_hull, halfplanes_of_polygon, signed_area
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.contact import (
    ContactSurface,
    contact_on_patch,
    table1_contacts,
)
from pushrec_cosim.simple_model.dynamics import skew
from pushrec_cosim.simple_model.static_region import (
    ray_extent,
    solve_static_region,
    static_region,
)

M = 79.0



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
    assert_same_polygon(v, hull, 1e-6)


def test_one_sole_gives_its_rectangle():
    right = table1_contacts(M)[1]
    v = static_region([right], M)
    assert_same_polygon(v, right.vertices_world[:, :2], 1e-6)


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


# --- the exact cone (default contact model) against an independent LP -------------------

G0 = 9.81


def _frame(normal, yaw: float) -> np.ndarray:
    """A rotation (t1 t2 n) with the unit normal n, turned by ``yaw`` about it."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = ref - (ref @ n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * t1 + s * t2, -s * t1 + c * t2, n])


def _rect(hx: float, hy: float, cy: float = 0.0) -> np.ndarray:
    return np.array([[-hx, cy - hy], [hx, cy - hy], [hx, cy + hy], [-hx, cy + hy]])


def _random_contacts(rng, kinds):
    """Contacts of the given kinds: level and 30 deg slope soles, near-vertical hands."""
    slope_n = np.array([0.0, -0.5, np.sqrt(3) / 2])
    out = []
    for i, kind in enumerate(kinds):
        mu = rng.uniform(0.4, 1.0)
        yaw = rng.uniform(-0.6, 0.6)
        if kind == "level":
            o = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0])
            out.append(ContactSurface(f"level{i}", o, _frame([0, 0, 1], yaw),
                                      _rect(0.045, 0.11, 0.06), mu, M * G0))
        elif kind == "slope":
            y = rng.uniform(0.55, 0.9)
            o = np.array([rng.uniform(-0.3, 0.3), y, (y - 0.5) * np.tan(np.radians(30))])
            out.append(ContactSurface(f"slope{i}", o, _frame(slope_n, yaw),
                                      _rect(0.045, 0.11, 0.06), mu, M * G0))
        else:  # a hand on a wall: the normal 1-10 deg from horizontal
            az = rng.uniform(0, 2 * np.pi)
            el = np.radians(rng.uniform(1.0, 10.0))
            n = np.array([np.cos(az) * np.cos(el), np.sin(az) * np.cos(el), np.sin(el)])
            o = -0.5 * n * np.cos(el) + np.array([0, 0, rng.uniform(0.8, 1.4)])
            out.append(ContactSurface(f"hand{i}", o, _frame(n, yaw), _rect(0.04, 0.05), mu,
                                      0.5 * M * G0))
    return out


CASES = [("level", "slope"), ("slope", "hand"), ("level", "slope", "hand"),
         ("level", "hand", "hand"), ("slope", "slope", "hand", "level"),
         ("level", "level", "slope", "hand")]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_region_equals_independent_corner_lp(case):
    """Hausdorff distance (support functions in 360 directions) <= 1e-6 m."""
    rng = np.random.default_rng(1234 + case)
    contacts = _random_contacts(rng, CASES[case])
    reg = solve_static_region(contacts, M)
    assert reg.bounded and reg.reason == "bounded"
    worst = 0.0
    for th in np.radians(np.arange(360)):
        a = np.array([np.cos(th), np.sin(th)])
        want = independent_support(contacts, a)
        assert want is not None
        worst = max(worst, abs(float(np.max(reg.vertices @ a)) - want))
    assert worst <= 1e-6, worst


@pytest.mark.parametrize("seed", range(4))
def test_level_soles_give_the_hull_of_their_corners(seed):
    rng = np.random.default_rng(seed)
    contacts = _random_contacts(rng, ["level"] * (2 + seed % 3))
    hull = convex_hull(np.vstack([c.vertices_world[:, :2] for c in contacts]))
    v = static_region(contacts, M)
    assert_same_polygon(v, hull, 1e-9)
    assert_same_polygon(hull, v, 1e-9)


def test_torsion_model_near_vertical_hand_is_larger_than_exact():
    """The paper's torsion bound with the old 0.6 m admits COM positions the corners do
    not (the reason the exact cone is the default)."""
    rng = np.random.default_rng(7)
    exact = _random_contacts(rng, ("level", "hand"))
    old = [dataclasses.replace(c, model="torsion", alpha=0.6) for c in exact]
    a_exact = signed_area(static_region(exact, M))
    a_old = signed_area(static_region(old, M))
    assert a_old > 1.05 * a_exact


def test_unbounded_region_is_reported():
    slope = load_environment("env2").patch("slope")
    right = table1_contacts(M)[1]
    p = np.array([-0.1, 0.7, 0.2 * np.tan(np.radians(30.0))])
    # the torsion model without torsion rows: the tilted sole's tau_n is free
    right_t = dataclasses.replace(right, model="torsion", alpha=np.inf)
    left_t = contact_on_patch("left_foot", slope, p, right.vertices_local, M * G0, np.inf,
                              model="torsion")
    reg = solve_static_region([right_t, left_t], M)
    assert not reg.bounded and reg.reason == "unbounded"
    assert reg.to_json()["vertices"] is None
    with pytest.raises(StaticRegionUnbounded, match="unbounded") as exc:
        static_region([right_t, left_t], M)
    assert exc.value.reason == "unbounded" and len(exc.value.vertices_clipped) >= 3
    # exact cones, but two facing walls without f_max: unlimited internal forces
    walls = [ContactSurface(f"hand{s}", np.array([0.4 * s, 0.1, 1.0]),
                            _frame([-s, 0.0, 0.05], 0.0), _rect(0.04, 0.05), 0.8)
             for s in (1, -1)]
    reg = solve_static_region([right, *walls], M)
    assert not reg.bounded and reg.reason == "unbounded"
    ext = ray_extent([right, *walls], M, np.array([0.1, 0.06]), np.array([0.0, 1.0]))
    assert ext is not None and np.isinf(ext[1])
    # the same walls with f_max: bounded
    capped = [dataclasses.replace(w, f_max=0.5 * M * G0) for w in walls]
    assert solve_static_region([right, *capped], M).bounded
