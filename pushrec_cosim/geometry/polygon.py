r"""2-D polygons: area, convex hull, half-planes, clipping, insetting, distance, centroid.

Conventions: a polygon is an ``(N, 2)`` array of vertices (m, in whatever plane axes the
caller uses), counter-clockwise (CCW) unless a function says otherwise; a convex polygon is
also the set ``{x : A x <= b}`` of its edge half-planes, with unit outward normals as the
rows of ``A`` (:func:`halfplanes_of_polygon`). A result with fewer than three vertices is
an empty polygon, returned as a ``(0, 2)`` array.

Why not shapely or scipy everywhere. :func:`convex_hull` is Andrew's monotone chain (a few
dozen points per call; importing ``scipy.spatial`` for Qhull costs ~1 s on this project's
machine, more than a whole plan, and ``tests/geometry`` checks the hull against Qhull).
Clipping stays hand-written Sutherland-Hodgman: the planner clips small convex polygons
(4 to 20 vertices) by one half-plane at a time, thousands of times per plan, where a
numpy loop over the edges takes microseconds; ``scipy.spatial.HalfspaceIntersection``
needs an interior point and returns unordered vertices, and shapely (not a dependency of
the project) works on general, possibly non-convex, shapes at the cost of a conversion
per call. The other helpers are closed forms (shoelace area and centroid, point-segment
distance) in a few numpy lines. ``tests/geometry`` checks each against closed-form results
and against scipy.

Bottom floor: numpy only.
"""

from __future__ import annotations

import math

import numpy as np

_EMPTY = np.zeros((0, 2))
#: :func:`convex_hull`: a point between its neighbours whose turn has a smaller sine is
#: on their edge (rounding; Qhull merges such points too).
_COLLINEAR_SINE = 1e-12


def _next(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, -1, axis=0)``: each vertex's successor (without roll's generality)."""
    return np.concatenate((a[1:], a[:1]))


def signed_area(vertices: np.ndarray) -> float:
    """Shoelace area of a simple polygon (N, 2): positive when CCW, negative when CW, m^2."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x * _next(y) - _next(x) * y))


def counterclockwise(vertices: np.ndarray) -> np.ndarray:
    """The polygon in CCW order: reversed (a view) when its signed area is negative."""
    v = np.asarray(vertices)
    return v[::-1] if signed_area(v) < 0 else v


def polygon_centroid(vertices: np.ndarray, min_area: float = 1e-12) -> np.ndarray:
    """(2,) area centroid of a simple polygon (either orientation), m.

    Raises ``ValueError`` when ``|area| < min_area`` (m^2): the centroid is then undefined.
    """
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    cr = x * _next(y) - _next(x) * y
    a = 0.5 * cr.sum()
    if abs(a) < min_area:
        raise ValueError(f"the polygon has no area ({a:.3g} m^2): no centroid")
    cx = ((x + _next(x)) * cr).sum() / (6 * a)
    cy = ((y + _next(y)) * cr).sum() / (6 * a)
    return np.array([cx, cy])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of 2-D points, CCW, from the lexicographically smallest.

    Andrew's monotone chain on the distinct points; points on an edge (to rounding) are not
    vertices.
    Degenerate sets are returned as they are: fewer than three distinct points sorted,
    collinear points as the two ends of their segment.
    """
    p = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)  # sorted
    if len(p) < 3:
        return p
    pts = p.tolist()

    def chain(order: range) -> list[int]:
        out: list[int] = []
        for i in order:
            x, y = pts[i]
            while len(out) >= 2:
                (ax, ay), (bx, by) = pts[out[-2]], pts[out[-1]]
                if (bx - ax) * (y - ay) - (by - ay) * (x - ax) > 0.0:  # a left turn
                    break
                out.pop()
            out.append(i)
        return out

    lower, upper = chain(range(len(pts))), chain(range(len(pts) - 1, -1, -1))
    idx = lower[:-1] + upper[:-1]
    while len(idx) > 3:  # drop the vertices on their neighbours' edge to rounding
        for j in range(len(idx)):
            (ax, ay), (bx, by), (x, y) = pts[idx[j - 1]], pts[idx[j]], pts[idx[(j + 1) % len(idx)]]
            cross = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
            if cross <= _COLLINEAR_SINE * math.hypot(bx - ax, by - ay) * math.hypot(x - ax,
                                                                                y - ay):
                del idx[j]
                break
        else:
            break
    if len(idx) < 3:  # all on one line
        return p[[0, -1]]
    k = min(range(len(idx)), key=lambda j: idx[j])  # from the lexicographically smallest
    return p[idx[k:] + idx[:k]]


def drop_collinear_vertices(vertices: np.ndarray, tol: float) -> np.ndarray:
    """The polygon without the vertices closer than ``tol`` (m) to their neighbours' line.

    Removed one at a time until none is left (never below three vertices).
    """
    v = np.asarray(vertices)
    keep = True
    while keep and len(v) > 3:
        keep = False
        for i in range(len(v)):
            a, b, c = v[i - 1], v[i], v[(i + 1) % len(v)]
            e = c - a
            dist = abs(e[0] * (b[1] - a[1]) - e[1] * (b[0] - a[0])) / max(np.linalg.norm(e), 1e-15)
            if dist < tol:
                v = np.delete(v, i, axis=0)
                keep = True
                break
    return v


def sort_counterclockwise(points: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """The points sorted by their angle about ``centre`` (default: the origin), CCW from -pi.

    For the vertices of a convex polygon containing ``centre``, this is the polygon, CCW.
    """
    p = np.asarray(points, dtype=float)
    d = p if centre is None else p - np.asarray(centre, dtype=float)
    return p[np.argsort(np.arctan2(d[:, 1], d[:, 0]))]


def halfplanes_of_polygon(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) with ``A x <= b`` describing a CCW convex polygon (N, 2).

    Row i is edge i (vertex i to i+1): ``A[i]`` its unit outward normal, ``b[i]`` its
    distance from the origin along it (m).
    """
    v = np.asarray(vertices, dtype=float)
    e = _next(v) - v
    a = np.column_stack([e[:, 1], -e[:, 0]])
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    return a, np.einsum("ij,ij->i", a, v)


def contains_point(vertices: np.ndarray, point: np.ndarray, tol: float = 0.0) -> bool:
    """True if the point is in the CCW convex polygon grown by ``tol`` (m) along each normal."""
    a, b = halfplanes_of_polygon(vertices)
    return bool(np.all(a @ np.asarray(point) <= b + tol))


def clip_by_halfplane(poly: np.ndarray, a: np.ndarray, b: float) -> np.ndarray:
    """Sutherland-Hodgman clip of a convex polygon by the half-plane ``a . x <= b``.

    ``a`` need not be a unit vector. The result keeps the orientation of ``poly``; it is a
    ``(0, 2)`` array when nothing is left. In Python floats: the planner's polygons have 4-12
    vertices, for which numpy's per-element overhead costs 4x the arithmetic.
    """
    pts = np.asarray(poly, dtype=float).tolist()
    a0, a1 = float(a[0]), float(a[1])
    b = float(b)
    f = [a0 * x + a1 * y - b for x, y in pts]
    out = []
    n = len(pts)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        fp, fq = f[i], f[j]
        if fp <= 0:
            out.append(pts[i])
        if fp * fq < 0:
            (px, py), (qx, qy) = pts[i], pts[j]
            out.append([px + (qx - px) * fp / (fp - fq), py + (qy - py) * fp / (fp - fq)])
    return np.array(out) if out else _EMPTY.copy()


def clip_by_halfplanes(poly: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Clip a convex polygon by every half-plane ``a[i] . x <= b[i]`` in turn.

    Returns a ``(0, 2)`` array as soon as fewer than three vertices are left.
    """
    for ai, bi in zip(a, b, strict=True):
        poly = clip_by_halfplane(poly, ai, bi)
        if len(poly) < 3:
            return _EMPTY.copy()
    return poly


def clip_by_polygon(poly: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Intersection of two convex polygons (``clip`` CCW), in the orientation of ``poly``."""
    return clip_by_halfplanes(poly, *halfplanes_of_polygon(clip))


def halfplane_intersection(a: np.ndarray, b: np.ndarray, box_half_m: float = 1e3
                           ) -> np.ndarray:
    """CCW polygon ``{x : A x <= b}`` within the square ``|x_i| <= box_half_m`` (m).

    The square bounds it when the half-planes do not; ``(0, 2)`` when empty or degenerate.
    """
    s = box_half_m
    square = np.array([[-s, -s], [s, -s], [s, s], [-s, s]])
    return clip_by_halfplanes(square, a, b)


def inset_halfplanes(a: np.ndarray, b: np.ndarray, shape: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes of the offsets ``u`` for which ``shape + u`` lies inside ``A x <= b``.

    The Minkowski difference of a convex polygon (its half-planes) and a shape (its
    vertices, (M, 2), about the shape's own origin): each edge moves inwards by the
    shape's support along its normal, ``b_i - max_j a_i . s_j``. E.g. where an ankle may
    be so that the whole sole is on a patch.
    """
    return a, b - np.max(a @ np.asarray(shape).T, axis=1)


def inset_rectangle(vertices: np.ndarray, margin: float) -> np.ndarray:
    """An axis-aligned rectangle (its corners) containing the origin, shrunk by ``margin``.

    Each edge moves ``margin`` (m) towards the origin (each coordinate moves by ``margin``
    towards 0).
    """
    v = np.asarray(vertices)
    return v - margin * np.sign(v)


def point_polygon_distance(p: np.ndarray, poly: np.ndarray) -> float:
    """Distance (m) from a 2-D point to a CCW convex polygon: 0 inside or on it.

    ``inf`` for a polygon of fewer than three vertices.
    """
    if len(poly) < 3:
        return math.inf
    q0 = poly
    e = _next(poly) - q0
    r = p - q0
    if np.all(e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0] >= -1e-12 * np.hypot(e[:, 0], e[:, 1])):
        return 0.0
    t = np.clip(np.einsum("ij,ij->i", r, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-18),
                0.0, 1.0)
    d = r - t[:, None] * e
    return float(np.sqrt(np.min(np.einsum("ij,ij->i", d, d))))


def subtract_convex(poly: np.ndarray, a: np.ndarray, b: np.ndarray, min_area: float = 1e-9
                    ) -> list[np.ndarray]:
    """Convex pieces whose union is ``poly`` minus the interior of ``{x : A x <= b}``.

    ``poly`` is a convex polygon; the hole is convex, given by its half-planes (rows of
    ``A`` need not be unit vectors). The difference is not convex; its pieces are the parts
    of ``poly`` beyond each hole edge, ``poly ∩ {a_i . x >= b_i}``: they overlap near the
    hole's corners, and a convex shape lying in ``poly`` outside the hole lies whole in one
    piece when one of the hole's edges separates it from the hole (always so for a shape
    whose edges are parallel to the hole's, e.g. a sole beside an aligned box footprint).
    ``[poly]`` when the hole leaves ``poly`` untouched (their intersection has less than
    ``min_area``, m^2); pieces of less than ``min_area`` are dropped.
    """
    inter = clip_by_halfplanes(poly, a, b)
    if len(inter) < 3 or abs(signed_area(inter)) < min_area:
        return [poly]
    pieces = []
    for ai, bi in zip(a, b, strict=True):
        piece = clip_by_halfplane(poly, -np.asarray(ai), -float(bi))
        if len(piece) >= 3 and abs(signed_area(piece)) >= min_area:
            pieces.append(piece)
    return pieces


def contains_polygon(outer: np.ndarray, inner: np.ndarray, tol: float = 1e-9) -> bool:
    """True if every vertex of ``inner`` is in the CCW convex ``outer`` grown by ``tol`` (m)."""
    a, b = halfplanes_of_polygon(outer)
    return bool(np.all(np.asarray(inner) @ a.T <= b + tol))
