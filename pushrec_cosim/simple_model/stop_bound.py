r"""A cheap proof that a support change candidate cannot stop the COM (before its NLP).

The candidate NLP (:mod:`.support_change_nlp`) asks for wrenches over ``h`` periods that
bring the COM to rest (``Xd_F = 0``) with the contact wrench through the COM in every
period. Along a horizontal unit vector ``d`` (the push direction at t_E) and with
``e = z x d``, the ``e`` component of the moment balance about ``X_k`` reads

    X_d F_z - (X_z - z_0) F_d = sum_i c_i(W_i),
    c_i = f_z O_d - f_d (O_z - z_0) - tau . e

for any height ``z_0``. Every wrench of the exact corner cone is a non-negative sum of the
generators ``g_r`` (:func:`.wrench_cone.corner_generators_local`), each a unit normal force
at a sole corner ``p_r``; for a generator, ``c = f_z p_d - f_d (p_z - z_0)``. When every
generator has ``f_z > 0`` this gives ``c_i <= beta f_{i,z}`` with ``beta`` the largest
``c / f_z`` over the generators (the new contact: over its candidate region clipped to its
reach, the bound being linear in P per generator), so with ``h_k = X_{k,z} - z_0 > 0``

    acc_d,k >= -g F_z,k (beta - X_d,k)^+ / h_k

(``F_z,k`` the period's total vertical force in units of ``m g``). The right-hand side
does not decrease with ``X_d`` and the period map increases with ``X``, ``Xd`` and the
acceleration, so the trajectory that brakes with the bound is below the COM's at every
period. The vertical forces are free in ``[0, F_z,max]`` with ``sum_k F_z,k`` fixed by
``Zd_F = 0``; a branch and bound over boxes of them takes, per box, the largest forces for
the braking and the smallest for the heights ``h_k`` (and at least the NLP's lowest COM
height, :class:`.support_change.LegBounds`). A box is ruled out when its braked velocity
along ``d`` at t_F is still positive, its position at rest is beyond ``beta`` (a static
final state has ``X_d <= beta``) or beyond a stance leg's reach at a period end. When
every box is ruled out, no P of the region can stop the COM and the NLP would find none.
Why it never rejects a feasible candidate, and where it does not apply: docs/planner.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.simple_model.contact import ContactSurface

if TYPE_CHECKING:
    from pushrec_cosim.simple_model.support_change import LegBounds

#: A candidate is rejected when the braking bound's velocity along the push at t_F is above
#: this (m/s) or its rest position is beyond the support bound by more than
#: :data:`REJECT_BEYOND_M`: three orders of magnitude above the NLP's tolerance.
REJECT_SPEED_MPS = 0.02
REJECT_BEYOND_M = 0.01
#: A generator's vertical force below this (per unit normal force) makes the bound void.
_MIN_FZ = 1e-6
#: Slack on the vertical forces' budget (m g), above the NLP's tolerance on Zd_F.
_BUDGET_TOL = 1e-3
#: Boxes the branch and bound may visit before it gives up (no rejection).
_MAX_BOXES = 500
#: A box narrower than this (m g) in every force is not split further: no rejection.
_MIN_WIDTH = 0.02


def _applicable(c: ContactSurface) -> bool:
    return c.model == "corners" and np.isfinite(c.f_max)


def cannot_stop(stance: Sequence[ContactSurface], contact: ContactSurface, mass_kg: float,
                com_world: np.ndarray, com_vel_world: np.ndarray, period_s: float, h: int,
                patch, region_local: np.ndarray, disk: tuple[np.ndarray, float],
                legs: LegBounds | None) -> bool:
    """True when no P of the candidate region can stop the COM (module docstring).

    ``contact`` is the new contact (its origin is replaced by P); P lies in the polygon
    ``region_local`` (patch coordinates, m) and in the reach disk ``disk`` (centre, radius;
    patch coordinates, m). ``stance``, ``mass_kg``, the COM state at t_E (m, m/s), the
    period ``period_s`` (s) and ``h`` are those of the candidate NLP (with either final
    condition the COM is at rest at t_F), ``legs`` its stance legs' bounds (None or no
    lowest COM height: no proof). False means "not proven", not "feasible".
    """
    X, V = np.asarray(com_world, float), np.asarray(com_vel_world, float)
    speed = math.hypot(float(V[0]), float(V[1]))
    if (legs is None or not np.isfinite(legs.min_com_height_m) or speed < 1e-9
            or not all(_applicable(c) for c in [*stance, contact]) or len(region_local) < 3):
        return False
    d = np.array([V[0] / speed, V[1] / speed, 0.0])
    stance_of = [c.corner_forces_world() for c in stance]
    q, fn = contact.corner_forces_world()
    if min(float(np.min(f[:, 2])) for _, f in [*stance_of, (q, fn)]) <= _MIN_FZ:
        return False
    pts = np.vstack([np.asarray(c.origin_world, float) + o for c, (o, _) in
                     zip(stance, stance_of, strict=True)])
    fs = np.vstack([f for _, f in stance_of])
    z0 = float(np.min(pts[:, 2]))
    beta = float(np.max(pts @ d - (fs @ d) / fs[:, 2] * (pts[:, 2] - z0)))
    # the new contact: generator r at P gives l_r(u) = d.(P + q_r) - s_r (P_z + q_rz - z0),
    # linear in u (P = po + r2 u); its max over region and disk is at most the smaller of
    # its max over the polygon's vertices and over the disk
    po = np.asarray(patch.origin_world, float)
    r2 = np.asarray(patch.rotation_world, float)[:, :2]
    s_r = (fn @ d) / fn[:, 2]
    const = po @ d + q @ d - s_r * (po[2] + q[:, 2] - z0)
    grad = (r2.T @ d)[None, :] - s_r[:, None] * r2[2][None, :]
    centre, rad = disk
    on_poly = np.max(np.asarray(region_local, float) @ grad.T, axis=0)
    on_disk = np.asarray(centre, float) @ grad.T + float(rad) * np.linalg.norm(grad, axis=1)
    beta = max(beta, float(np.max(const + np.minimum(on_poly, on_disk))))
    mg = mass_kg * GRAVITY_MPS2
    fz_max = sum(c.f_max / mg * float(np.max(f[:, 2])) for c, (_, f) in
                 zip([*stance, contact], [*stance_of, (q, fn)], strict=True))
    h_rest = float(legs.min_com_height_m) - z0
    if float(X[2]) - z0 <= 0.0 or h_rest <= 0.0:
        return False
    # the vertical forces' budget: Zd_F = 0 makes sum_k F_z,k = h - Zd_E / (g T) (m g)
    budget = h - float(V[2]) / (GRAVITY_MPS2 * period_s) + _BUDGET_TOL
    bounded = [(float((a - o) @ d), float(a[2] - o[2]) - z0, float(r)) for a, o, r in
               zip(legs.ankles_world, legs.hip_offsets_world, legs.reaches_m, strict=True)
               if np.isfinite(r)]
    return _proven(_Braking(float(X @ d), float(V @ d), float(X[2]) - z0, float(V[2]),
                            h_rest, beta, period_s, h, bounded), min(fz_max, budget), budget)


class _Braking:
    """The braking bound's trajectory along d for vertical forces in a box (m g).

    ``legs``: per bounded stance leg ``(c_d, c_z, reach)``, ``c`` its ankle minus its hip
    offset (the COM stays within ``reach`` of it, m); heights above ``z_0``.
    """

    def __init__(self, x: float, v: float, z: float, vz: float, z_min: float, beta: float,
                 T: float, h: int, legs: list[tuple[float, float, float]]) -> None:
        self.x, self.v, self.z, self.vz, self.z_min = x, v, z, vz, z_min
        self.beta, self.T, self.h, self.legs = beta, T, h, legs

    def ruled_out(self, lo: list[float], hi: list[float]) -> bool:
        """No forces in ``[lo, hi]`` stop the COM (module docstring).

        Period k brakes with at most ``g hi_k (beta - x)^+ / h_k``, ``h_k`` the COM height
        above ``z_0`` with the forces ``lo`` (the lowest over the box, and at least the
        NLP's lowest height ``z_min``); the braked ``x`` is below the COM's at every period
        end, where each stance leg bounds it from above.
        """
        g, T, beta = GRAVITY_MPS2, self.T, self.beta
        x, v, z, vz = self.x, self.v, self.z, self.vz
        for k in range(self.h):
            hk = z if k == 0 else max(z, self.z_min)
            a = -g * hi[k] * max(beta - x, 0.0) / hk
            x, v = x + T * v + 0.5 * T * T * a, v + T * a
            az = g * (lo[k] - 1.0)
            z, vz = z + T * vz + 0.5 * T * T * az, vz + T * az
            zk = max(z, self.z_min)
            for c_d, c_z, reach in self.legs:
                dz, r = max(zk - c_z, 0.0), reach + REJECT_BEYOND_M
                if dz >= r or x > c_d + math.sqrt(r * r - dz * dz):
                    return True
        return v > REJECT_SPEED_MPS or x > beta + REJECT_BEYOND_M


def _proven(b: _Braking, fz_max: float, budget: float) -> bool:
    """No vertical forces in ``[0, fz_max]^h`` with sum <= ``budget`` stop the COM.

    Branch and bound on boxes of the vertical forces: the braked trajectory's end
    decreases with every force of ``hi`` and increases with every force of ``lo``, so a
    box's bound is below every trajectory in it.
    """
    even = [min(budget / b.h, fz_max)] * b.h
    if not b.ruled_out(even, even):
        return False  # a force sequence in the set the bound cannot rule out: no box will
    boxes = [([0.0] * b.h, [fz_max] * b.h)]
    for _ in range(_MAX_BOXES):
        if not boxes:
            return True
        lo, hi = boxes.pop()
        if sum(lo) > budget:
            continue
        if b.ruled_out(lo, hi):
            continue
        widths = [u - w for u, w in zip(hi, lo, strict=True)]
        j = widths.index(max(widths))
        if widths[j] < _MIN_WIDTH:
            return False  # a box the bound cannot rule out
        mid = 0.5 * (lo[j] + hi[j])
        lo2, hi1 = list(lo), list(hi)
        lo2[j], hi1[j] = mid, mid
        boxes += [(lo, hi1), (lo2, hi)]
    return False
