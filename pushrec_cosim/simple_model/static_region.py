r"""Static stability region (Bretl and Lall, IEEE T-RO 2008) for any set of contacts.

A point mass m at X is in static equilibrium with contact wrenches W if

    sum_i f_i = -m g = (0, 0, m g0)                                   (forces)
    sum_i O_i x f_i + tau_i = X x sum_i f_i = m g0 (X_y, -X_x, 0)     (moments about 0)
    A_i W_i <= b_i  for every contact (friction, COP, f_max, torsion)

(the z component of the moment does not involve X, and X_z drops out: the region is a set
of horizontal positions). This is linear in (W, X_x, X_y): the region is the projection
of a polytope onto the (X_x, X_y) plane, convex. Bretl's iterative projection finds it:
support points ``argmax a . c`` for directions ``a`` (one LP each); the inner polygon is
their convex hull, and each inner edge is refined along its outward normal until the
support point in that direction is within ``tol`` of the edge. The result is exact to
``tol`` for the contacts' linear constraints (with the default contact model, the exact
contact wrench cones: :mod:`.contact`).

A box ``|c| <= BOX_M`` keeps every LP bounded. A region that reaches the box is
unbounded (internal forces between non-coplanar contacts without an ``f_max``, or the
``"torsion"`` contact model without torsion rows on a tilted contact) or larger than the
box: :func:`solve_static_region` says so (``bounded = False``, ``reason``, decided by an LP
on the recession cone), :func:`static_region` raises :class:`StaticRegionUnbounded`, and
:func:`ray_extent` returns an infinite end. A clipped box is never returned as a region.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.errors import PlannerInfeasible, StaticRegionUnbounded
from pushrec_cosim.geometry.polygon import convex_hull, drop_collinear_vertices
from pushrec_cosim.simple_model._qp import PreparedLP, solve_lp, solve_qp
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.dynamics import skew

#: Half-size of the box bounding the horizontal COM in the LPs, m.
BOX_M = 10.0
#: A support point this close to the box (m) touches it.
_BOX_TOUCH_M = 1e-6
#: Number of rows of the box at the end of ``static_system``'s ``A_ub``.
_N_BOX = 4


@dataclass(frozen=True)
class StaticRegion:
    """Result of :func:`solve_static_region`.

    Attributes:
        vertices: (N, 2) counter-clockwise, world x-y, m; when not ``bounded``, the region
            clipped by the box ``|c| <= BOX_M`` (for a drawing only).
        bounded: False when the region reaches the box.
        reason: ``"bounded"``, ``"unbounded"`` or ``"beyond_box"``.
        n_lps: support LPs solved.
        solve_time: wall time, s.
    """

    vertices: np.ndarray
    bounded: bool
    reason: str
    n_lps: int
    solve_time: float

    def to_json(self, digits: int = 6) -> dict:
        """``{"vertices": [[x, y], ...] or None (unbounded), "bounded", "reason"}``, m."""
        return {"vertices": np.round(self.vertices, digits).tolist() if self.bounded
                else None, "bounded": self.bounded, "reason": self.reason}


def static_system(contacts: Sequence[ContactSurface], mass_kg: float, g0: float = GRAVITY_MPS2
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_eq, b_eq, A_ub, b_ub) over z = (W_1..W_n, c_x, c_y) for static equilibrium."""
    if not contacts:
        raise PlannerInfeasible("no contacts: static equilibrium is impossible "
                                "(give at least one contact surface)", reason="no_contacts")
    n = len(contacts)
    nz = 6 * n + 2
    a_eq = np.zeros((6, nz))
    b_eq = np.zeros(6)
    mg = mass_kg * g0
    for i, c in enumerate(contacts):
        a_eq[:3, 6 * i:6 * i + 3] = np.eye(3)
        a_eq[3:, 6 * i:6 * i + 3] = skew(c.origin_world)
        a_eq[3:, 6 * i + 3:6 * i + 6] = np.eye(3)
    b_eq[2] = mg
    a_eq[3, -1] = -mg  # moment_x - m g c_y = 0
    a_eq[4, -2] = mg   # moment_y + m g c_x = 0
    rows, rhs = [], []
    for i, c in enumerate(contacts):
        a, b = c.constraints_world()
        blk = np.zeros((len(a), nz))
        blk[:, 6 * i:6 * i + 6] = a
        rows.append(blk)
        rhs.append(b)
    box = np.zeros((4, nz))
    box[0, -2], box[1, -2], box[2, -1], box[3, -1] = 1, -1, 1, -1
    rows.append(box)
    rhs.append(np.full(4, BOX_M))
    # Scale the wrench columns by m g so the LP is well conditioned.
    scale = np.ones(nz)
    scale[:6 * n] = mg
    return a_eq * scale, b_eq, np.vstack(rows) * scale, np.concatenate(rhs)


def _support(lp: PreparedLP, direction: np.ndarray) -> np.ndarray | None:
    q = np.zeros(lp.A_eq.shape[1])
    q[-2:] = -np.asarray(direction, float)
    res = lp.solve(q)
    return None if not res.ok or res.x is None else res.x[-2:]


def _recession_reaches(system, direction: np.ndarray) -> bool:
    """True if the region's recession cone has a direction ``u`` with ``direction . u > 0``.

    The recession cone of the projection is the projection of the lifted polyhedron's:
    the equalities and contact rows made homogeneous, ``|u| <= 1`` instead of the box.
    """
    a_eq, _, a_ub, b_ub = system
    q = np.zeros(a_eq.shape[1])
    q[-2:] = -np.asarray(direction, float)
    rhs = np.concatenate([np.zeros(len(b_ub) - _N_BOX), np.ones(_N_BOX)])
    res = solve_lp(q, a_eq, np.zeros(len(a_eq)), a_ub, rhs)
    return bool(res.ok and res.x is not None and -res.objective > 1e-7)


def _in_recession(system, u: np.ndarray) -> bool:
    """True if the horizontal direction ``u`` is in the region's recession cone."""
    a_eq, _, a_ub, _ = system
    rows = a_ub[:-_N_BOX]
    res = solve_lp(np.zeros(a_eq.shape[1] - 2), a_eq[:, :-2], -a_eq[:, -2:] @ u,
                   rows[:, :-2], -rows[:, -2:] @ u)
    return bool(res.ok)


def _ccw_triangle(pts: list[np.ndarray], tol: float) -> list[np.ndarray]:
    """The three first support points counter-clockwise (their hull if degenerate)."""
    a, b, c = pts
    cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    if abs(cross) <= tol * tol:
        return list(convex_hull(np.array(pts)))
    return [a, b, c] if cross > 0 else [a, c, b]


def _touches_box(p: np.ndarray) -> bool:
    return bool(np.max(np.abs(p)) >= BOX_M - _BOX_TOUCH_M)


def static_feasible(contacts: Sequence[ContactSurface], mass_kg: float,
                    com_xy: np.ndarray) -> bool:
    """True if a static equilibrium exists with the COM above ``com_xy`` (m)."""
    a_eq, b_eq, a_ub, b_ub = static_system(contacts, mass_kg)
    fix = np.zeros((2, a_eq.shape[1]))
    fix[0, -2] = fix[1, -1] = 1.0
    res = solve_qp(None, np.zeros(a_eq.shape[1]), np.vstack([a_eq, fix]),
                   np.concatenate([b_eq, com_xy]), a_ub, b_ub)
    return res.ok


def ray_extent(contacts: Sequence[ContactSurface], mass_kg: float, start_xy: np.ndarray,
               direction_xy: np.ndarray) -> tuple[float, float] | None:
    """Interval ``[s_min, s_max]`` of s with ``start + s d`` in the static region (None: empty).

    An end is infinite when the region is unbounded along that way (module docstring).
    """
    a_eq, b_eq, a_ub, b_ub = static_system(contacts, mass_kg)
    nz = a_eq.shape[1]
    d = np.asarray(direction_xy, float)
    # z' = (W, s): c = start + s d.
    a_eq2 = np.hstack([a_eq[:, :-2], (a_eq[:, -2:] @ d)[:, None]])
    b_eq2 = b_eq - a_eq[:, -2:] @ start_xy
    a_ub2 = np.hstack([a_ub[:, :-2], (a_ub[:, -2:] @ d)[:, None]])
    b_ub2 = b_ub - a_ub[:, -2:] @ start_xy
    out = []
    for sign in (-1.0, 1.0):
        q = np.zeros(nz - 1)
        q[-1] = sign
        res = solve_lp(q, a_eq2, b_eq2, a_ub2, b_ub2)
        if not res.ok or res.x is None:
            return None
        s = float(res.x[-1])
        if _touches_box(start_xy + s * d) and _in_recession(
                (a_eq, b_eq, a_ub, b_ub), -sign * d):
            s = -sign * math.inf
        out.append(s)
    return out[1], out[0]


def solve_static_region(contacts: Sequence[ContactSurface], mass_kg: float,
                        tol: float = 1e-7, max_lps: int = 400) -> StaticRegion:
    """The static region (module docstring), bounded or not.

    Raises :class:`PlannerInfeasible` when no static equilibrium exists at all.
    """
    t0 = time.perf_counter()
    system = static_system(contacts, mass_kg)
    lp = PreparedLP(*system)
    pts = []
    for th in (0.0, 2 * math.pi / 3, 4 * math.pi / 3):
        p = _support(lp, np.array([math.cos(th), math.sin(th)]))
        if p is None:
            raise PlannerInfeasible("these contacts admit no static equilibrium anywhere "
                                    "(check the normals, mu and f_max)", reason="no_static")
        pts.append(p)
    n_lp = 3
    # Support points in boundary order (counter-clockwise). Each edge (a, b) is refined
    # along its outward normal: a support point beyond it goes between a and b (the points
    # stay in boundary order, so the polygon stays convex), else the edge is final.
    ring = _ccw_triangle(pts, tol)
    i = 0
    while len(ring) >= 3 and i < len(ring) and n_lp < max_lps:
        a, b = ring[i], ring[(i + 1) % len(ring)]
        e = b - a
        length = float(np.hypot(e[0], e[1]))
        p = None
        if length > tol:
            nrm = np.array([e[1], -e[0]]) / length
            p = _support(lp, nrm)
            n_lp += 1
            if p is not None and nrm @ (p - a) <= tol:
                p = None
        if p is None:
            i += 1
        else:
            ring.insert(i + 1, p)
    hull = convex_hull(np.array(ring))
    verts = drop_collinear_vertices(hull, 10 * tol) if len(hull) >= 3 else hull
    reason = "bounded"
    if any(_touches_box(p) for p in verts):
        dirs = [np.array(u, float) for u in ((1, 0), (-1, 0), (0, 1), (0, -1))]
        unbounded = any(_recession_reaches(system, u) for u in dirs)
        n_lp += 4
        reason = "unbounded" if unbounded else "beyond_box"
    return StaticRegion(verts, reason == "bounded", reason, n_lp, time.perf_counter() - t0)


def static_region(contacts: Sequence[ContactSurface], mass_kg: float, tol: float = 1e-7,
                  max_lps: int = 400) -> np.ndarray:
    """Vertices (N, 2), counter-clockwise, of the static region (m, world x-y).

    Raises :class:`PlannerInfeasible` when no static equilibrium exists at all and
    :class:`StaticRegionUnbounded` when the region is unbounded or beyond the box.
    """
    reg = solve_static_region(contacts, mass_kg, tol, max_lps)
    if not reg.bounded:
        what = ("is unbounded: internal forces between non-coplanar contacts are not "
                "limited; give every contact a finite f_max, or the exact cone model "
                "'corners'" if reg.reason == "unbounded" else
                f"extends beyond the planner's box |x|, |y| <= {BOX_M:g} m")
        raise StaticRegionUnbounded(f"the static region of {len(contacts)} contacts "
                                    f"({', '.join(c.name for c in contacts)}) {what}",
                                    reason=reg.reason, vertices_clipped=reg.vertices)
    return reg.vertices
