"""Small dense LP/QP front-end over Clarabel (interior point), used by the simple model.

``solve_qp(P, q, A_eq, b_eq, A_ub, b_ub)`` minimises ``1/2 x'Px + q'x`` subject to
``A_eq x = b_eq`` and ``A_ub x <= b_ub`` (``P = None``: an LP).

``solve_lp`` solves the small dense LPs of the simple model (fall indicator, ~40 x 12) with
DAQP (dense dual active set, proximal point for the LP: ~10 us against ~240 us for
building and solving with Clarabel) and falls back to :func:`solve_qp` (Clarabel) when DAQP
does not report an optimum, so that infeasibility is still told by the interior point;
``solve_dense_qp`` does the same for a positive definite QP (the kinetic-energy steps).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

# clarabel, daqp, scipy.sparse: imported where they are used: a process that imports the simple
# model without planning (the Controller FMU, through recovery.roles) does not need them.


@functools.cache
def _settings():
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = 1e-9
    settings.tol_gap_rel = 1e-9
    settings.tol_feas = 1e-9
    return settings


@dataclass(frozen=True)
class DenseQPSolution:
    """What :func:`solve_qp` / :func:`solve_lp` found.

    Attributes:
        ok: an optimum was found (Clarabel ``Solved`` or ``AlmostSolved``, or DAQP's
            optimum passing the feasibility re-check).
        status: the solver's status string.
        x: the minimiser, or ``None`` when not ``ok``.
        objective: the cost at ``x`` (``nan`` when not ``ok``).

    (The whole-body controller's result is :class:`pushrec_cosim.wbc.qp.QPResult`.)
    """

    ok: bool
    status: str
    x: np.ndarray | None
    objective: float


def solve_qp(P: np.ndarray | None, q: np.ndarray, A_eq: np.ndarray | None,
             b_eq: np.ndarray | None, A_ub: np.ndarray | None,
             b_ub: np.ndarray | None) -> DenseQPSolution:
    import clarabel
    import scipy.sparse as sp

    n = len(q)
    blocks: list[np.ndarray] = []
    rhs: list[np.ndarray] = []
    cones = []
    for name, A_k, b_k, cone in (("A_eq", A_eq, b_eq, clarabel.ZeroConeT),
                                 ("A_ub", A_ub, b_ub, clarabel.NonnegativeConeT)):
        if A_k is None or not len(A_k):
            continue
        if b_k is None:
            raise ValueError(f"solve_qp: {name} given without its right-hand side")
        blocks.append(A_k)
        rhs.append(b_k)
        cones.append(cone(len(A_k)))
    A = _dense_to_csc(np.vstack(blocks))
    b = np.concatenate(rhs).astype(float)
    Pm = sp.csc_matrix((n, n)) if P is None else _dense_to_csc(P, upper=True)
    solver = clarabel.DefaultSolver(Pm, np.asarray(q, float), A, b, cones, _settings())
    sol = solver.solve()
    status = str(sol.status)
    ok = status in ("Solved", "AlmostSolved")
    x = np.array(sol.x) if ok else None
    return DenseQPSolution(ok, status, x, float(sol.obj_val) if ok else float("nan"))


def _dense_to_csc(M: np.ndarray, upper: bool = False):
    """``scipy.sparse.csc_matrix(M)`` (of its upper triangle when ``upper``), the same arrays.

    Built from the dense array's nonzeros directly: a third of the time of scipy's
    conversion through COO with its checks, which was most of a kinetic-step QP's cost.
    """
    import scipy.sparse as sp

    M = np.asarray(M, dtype=float)
    mask = M != 0
    if upper:
        mask &= ~np.tri(M.shape[0], M.shape[1], -1, dtype=bool)
    cols, rows = np.nonzero(mask.T)
    indptr = np.zeros(M.shape[1] + 1, dtype=np.int32)
    np.cumsum(np.count_nonzero(mask, axis=0), out=indptr[1:])
    return sp.csc_matrix((M[rows, cols], rows.astype(np.int32), indptr), shape=M.shape)


#: DAQP: proximal weight of the LP iterations, and primal feasibility tolerance.
_DAQP_EPS_PROX = 1e-2
_DAQP_PRIMAL_TOL = 1e-10


def solve_lp(q: np.ndarray, A_eq: np.ndarray, b_eq: np.ndarray, A_ub: np.ndarray,
             b_ub: np.ndarray) -> DenseQPSolution:
    """``min q'x`` s.t. ``A_eq x = b_eq``, ``A_ub x <= b_ub`` (dense, DAQP, Clarabel fallback)."""
    q = np.asarray(q, float)
    return _daqp_first(None, q, A_eq, b_eq, A_ub, b_ub, _DAQP_EPS_PROX)


def solve_dense_qp(P: np.ndarray, q: np.ndarray, A_eq: np.ndarray, b_eq: np.ndarray,
                   A_ub: np.ndarray, b_ub: np.ndarray) -> DenseQPSolution:
    """:func:`solve_qp` for a positive definite ``P``: DAQP first, Clarabel as the fallback.

    The kinetic-energy steps' QPs (6-12 variables): DAQP's dense active set ends on the
    active constraints where Clarabel's interior point stops within its tolerance, at a
    fraction of the set-up, and a process that plans only these needs no ``scipy.sparse``
    (docs/performance.md).
    """
    return _daqp_first(np.asarray(P, float), np.asarray(q, float), A_eq, b_eq, A_ub, b_ub,
                       0.0)


def _daqp_first(P: np.ndarray | None, q: np.ndarray, A_eq: np.ndarray, b_eq: np.ndarray,
                A_ub: np.ndarray, b_ub: np.ndarray, eps_prox: float) -> DenseQPSolution:
    """DAQP's optimum if it reports one that passes the feasibility re-check, else Clarabel's.

    ``P`` None: an LP (DAQP's proximal point iterations, ``eps_prox`` > 0). Clarabel tells
    the infeasible problems.
    """
    import daqp

    n, m_eq, m_ub = len(q), len(A_eq), len(A_ub)
    A = np.ascontiguousarray(np.vstack([A_eq, A_ub]), dtype=float)
    bu = np.concatenate([b_eq, b_ub]).astype(float)
    bl = np.concatenate([b_eq, np.full(m_ub, -1e30)]).astype(float)
    sense = np.concatenate([np.full(m_eq, 5, dtype=np.int32), np.zeros(m_ub, dtype=np.int32)])
    H = np.zeros((n, n)) if P is None else np.ascontiguousarray(P)
    x, _, exitflag, _ = daqp.solve(H, q.copy(), A, bu, bl, sense, eps_prox=eps_prox,
                                   primal_tol=_DAQP_PRIMAL_TOL)
    if exitflag == 1:
        x = np.asarray(x, float)
        if (np.max(np.abs(A_eq @ x - b_eq), initial=0.0) <= 1e-8
                and np.max(A_ub @ x - b_ub, initial=0.0) <= 1e-8):
            obj = float(q @ x) if P is None else float(0.5 * x @ P @ x + q @ x)
            return DenseQPSolution(True, "Solved", x, obj)
    return solve_qp(P, q, A_eq, b_eq, A_ub, b_ub)


class PreparedLP:
    """``min q'x`` over fixed constraints for many costs ``q`` (the static region's supports).

    One DAQP workspace (:class:`daqp.Model`) set up once; each :meth:`solve` updates the
    cost and starts from the previous active set (the support LPs of nearby directions
    share most of it: about 35 us per LP against 190 us for a fresh :func:`solve_lp`),
    with :func:`solve_lp`'s feasibility re-check and Clarabel fallback.
    """

    def __init__(self, A_eq: np.ndarray, b_eq: np.ndarray, A_ub: np.ndarray,
                 b_ub: np.ndarray) -> None:
        self.A_eq, self.b_eq, self.A_ub, self.b_ub = A_eq, b_eq, A_ub, b_ub
        m_eq, m_ub = len(A_eq), len(A_ub)
        n = A_eq.shape[1]
        import daqp

        self._model = daqp.Model()
        self._model.settings = {"eps_prox": _DAQP_EPS_PROX, "primal_tol": _DAQP_PRIMAL_TOL}
        flag, _ = self._model.setup(
            np.zeros((n, n)), np.zeros(n),
            np.ascontiguousarray(np.vstack([A_eq, A_ub]), dtype=float),
            np.concatenate([b_eq, b_ub]).astype(float),
            np.concatenate([b_eq, np.full(m_ub, -1e30)]).astype(float),
            np.concatenate([np.full(m_eq, 5, dtype=np.int32), np.zeros(m_ub, dtype=np.int32)]))
        self._ready = flag >= 0

    def solve(self, q: np.ndarray) -> DenseQPSolution:
        """The minimiser of ``q'x`` (see :func:`solve_lp`)."""
        q = np.asarray(q, float)
        if self._ready:
            self._model.update(f=q.copy())
            x, _, exitflag, _ = self._model.solve()
            if exitflag == 1:
                x = np.asarray(x, float)
                r_eq = self.A_eq @ x - self.b_eq
                r_ub = self.A_ub @ x - self.b_ub
                if (len(r_eq) == 0 or abs(r_eq).max() <= 1e-8) and \
                        (len(r_ub) == 0 or r_ub.max() <= 1e-8):
                    return DenseQPSolution(True, "Solved", x, float(q @ x))
        return solve_lp(q, self.A_eq, self.b_eq, self.A_ub, self.b_ub)
