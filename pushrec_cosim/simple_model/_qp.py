"""Small dense LP/QP front-end over Clarabel (interior point), used by the simple model.

``solve_qp(P, q, A_eq, b_eq, A_ub, b_ub)`` minimises ``1/2 x'Px + q'x`` subject to
``A_eq x = b_eq`` and ``A_ub x <= b_ub`` (``P = None``: an LP).
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp

_SETTINGS = clarabel.DefaultSettings()
_SETTINGS.verbose = False
_SETTINGS.tol_gap_abs = 1e-9
_SETTINGS.tol_gap_rel = 1e-9
_SETTINGS.tol_feas = 1e-9


@dataclass(frozen=True)
class QPResult:
    ok: bool
    status: str
    x: np.ndarray | None
    objective: float


def solve_qp(P: np.ndarray | None, q: np.ndarray, A_eq: np.ndarray | None,
             b_eq: np.ndarray | None, A_ub: np.ndarray | None,
             b_ub: np.ndarray | None) -> QPResult:
    n = len(q)
    blocks, rhs, cones = [], [], []
    if A_eq is not None and len(A_eq):
        blocks.append(A_eq)
        rhs.append(b_eq)
        cones.append(clarabel.ZeroConeT(len(A_eq)))
    if A_ub is not None and len(A_ub):
        blocks.append(A_ub)
        rhs.append(b_ub)
        cones.append(clarabel.NonnegativeConeT(len(A_ub)))
    A = sp.csc_matrix(np.vstack(blocks))
    b = np.concatenate(rhs).astype(float)
    Pm = sp.csc_matrix((n, n)) if P is None else sp.triu(sp.csc_matrix(P), format="csc")
    solver = clarabel.DefaultSolver(Pm, np.asarray(q, float), A, b, cones, _SETTINGS)
    sol = solver.solve()
    status = str(sol.status)
    ok = status in ("Solved", "AlmostSolved")
    x = np.array(sol.x) if ok else None
    return QPResult(ok, status, x, float(sol.obj_val) if ok else float("nan"))
