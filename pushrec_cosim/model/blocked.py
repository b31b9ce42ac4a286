"""Patches behind a tall solid: no limb reaches them through it (walls, issue 18).

The support change's reach test is a sphere about the hip or the shoulder: it does not see
solids. Without this rule a foot pushed towards env3's wall "stepped" through the 2 m wall
onto the ground beyond it (P at x = 0.96 m, the wall from 0.5 to 0.7 m).

Rule (:func:`unblocked_patches`), seen from above from the body (the COM's horizontal
position at t_BR): a box that rises more than
:data:`~pushrec_cosim.config.defaults.MAX_STEP_OVER_M` above a patch's lowest point casts a
**shadow**, the box's footprint and everything behind it, ``{p0 + t (f - p0): f in the
footprint, t >= 1}`` (convex). A patch that faces up (normal z > 0.5: where a foot may
land) loses its part in the shadow: the convex pieces left
(:func:`~pushrec_cosim.geometry.polygon.subtract_convex`, as solids cut patches in
:mod:`.environment`) keep the patch's name, normal and mu. Any other patch (a wall's face)
is dropped when the straight path to every one of its vertices runs through the inside of
the footprint (not only along its edge: a wall's own front face, whose vertices lie on the
footprint's edge, stays). A box lower than that (a step) is something to step onto or over
(:mod:`.swing_clearance`). Planes are not solids here (a slope is stepped onto). The
shadow is a straight-line view: a leg that could swing around a wall's end is not
considered.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.geometry.polygon import (
    convex_hull,
    halfplanes_of_polygon,
    point_polygon_distance,
    subtract_convex,
)
from pushrec_cosim.model.environment import BoxSpec, ContactPatch, Environment

#: A segment counts as running through a footprint over more than this length, m.
_INSIDE_M = 1e-6
#: Patches facing up more than this (normal z) lose their shadowed part; others are kept
#: or dropped whole.
_UP_Z = 0.5
#: The shadow polygon reaches this far beyond the box (m, times the box's distance): past
#: any patch (a plane's patch is a 10 m square).
_SHADOW_M = 100.0
#: Pieces of a patch smaller than this are dropped, m^2.
_MIN_AREA_M2 = 1e-6


def segment_inside_length(a: np.ndarray, b: np.ndarray, A: np.ndarray, c: np.ndarray
                          ) -> float:
    """Length (m) of the part of segment ``a``-``b`` (2-D) strictly inside ``{x: A x <= c}``."""
    d = b - a
    lo, hi = 0.0, 1.0
    for row, rhs in zip(A, c, strict=True):
        num, den = rhs - row @ a, row @ d
        if abs(den) < 1e-15:
            if num <= 0.0:
                return 0.0
            continue
        t = num / den
        if den > 0:
            hi = min(hi, t)
        else:
            lo = max(lo, t)
    return max(hi - lo, 0.0) * float(np.linalg.norm(d))


def unblocked_patches(environment: Environment, patches: Sequence[ContactPatch],
                      from_world: np.ndarray, max_step_over_m: float = D.MAX_STEP_OVER_M
                      ) -> list[ContactPatch]:
    """``patches`` without those blocked from ``from_world`` (module docstring), in order.

    The same list (its patches in the same order) when no box is taller than
    ``max_step_over_m``: environments without walls plan as before.
    """
    tall = []
    for s in environment.solids:
        if not isinstance(s, BoxSpec):
            continue
        corners = s.corners_world()
        footprint = convex_hull(corners[:, :2])
        if len(footprint) >= 3 and np.ptp(corners[:, 2]) > max_step_over_m:
            tall.append((float(corners[:, 2].max()), footprint,
                         halfplanes_of_polygon(footprint)))
    if not tall:
        return list(patches)
    p0 = np.asarray(from_world, float)[:2]
    out: list[ContactPatch] = []
    for patch in patches:
        v = patch.vertices_world
        floor = float(v[:, 2].min())
        walls = [(fp, hp) for top, fp, hp in tall if top - floor > max_step_over_m]
        if patch.normal_world[2] > _UP_Z:
            out.extend(_outside_shadows(patch, walls, p0))
        elif not any(all(segment_inside_length(p0, q[:2], *hp) > _INSIDE_M for q in v)
                     for _, hp in walls):
            out.append(patch)
    return out


def _outside_shadows(patch: ContactPatch, walls: list, p0: np.ndarray) -> list[ContactPatch]:
    """The convex pieces of an upward patch outside the walls' shadows from ``p0``."""
    r = patch.rotation_world
    m = r[:2, :2]  # patch coordinates u -> world x-y: o_xy + m u
    o = patch.origin_world[:2]
    pieces = [patch.vertices_local]
    for fp, _ in walls:
        if point_polygon_distance(p0, fp) == 0.0:
            continue  # the body above the box: no shadow
        reach = _SHADOW_M / max(float(np.min(np.linalg.norm(fp - p0, axis=1))), 1e-3)
        shadow = convex_hull(np.vstack([fp, p0 + reach * (fp - p0)]))
        A, c = halfplanes_of_polygon(shadow)
        Au, cu = A @ m, c - A @ o
        pieces = [q for poly in pieces for q in subtract_convex(poly, Au, cu, _MIN_AREA_M2)]
    if len(pieces) == 1 and pieces[0] is patch.vertices_local:
        return [patch]
    out = []
    for q in pieces:
        centre = q.mean(axis=0)
        out.append(dataclasses.replace(patch, origin_world=patch.origin_world + r[:, :2] @ centre,
                                       vertices_local=q - centre))
    return out
