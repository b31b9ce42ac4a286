"""Numerical checks of pushrec_cosim.geometry: closed forms, known clips, scipy references.

Random cases use seeded numpy generators (one seed per case, so a failure names it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from pushrec_cosim.geometry import (
    PlanarPolygon,
    clip_by_halfplane,
    clip_by_halfplanes,
    clip_by_polygon,
    contains_point,
    convex_hull,
    counterclockwise,
    drop_collinear_vertices,
    halfplane_intersection,
    halfplanes_of_polygon,
    inset_halfplanes,
    inset_rectangle,
    plane_to_world,
    point_polygon_distance,
    polygon_centroid,
    signed_area,
    sort_counterclockwise,
    world_to_plane,
)

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # unit, CCW
SEEDS = range(20)


def regular_polygon(n: int, r: float = 1.0, centre=(0.0, 0.0), phase: float = 0.0):
    th = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([centre[0] + r * np.cos(th), centre[1] + r * np.sin(th)])


def random_convex(rng: np.random.Generator, n: int = 30) -> np.ndarray:
    return convex_hull(rng.normal(size=(n, 2)))


def cross2(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """z of the cross product of 2-D vectors (rows)."""
    return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]


def same_polygon(a: np.ndarray, b: np.ndarray, tol: float = 1e-12) -> bool:
    """Same cyclic vertex sequence (any start), same orientation."""
    if a.shape != b.shape:
        return False
    if len(a) == 0:
        return True
    k = int(np.argmin(np.linalg.norm(b - a[0], axis=1)))
    return bool(np.allclose(np.roll(b, -k, axis=0), a, atol=tol, rtol=0))


# --- area, orientation, centroid ------------------------------------------------------

@pytest.mark.parametrize("n", [3, 4, 6, 17, 100])
def test_area_of_regular_polygons_is_the_closed_form(n):
    r = 0.7
    v = regular_polygon(n, r, centre=(2.0, -1.0), phase=0.3)
    expected = 0.5 * n * r**2 * math.sin(2 * math.pi / n)
    assert signed_area(v) == pytest.approx(expected, rel=1e-12)
    assert signed_area(v[::-1]) == pytest.approx(-expected, rel=1e-12)


def test_area_of_rectangle_and_triangle():
    assert signed_area(np.array([[-0.05, -0.05], [0.2, -0.05], [0.2, 0.05], [-0.05, 0.05]])
                       ) == pytest.approx(0.025, rel=1e-12)
    assert signed_area(np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])) == pytest.approx(6.0)


def test_counterclockwise_reverses_only_clockwise():
    assert counterclockwise(SQUARE) is SQUARE
    cw = SQUARE[::-1]
    assert signed_area(counterclockwise(cw)) == pytest.approx(1.0)


def test_centroid_of_triangle_and_offset_square():
    tri = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 6.0]])
    np.testing.assert_allclose(polygon_centroid(tri), [1.0, 2.0], atol=1e-14)
    np.testing.assert_allclose(polygon_centroid(tri[::-1]), [1.0, 2.0], atol=1e-14)
    np.testing.assert_allclose(polygon_centroid(SQUARE + [2.0, -3.0]), [2.5, -2.5], atol=1e-14)


def test_centroid_of_degenerate_polygon_raises():
    with pytest.raises(ValueError, match="no area"):
        polygon_centroid(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))


@pytest.mark.parametrize("seed", SEEDS)
def test_centroid_against_triangle_fan(seed):
    v = random_convex(np.random.default_rng(seed))
    tri_c = (v[0] + v[1:-1] + v[2:]) / 3.0
    tri_a = 0.5 * cross2(v[1:-1] - v[0], v[2:] - v[0])
    np.testing.assert_allclose(polygon_centroid(v), tri_a @ tri_c / tri_a.sum(), atol=1e-12)


# --- convex hull -----------------------------------------------------------------------

@pytest.mark.parametrize("seed", SEEDS)
def test_hull_of_random_points_is_scipys_hull_ccw_from_the_lowest_point(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, size=(rng.integers(3, 200), 2))
    hull = convex_hull(pts)
    ref = ConvexHull(pts)
    assert signed_area(hull) == pytest.approx(ref.volume, rel=1e-12)
    assert {tuple(p) for p in hull} == {tuple(p) for p in pts[ref.vertices]}
    # CCW, strictly convex, starting from the lexicographically smallest vertex
    e = np.roll(hull, -1, axis=0) - hull
    assert np.all(cross2(e, np.roll(e, -1, axis=0)) > 0)
    assert tuple(hull[0]) == min(map(tuple, hull))
    a, b = halfplanes_of_polygon(hull)
    assert np.all(pts @ a.T <= b + 1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_hull_of_points_on_a_grid_is_qhulls_to_the_bit(seed):
    # points on a 0.1 grid: many collinear to rounding, which the monotone chain drops as
    # Qhull does (same vertices, same order)
    rng = np.random.default_rng(seed)
    pts = np.round(rng.normal(size=(rng.integers(3, 60), 2)), 1)
    p = np.unique(pts, axis=0)
    idx = ConvexHull(p).vertices
    np.testing.assert_array_equal(convex_hull(pts), p[np.roll(idx, -int(np.argmin(idx)))])


@pytest.mark.parametrize("seed", SEEDS)
def test_hull_drops_points_an_ulp_off_an_edge_as_qhull_does(seed):
    # a static region's support points: a rectangle and points on its right edge, some
    # one ulp outside (LP rounding)
    rng = np.random.default_rng(seed)
    rect = np.array([[0.055, -0.05], [0.145, -0.05], [0.145, 0.17], [0.055, 0.17]])
    edge = np.column_stack([0.145 + rng.normal(size=5) * 1e-17, rng.uniform(-0.05, 0.17, 5)])
    pts = np.vstack([rect, edge])
    p = np.unique(pts, axis=0)
    idx = ConvexHull(p).vertices
    np.testing.assert_array_equal(convex_hull(pts), p[np.roll(idx, -int(np.argmin(idx)))])
    np.testing.assert_array_equal(convex_hull(pts), rect)


def test_hull_drops_duplicates_and_points_on_edges():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [0.5, 0.5], [1, 1], [0, 0.5]],
                   dtype=float)
    assert same_polygon(convex_hull(pts), SQUARE)
    np.testing.assert_array_equal(convex_hull(pts)[0], [0.0, 0.0])


def test_hull_of_degenerate_sets():
    assert convex_hull(np.zeros((0, 2))).shape == (0, 2)
    np.testing.assert_array_equal(convex_hull(np.array([[1.0, 2.0], [1.0, 2.0]])), [[1.0, 2.0]])
    line = np.array([[2.0, 2.0], [0.0, 0.0], [1.0, 1.0], [3.0, 3.0]])
    np.testing.assert_array_equal(convex_hull(line), [[0.0, 0.0], [3.0, 3.0]])


def test_drop_collinear_vertices():
    v = np.array([[0, 0], [0.5, 1e-9], [1, 0], [1, 1], [0, 1]], dtype=float)
    assert same_polygon(drop_collinear_vertices(v, 1e-6), SQUARE)
    assert len(drop_collinear_vertices(v, 1e-12)) == 5
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert len(drop_collinear_vertices(tri, 10.0)) == 3  # never below a triangle


def test_sort_counterclockwise():
    rng = np.random.default_rng(0)
    v = regular_polygon(7, 2.0)
    shuffled = v[rng.permutation(7)]
    assert signed_area(sort_counterclockwise(shuffled)) == pytest.approx(signed_area(v))
    off = shuffled + [5.0, 5.0]
    assert signed_area(sort_counterclockwise(off, centre=[5.0, 5.0])) == pytest.approx(
        signed_area(v))


# --- half-planes and clipping ----------------------------------------------------------

def test_halfplanes_of_the_unit_square():
    a, b = halfplanes_of_polygon(SQUARE)
    np.testing.assert_allclose(a, [[0, -1], [1, 0], [0, 1], [-1, 0]], atol=1e-15)
    np.testing.assert_allclose(b, [0, 1, 1, 0], atol=1e-15)


@pytest.mark.parametrize("seed", SEEDS)
def test_halfplanes_are_unit_outward_and_tight(seed):
    v = random_convex(np.random.default_rng(seed))
    a, b = halfplanes_of_polygon(v)
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", a, v), b, atol=1e-14)  # vertex i on edge i
    np.testing.assert_allclose(np.einsum("ij,ij->i", a, np.roll(v, -1, axis=0)), b, atol=1e-12)
    assert np.all(a @ v.mean(axis=0) < b)  # the centroid is inside every half-plane


def test_contains_point():
    assert contains_point(SQUARE, [0.5, 0.5])
    assert contains_point(SQUARE, [1.0, 0.5])
    assert not contains_point(SQUARE, [1.01, 0.5])
    assert contains_point(SQUARE, [1.01, 0.5], tol=0.02)


def test_clip_square_by_diagonal_gives_a_triangle():
    tri = clip_by_halfplane(SQUARE, np.array([1.0, 1.0]), 1.0)  # x + y <= 1
    assert same_polygon(tri, np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))


def test_clip_keeps_orientation_and_handles_all_and_nothing():
    half = clip_by_halfplane(SQUARE[::-1], np.array([1.0, 0.0]), 0.5)
    assert signed_area(half) == pytest.approx(-0.5)
    assert same_polygon(clip_by_halfplane(SQUARE, np.array([1.0, 0.0]), 5.0), SQUARE)
    assert clip_by_halfplane(SQUARE, np.array([1.0, 0.0]), -1.0).shape == (0, 2)
    assert clip_by_halfplane(np.zeros((0, 2)), np.array([1.0, 0.0]), 0.0).shape == (0, 2)


def test_clip_by_halfplanes_returns_empty_when_degenerate():
    a = np.array([[1.0, 0.0], [-1.0, 0.0]])
    assert clip_by_halfplanes(SQUARE, a, np.array([0.5, -0.5])).shape == (0, 2)  # a line
    strip = clip_by_halfplanes(SQUARE, a, np.array([0.75, -0.25]))
    assert signed_area(strip) == pytest.approx(0.5)


def test_clip_by_polygon_of_two_offset_squares():
    out = clip_by_polygon(SQUARE, SQUARE + [0.5, 0.25])
    assert signed_area(out) == pytest.approx(0.5 * 0.75, rel=1e-12)
    assert same_polygon(out, np.array([[0.5, 0.25], [1.0, 0.25], [1.0, 1.0], [0.5, 1.0]]))


@pytest.mark.parametrize("seed", SEEDS)
def test_clip_of_two_random_convex_polygons_is_the_hull_of_their_common_points(seed):
    rng = np.random.default_rng(seed)
    p, q = random_convex(rng), random_convex(rng) + rng.normal(scale=0.5, size=2)
    out = clip_by_polygon(p, q)
    # reference: the intersection's vertices are vertices of either polygon inside the
    # other and pairwise edge crossings; their hull is the intersection
    cand = [x for x in p if contains_point(q, x, 1e-12)]
    cand += [x for x in q if contains_point(p, x, 1e-12)]
    for i in range(len(p)):
        for j in range(len(q)):
            a0, a1, b0, b1 = p[i], p[(i + 1) % len(p)], q[j], q[(j + 1) % len(q)]
            m = np.column_stack([a1 - a0, b0 - b1])
            if abs(np.linalg.det(m)) < 1e-14:
                continue
            s, t = np.linalg.solve(m, b0 - a0)
            if 0 <= s <= 1 and 0 <= t <= 1:
                cand.append(a0 + s * (a1 - a0))
    if len(cand) < 3 or ConvexHull(np.array(cand), qhull_options="QJ").volume < 1e-12:
        assert len(out) == 0 or abs(signed_area(out)) < 1e-12
        return
    assert signed_area(out) == pytest.approx(ConvexHull(np.array(cand)).volume, rel=1e-9)


def test_halfplane_intersection_of_a_triangle_and_an_unbounded_set():
    a = np.array([[0.0, -1.0], [-1.0, 0.0], [1.0, 1.0]])  # y >= 0, x >= 0, x + y <= 2
    tri = halfplane_intersection(a, np.array([0.0, 0.0, 2.0]))
    assert signed_area(tri) == pytest.approx(2.0)
    quadrant = halfplane_intersection(a[:2], np.zeros(2), box_half_m=3.0)
    assert signed_area(quadrant) == pytest.approx(9.0)
    assert halfplane_intersection(a, np.array([0.0, 0.0, -1.0])).shape == (0, 2)


# --- insetting ------------------------------------------------------------------------

def test_inset_halfplanes_of_a_rectangle_by_a_smaller_one():
    patch = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    sole = np.array([[-0.05, -0.05], [0.2, -0.05], [0.2, 0.05], [-0.05, 0.05]])
    a, b = inset_halfplanes(*halfplanes_of_polygon(patch), sole)
    region = halfplane_intersection(a, b)
    assert same_polygon(region, np.array([[-0.95, -0.95], [0.8, -0.95], [0.8, 0.95],
                                          [-0.95, 0.95]]))
    # every sole corner at every region vertex is on the patch
    for u in region:
        assert all(contains_point(patch, s + u, 1e-12) for s in sole)


@pytest.mark.parametrize("seed", SEEDS)
def test_inset_of_a_regular_polygon_by_a_disk_like_polygon(seed):
    rng = np.random.default_rng(seed)
    n, r, d = int(rng.integers(3, 12)), 1.0, 0.1
    big = regular_polygon(n, r)
    shape = regular_polygon(64, d, phase=rng.uniform(0, 2 * np.pi))
    a, b = inset_halfplanes(*halfplanes_of_polygon(big), shape)
    apothem = r * math.cos(math.pi / n)
    # each edge moves in by the shape's support (<= d, >= d cos(pi/64))
    assert np.all(b <= apothem - d * math.cos(math.pi / 64) + 1e-12)
    assert np.all(b >= apothem - d - 1e-12)


def test_inset_rectangle():
    sole = np.array([[-0.05, -0.05], [0.2, -0.05], [0.2, 0.05], [-0.05, 0.05]])
    np.testing.assert_allclose(inset_rectangle(sole, 0.01),
                               [[-0.04, -0.04], [0.19, -0.04], [0.19, 0.04], [-0.04, 0.04]])
    np.testing.assert_array_equal(inset_rectangle(sole, 0.0), sole)


# --- distance --------------------------------------------------------------------------

@pytest.mark.parametrize(("p", "d"), [((0.5, 0.5), 0.0), ((1.0, 0.3), 0.0), ((2.0, 0.5), 1.0),
                                      ((0.5, -0.25), 0.25), ((2.0, 2.0), math.sqrt(2)),
                                      ((-3.0, -4.0), 5.0)])
def test_distance_to_the_unit_square(p, d):
    assert point_polygon_distance(np.array(p), SQUARE) == pytest.approx(d, abs=1e-15)


def test_distance_to_a_degenerate_polygon_is_infinite():
    assert point_polygon_distance(np.zeros(2), np.zeros((2, 2))) == math.inf


@pytest.mark.parametrize("seed", SEEDS)
def test_distance_against_dense_boundary_sampling(seed):
    rng = np.random.default_rng(seed)
    v = random_convex(rng)
    e = np.roll(v, -1, axis=0) - v
    t = np.linspace(0.0, 1.0, 2001)
    boundary = (v[:, None, :] + t[None, :, None] * e[:, None, :]).reshape(-1, 2)
    for p in rng.uniform(-4, 4, size=(20, 2)):
        d = point_polygon_distance(p, v)
        if contains_point(v, p):
            assert d == 0.0
        else:
            ref = np.min(np.linalg.norm(boundary - p, axis=1))
            assert d <= ref + 1e-12
            assert d == pytest.approx(ref, abs=5e-3 * np.max(np.linalg.norm(e, axis=1)))


# --- plane frames ----------------------------------------------------------------------

def test_plane_to_world_and_back():
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])  # a 30 deg slope
    origin = np.array([0.0, 0.5, 0.0])
    u = np.array([[0.1, 0.2], [-0.3, 0.0]])
    x = plane_to_world(origin, rot, u)
    np.testing.assert_allclose(x[0], [0.1, 0.5 + 0.2 * c, 0.2 * s], atol=1e-15)
    np.testing.assert_allclose(world_to_plane(origin, rot, x), u, atol=1e-15)
    # a point off the plane projects along the normal
    np.testing.assert_allclose(world_to_plane(origin, rot, x[0] + 0.7 * rot[:, 2]), u[0],
                               atol=1e-15)


def test_planar_polygon_mixin_on_a_frozen_dataclass():
    @dataclass(frozen=True)
    class Patch(PlanarPolygon):
        origin_world: np.ndarray
        rotation_world: np.ndarray
        vertices_local: np.ndarray

    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # yaw 90 deg
    p = Patch(np.array([1.0, 2.0, 3.0]), rot, SQUARE)
    np.testing.assert_array_equal(p.normal_world, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(p.vertices_world[2], [0.0, 3.0, 3.0], atol=1e-15)
    assert [f for f in Patch.__dataclass_fields__] == ["origin_world", "rotation_world",
                                                        "vertices_local"]


def _inside_any(pieces, p, tol=1e-12):
    return any(contains_point(q, p, tol) for q in pieces)


def test_subtract_convex_a_centred_hole_leaves_four_pieces_around_it():
    from pushrec_cosim.geometry import subtract_convex

    big = 2.0 * SQUARE - 1.0  # [-1, 1]^2
    hole = 0.5 * SQUARE - 0.25  # [-0.25, 0.25]^2
    pieces = subtract_convex(big, *halfplanes_of_polygon(hole))
    assert len(pieces) == 4
    rng = np.random.default_rng(0)
    for p in rng.uniform(-1, 1, (2000, 2)):
        in_hole = np.all(np.abs(p) < 0.25)
        assert _inside_any(pieces, p) != in_hole
    for q in pieces:  # every piece is convex, CCW, outside the open hole
        assert signed_area(q) > 0
        cut = clip_by_polygon(q, hole)
        assert len(cut) < 3 or abs(signed_area(cut)) < 1e-12


def test_subtract_convex_leaves_an_untouched_polygon_as_it_is():
    from pushrec_cosim.geometry import subtract_convex

    hole = SQUARE + 5.0
    (same,) = subtract_convex(SQUARE, *halfplanes_of_polygon(hole))
    assert same is SQUARE


def test_subtract_convex_a_hole_over_an_edge_cuts_one_side():
    from pushrec_cosim.geometry import subtract_convex

    hole = np.array([[0.8, -1.0], [2.0, -1.0], [2.0, 2.0], [0.8, 2.0]])  # the right strip
    pieces = subtract_convex(SQUARE, *halfplanes_of_polygon(hole))
    assert len(pieces) == 1  # only the edge x = 0.8 leaves something of the square
    np.testing.assert_allclose(signed_area(pieces[0]), 0.8)


def test_contains_polygon():
    from pushrec_cosim.geometry import contains_polygon

    assert contains_polygon(SQUARE, 0.5 * SQUARE + 0.25)
    assert not contains_polygon(SQUARE, 0.5 * SQUARE + 0.75)
    assert contains_polygon(SQUARE, SQUARE)
