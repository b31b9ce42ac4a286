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

Pure functions of the environment and the two sole poses. The apex alone does not make a
swing clear the edge: the sole must be that high while it is over the box, from
:attr:`SwingObstacle.enter_fraction` of its horizontal travel on; a near edge is reached
early in the step, when a raise that peaks at mid-swing is still low.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.geometry.polygon import (
    clip_by_polygon,
    convex_hull,
    halfplanes_of_polygon,
    signed_area,
)
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import (
    CLIP_HEIGHT_M,
    BoxSpec,
    Environment,
)

#: Overlaps of less than this area between the swept region and a box do not count, m^2.
_MIN_OVERLAP_M2 = 1e-8


@dataclass(frozen=True)
class SwingObstacle:
    """A box in the way of the swing sole.

    Attributes:
        name: the box's surface name.
        top_z_m: its highest point, m, world.
        height_above_start_m: ``top_z_m`` minus the start's z, m.
        enter_fraction, exit_fraction: the part ``[enter, exit]`` of the horizontal travel
            (0 at the start, 1 at P; the sole translated, in its start orientation) over
            which the sole is over the box: the swing must be above ``top_z_m`` + margin
            there (``exit_fraction = 1``: P is on the box).
    """

    name: str
    top_z_m: float
    height_above_start_m: float
    enter_fraction: float = 0.0
    exit_fraction: float = 1.0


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
    for s in environment.solids:
        if not isinstance(s, BoxSpec):
            continue
        corners = s.corners_world()
        if float(corners[:, 2].min()) - z0 >= CLIP_HEIGHT_M:
            continue  # a raised solid (a rail): the sole passes under it
        footprint = convex_hull(corners[:, :2])
        if len(footprint) < 3:
            continue
        overlap = clip_by_polygon(region, footprint)
        if len(overlap) < 3 or abs(signed_area(overlap)) < _MIN_OVERLAP_M2:
            continue
        top = float(corners[:, 2].max())
        enter, leave = _travel_over(footprint, start_world, target_world, sole_local,
                                    start_rotation)
        out.append(SwingObstacle(s.name, top, top - z0, enter, leave))
    return sorted(out, key=lambda o: -o.top_z_m)


def _travel_over(footprint: np.ndarray, start_world: np.ndarray, target_world: np.ndarray,
                 sole_local: np.ndarray | None, rotation: np.ndarray | None
                 ) -> tuple[float, float]:
    """``[enter, exit]`` fractions of the travel with the translated sole over the footprint.

    The sole at ``start + l d`` meets the footprint ``F`` when ``start + l d`` is in
    ``F - sole`` (Minkowski): a convex polygon, cut by the line into an interval of ``l``.
    """
    sole = bg.sole_rectangle_local() if sole_local is None else np.asarray(sole_local, float)
    r2 = np.eye(2) if rotation is None else np.asarray(rotation, float)[:2, :2]
    sole_xy = sole @ r2.T
    grown = convex_hull((footprint[:, None, :] - sole_xy[None, :, :]).reshape(-1, 2))
    a, b = halfplanes_of_polygon(grown)
    p0 = np.asarray(start_world, float)[:2]
    d = np.asarray(target_world, float)[:2] - p0
    lo, hi = 0.0, 1.0
    for ai, bi in zip(a, b, strict=True):  # ai . (p0 + l d) <= bi
        rate, slack = float(ai @ d), float(bi - ai @ p0)
        if abs(rate) < 1e-12:
            if slack < 0.0:
                return 1.0, 1.0  # never over it along the line (only the hull's corner)
        elif rate > 0.0:
            hi = min(hi, slack / rate)
        else:
            lo = max(lo, slack / rate)
    return (lo, hi) if lo <= hi else (1.0, 1.0)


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
