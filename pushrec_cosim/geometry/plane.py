"""Points of a plane given by a frame: origin ``O`` (m, world) and rotation ``R = (t1 t2 n)``.

Plane coordinates ``u = (u1, u2)`` (m) are along the tangent axes ``t1, t2`` about ``O``:
``x = O + u1 t1 + u2 t2``. :class:`PlanarPolygon` gives a polygon held in plane
coordinates its world normal and vertices. Bottom floor: numpy only.
"""

from __future__ import annotations

import numpy as np


def plane_to_world(origin_world: np.ndarray, rotation_world: np.ndarray,
                   points_plane: np.ndarray) -> np.ndarray:
    """World positions (..., 3) of plane coordinates (..., 2), m."""
    return origin_world + points_plane @ rotation_world[:, :2].T


def world_to_plane(origin_world: np.ndarray, rotation_world: np.ndarray,
                   points_world: np.ndarray) -> np.ndarray:
    """Plane coordinates (..., 2) of world positions (..., 3) projected on the plane, m."""
    return (np.asarray(points_world) - origin_world) @ rotation_world[:, :2]


class PlanarPolygon:
    """Mixin: the world normal and vertices of a polygon lying in a framed plane.

    For a (frozen data)class with the attributes ``origin_world`` (3,), ``rotation_world``
    (3, 3), columns ``(t1, t2, n)``, and ``vertices_local`` (N, 2) in plane coordinates
    (m), e.g. an environment patch or a simple-model contact surface.
    """

    origin_world: np.ndarray
    rotation_world: np.ndarray
    vertices_local: np.ndarray

    @property
    def normal_world(self) -> np.ndarray:
        """(3,) the plane's unit normal ``n``, world frame."""
        return self.rotation_world[:, 2]

    @property
    def vertices_world(self) -> np.ndarray:
        """(N, 3) the polygon's vertices, world frame, m."""
        return plane_to_world(self.origin_world, self.rotation_world, self.vertices_local)
