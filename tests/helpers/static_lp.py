"""An independent static-equilibrium LP (scipy HiGHS) on raw corner forces.

Shared by the static-region tests (tests/simple_model): written without the package's
wrench matrices, so that it checks them.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from pushrec_cosim.simple_model.dynamics import skew

M = 79.0
G0 = 9.81


def independent_support(contacts, direction, mass=M, g0=G0, k=4) -> float | None:
    """max direction . X over static equilibria, from raw corner forces (scipy HiGHS).

    Written without the package's matrices: one world force per polygon corner, the
    corner's k-facet pyramid ``u_j . f <= mu cos(pi/k) n . f`` (u_j at 2 pi j / k in the
    contact's tangent axes), the sum of a contact's normal forces <= f_max, the force and
    moment balance of the point mass at X = (x, y, free z). Forces in units of m g.
    None when the LP is unbounded.
    """
    corners = [c.origin_world + c.rotation_world[:, :2] @ v
               for c in contacts for v in c.vertices_local]
    nv = 3 * len(corners) + 2  # corner forces (world), then X_x, X_y
    rows, rhs = [], []
    i = 0
    for c in contacts:
        t1, t2, n = c.rotation_world.T
        mine = range(i, i + len(c.vertices_local))
        for ic in mine:
            for j in range(k):
                u = np.cos(2 * np.pi * j / k) * t1 + np.sin(2 * np.pi * j / k) * t2
                r = np.zeros(nv)
                r[3 * ic:3 * ic + 3] = u - c.mu * np.cos(np.pi / k) * n
                rows.append(r)
                rhs.append(0.0)
        if np.isfinite(c.f_max):
            r = np.zeros(nv)
            for ic in mine:
                r[3 * ic:3 * ic + 3] = n
            rows.append(r)
            rhs.append(c.f_max / (mass * g0))
        i += len(c.vertices_local)
    a_ub = np.array(rows)
    a_eq = np.zeros((6, nv))
    for i, p in enumerate(corners):
        a_eq[:3, 3 * i:3 * i + 3] = np.eye(3)
        a_eq[3:, 3 * i:3 * i + 3] = skew(p)  # p x f
    a_eq[3, -1] = -1.0  # moment_x = (X x e_z)_x = X_y  (in units of m g)
    a_eq[4, -2] = 1.0   # moment_y = -X_x
    b_eq = np.array([0, 0, 1.0, 0, 0, 0])
    cost = np.zeros(nv)
    cost[-2:] = -np.asarray(direction, float)
    res = linprog(cost, A_ub=a_ub, b_ub=np.array(rhs), A_eq=a_eq, b_eq=b_eq,
                  bounds=[(None, None)] * nv, method="highs")
    if res.status == 3:
        return None
    assert res.status == 0, res.message
    return -res.fun
