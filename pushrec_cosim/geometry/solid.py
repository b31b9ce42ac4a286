r"""Boxes in space: corners, the section of a box by a slab seen on a plane, box overlap.

A box is given by its centre ``c`` (m, world), its rotation ``R`` (3x3, columns the box
axes in world) and its half edge lengths ``h`` (m): the points ``c + R u`` with
``|u_i| <= h_i``. A plane is given by a frame as in :mod:`.plane`: origin ``O`` and
rotation ``(t1 t2 n)``. Bottom floor: numpy (and :mod:`.polygon`) only.
"""

from __future__ import annotations

import itertools

import numpy as np

from pushrec_cosim.geometry.plane import world_to_plane
from pushrec_cosim.geometry.polygon import convex_hull, signed_area

_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))  # (8, 3)
#: The 12 edges of a box as pairs of corner indices (corners differing in one sign).
_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8)
          if int(np.sum(_SIGNS[i] != _SIGNS[j])) == 1]


def box_corners(center: np.ndarray, rotation: np.ndarray, half: np.ndarray) -> np.ndarray:
    """(8, 3) corners of a box, world, m."""
    return np.asarray(center, float) + (_SIGNS * np.asarray(half, float)) @ np.asarray(
        rotation, float).T


def box_slab_footprint(center: np.ndarray, rotation: np.ndarray, half: np.ndarray,
                       origin_world: np.ndarray, rotation_world: np.ndarray,
                       low_m: float, high_m: float) -> np.ndarray:
    """Footprint on a plane of the part of a box between two heights above it.

    The part of the box whose signed distance to the plane (``n . (x - O)``) lies in
    ``[low_m, high_m]``, projected along ``n`` on the plane: a convex polygon (N, 2) in the
    plane's coordinates, CCW, m; ``(0, 2)`` when that part is empty or has no area seen
    along ``n`` (a box face lying in the plane, a box below it).
    """
    corners = box_corners(center, rotation, half)
    n = np.asarray(rotation_world, float)[:, 2]
    d = (corners - np.asarray(origin_world, float)) @ n
    pts = [corners[(d >= low_m) & (d <= high_m)]]
    for i, j in _EDGES:
        for level in (low_m, high_m):
            if (d[i] - level) * (d[j] - level) < 0.0:
                t = (level - d[i]) / (d[j] - d[i])
                pts.append((corners[i] + t * (corners[j] - corners[i]))[None, :])
    p3 = np.vstack(pts)
    if len(p3) < 3:
        return np.zeros((0, 2))
    hull = convex_hull(world_to_plane(np.asarray(origin_world, float),
                                      np.asarray(rotation_world, float), p3))
    if len(hull) < 3 or abs(signed_area(hull)) < 1e-12:
        return np.zeros((0, 2))
    return hull


def boxes_overlap(center_a: np.ndarray, rotation_a: np.ndarray, half_a: np.ndarray,
                  center_b: np.ndarray, rotation_b: np.ndarray, half_b: np.ndarray,
                  tol_m: float = 0.0) -> bool:
    """True if two boxes interpenetrate by more than ``tol_m`` (m) along every axis.

    Separating axis test over the 15 axes of two boxes (3 + 3 face normals, 9 edge
    cross products): boxes that only touch (a box standing on another) do not overlap.
    """
    ra, rb = np.asarray(rotation_a, float), np.asarray(rotation_b, float)
    ha, hb = np.asarray(half_a, float), np.asarray(half_b, float)
    t = np.asarray(center_b, float) - np.asarray(center_a, float)
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    axes += [np.cross(ra[:, i], rb[:, j]) for i in range(3) for j in range(3)]
    for axis in axes:
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:  # parallel edges: covered by the face normals
            continue
        u = axis / norm
        reach = np.sum(ha * np.abs(u @ ra)) + np.sum(hb * np.abs(u @ rb))
        if abs(float(u @ t)) >= reach - tol_m:
            return False
    return True
