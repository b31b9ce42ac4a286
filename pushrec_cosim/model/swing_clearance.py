r"""How high the swing sole must rise to clear the obstacles between its start and P.

The swing sole moves from its start (sole frame origin, world, m) to the planned contact
position P. Seen from above it sweeps, for a straight horizontal path, the convex hull of
the sole polygon at the start and at P (the path grown by the sole's extent: its
half-width to the sides, its toe and heel along the path). Every box whose vertical
projection meets that region is in the way; the sole has to pass above the highest of
them, with a margin:

``apex = max(0, max_box (top_z - start_z) + margin_m)``, m above the start,

where ``top_z`` is the box's highest corner (exact for a level box; an upper bound for a
tilted one). A box the sole lands on (P on its top) counts: the sole must be over its top
before it comes down. 0 when nothing is in the way. Planes (a slope) are not obstacles
here: a swing that follows the straight line to P on a plane stays above it.

Pure functions of the environment and the two sole poses; the swing trajectory's apex is
``max(default raise, swing_apex_height(...))`` (:data:`~pushrec_cosim.config.defaults.
SWING_CLEARANCE_M` is the default raise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.geometry.polygon import clip_by_polygon, convex_hull, signed_area
from pushrec_cosim.geometry.solid import box_corners
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import BoxSpec, Environment, box_rotation

#: Overlaps of less than this area between the swept region and a box do not count, m^2.
_MIN_OVERLAP_M2 = 1e-8


@dataclass(frozen=True)
class SwingObstacle:
    """A box in the way of the swing sole.

    Attributes:
        name: the box's surface name.
        top_z_m: its highest point, m, world.
        height_above_start_m: ``top_z_m`` minus the start's z, m.
    """

    name: str
    top_z_m: float
    height_above_start_m: float


def swept_sole_region(start_world: np.ndarray, target_world: np.ndarray,
                      sole_local: np.ndarray | None = None,
                      start_rotation: np.ndarray | None = None,
                      target_rotation: np.ndarray | None = None) -> np.ndarray:
    """(N, 2) CCW polygon, world x-y, m: the soles at the start and at P and all between.

    ``sole_local``: the sole polygon about its frame origin (default the VH's,
    :func:`~pushrec_cosim.model.body_geometry.sole_rectangle_local`); the rotations (3x3,
    world) orient it at each end (default: aligned with the world axes).
    """
    sole = bg.sole_rectangle_local() if sole_local is None else np.asarray(sole_local, float)
    pts = []
    for origin, rot in ((start_world, start_rotation), (target_world, target_rotation)):
        r2 = np.eye(2) if rot is None else np.asarray(rot, float)[:2, :2]
        pts.append(np.asarray(origin, float)[:2] + sole @ r2.T)
    return convex_hull(np.vstack(pts))


def swing_obstacles(environment: Environment, start_world: np.ndarray,
                    target_world: np.ndarray, sole_local: np.ndarray | None = None,
                    start_rotation: np.ndarray | None = None,
                    target_rotation: np.ndarray | None = None) -> list[SwingObstacle]:
    """The boxes whose vertical projection meets :func:`swept_sole_region`, highest first."""
    region = swept_sole_region(start_world, target_world, sole_local, start_rotation,
                               target_rotation)
    z0 = float(np.asarray(start_world, float)[2])
    out = []
    for s in environment.surfaces:
        if not isinstance(s, BoxSpec):
            continue
        corners = box_corners(np.asarray(s.center), box_rotation(s.rpy_deg),
                              np.asarray(s.size) / 2.0)
        footprint = convex_hull(corners[:, :2])
        if len(footprint) < 3:
            continue
        overlap = clip_by_polygon(region, footprint)
        if len(overlap) < 3 or abs(signed_area(overlap)) < _MIN_OVERLAP_M2:
            continue
        top = float(corners[:, 2].max())
        out.append(SwingObstacle(s.name, top, top - z0))
    return sorted(out, key=lambda o: -o.top_z_m)


def swing_apex_height(environment: Environment, start_world: np.ndarray,
                      target_world: np.ndarray, sole_local: np.ndarray | None = None,
                      margin_m: float = D.SWING_OBSTACLE_MARGIN_M,
                      start_rotation: np.ndarray | None = None,
                      target_rotation: np.ndarray | None = None) -> float:
    """Height (m above the start) the swing sole must reach to clear the boxes on its way.

    ``max(0, highest box top in the way - start z + margin_m)`` (module docstring); 0 when
    no box is in the way.
    """
    obstacles = swing_obstacles(environment, start_world, target_world, sole_local,
                                start_rotation, target_rotation)
    if not obstacles:
        return 0.0
    return max(0.0, obstacles[0].height_above_start_m + margin_m)
