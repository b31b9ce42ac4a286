"""Points of a plane given by a frame: origin ``O`` (m, world) and rotation ``R = (t1 t2 n)``.

Plane coordinates ``u = (u1, u2)`` (m) are along the tangent axes ``t1, t2`` about ``O``:
``x = O + u1 t1 + u2 t2``. Bottom floor: numpy only.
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
