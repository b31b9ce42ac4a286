"""Boxes in space: the slab footprint and the separating-axis overlap test."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.geometry import signed_area
from pushrec_cosim.geometry.solid import box_corners, box_slab_footprint, boxes_overlap

LEVEL = np.eye(3)  # a level plane's frame: (t1, t2, n) = world axes
O = np.zeros(3)


def rot_z(deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_corners_span_the_box():
    c = box_corners(np.array([1.0, 2.0, 3.0]), LEVEL, np.array([0.5, 0.25, 0.1]))
    np.testing.assert_allclose(c.min(axis=0), [0.5, 1.75, 2.9])
    np.testing.assert_allclose(c.max(axis=0), [1.5, 2.25, 3.1])


def test_a_box_standing_on_the_plane_has_its_base_as_footprint():
    fp = box_slab_footprint(np.array([0.0, 0.75, 0.075]), LEVEL, np.array([1.0, 0.5, 0.075]),
                            O, LEVEL, 1e-3, 0.06)
    assert signed_area(fp) == pytest.approx(2.0 * 1.0)
    np.testing.assert_allclose(fp.min(axis=0), [-1.0, 0.25])
    np.testing.assert_allclose(fp.max(axis=0), [1.0, 1.25])


@pytest.mark.parametrize("z_centre", [0.3, -0.5, -0.1])
def test_no_footprint_above_the_slab_below_the_plane_or_flush(z_centre):
    # centre 0.3: bottom at 0.2 > 0.06; -0.5: entirely below; -0.1: top flush with the plane
    fp = box_slab_footprint(np.array([0.0, 0.0, z_centre]), LEVEL, np.array([0.2, 0.2, 0.1]),
                            O, LEVEL, 1e-3, 0.06)
    assert fp.shape == (0, 2)


def test_a_yawed_box_gives_a_diamond():
    fp = box_slab_footprint(np.array([0.0, 0.0, 0.5]), rot_z(45.0), np.array([0.5, 0.5, 0.5]),
                            O, LEVEL, 1e-3, 0.06)
    assert len(fp) == 4 and signed_area(fp) == pytest.approx(1.0)
    assert np.max(np.abs(fp[:, 0])) == pytest.approx(np.sqrt(0.5))


def test_a_tilted_box_is_cut_at_the_slab_top():
    # a unit cube rolled 45 deg about x, its lowest edge on the plane: the part below 0.06 m
    r = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(np.pi / 4), -np.sin(np.pi / 4)],
                  [0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]])
    fp = box_slab_footprint(np.array([0.0, 0.0, np.sqrt(0.5)]), r, np.full(3, 0.5), O, LEVEL,
                            1e-3, 0.06)
    width_y = fp[:, 1].max() - fp[:, 1].min()
    assert width_y == pytest.approx(2 * 0.06, abs=1e-9)  # the 90 deg wedge: half-width = height


def test_touching_boxes_do_not_overlap_penetrating_ones_do():
    h = np.full(3, 0.5)
    assert not boxes_overlap(O, LEVEL, h, np.array([0.0, 0.0, 1.0]), LEVEL, h, 1e-3)
    assert boxes_overlap(O, LEVEL, h, np.array([0.0, 0.0, 0.99]), LEVEL, h, 1e-3)
    assert not boxes_overlap(O, LEVEL, h, np.array([0.0, 0.0, 0.9995]), LEVEL, h, 1e-3)


def test_edge_axes_separate_crossed_boxes():
    # two long thin bars, crossed and 0.05 m apart in z: only an edge cross product separates
    bar = np.array([1.0, 0.02, 0.02])
    r = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert not boxes_overlap(O, LEVEL, bar, np.array([0.0, 0.0, 0.09]), r, bar)
    assert boxes_overlap(O, LEVEL, bar, np.array([0.0, 0.0, 0.03]), r, bar)


@pytest.mark.parametrize("seed", range(12))
def test_overlap_agrees_with_point_sampling(seed):
    """Random boxes: when sampled points of one lie inside the other, SAT says overlap."""
    rng = np.random.default_rng(seed)

    def random_rotation():
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        return q * np.sign(np.linalg.det(q))

    ca, cb = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3)
    ra, rb = random_rotation(), random_rotation()
    ha, hb = rng.uniform(0.05, 0.4, 3), rng.uniform(0.05, 0.4, 3)
    u = rng.uniform(-1, 1, (20000, 3)) * ha
    pts = ca + u @ ra.T
    inside_b = np.all(np.abs((pts - cb) @ rb) <= hb, axis=1)
    sat = boxes_overlap(ca, ra, ha, cb, rb, hb)
    if inside_b.any():
        assert sat
    # SAT is exact: no overlap reported for boxes a sampling finds far apart
    if not sat:
        assert not inside_b.any()
