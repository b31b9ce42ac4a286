"""QP solver back-ends (DAQP, proxsuite, Clarabel) behind one :class:`QPSolver`.

Each back-end is an optional import; the problem is built by :mod:`.formulate` (or
:mod:`.relax`) and the result is a :class:`~pushrec_cosim.wbc.qp.problem.QPResult`.
"""

from __future__ import annotations

import importlib.util
import math
import time

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.errors import ControllerQPFailed
from pushrec_cosim.wbc.qp.problem import QPProblem, QPResult

#: The QP solvers :class:`QPSolver` knows (each an optional import).
SOLVERS = ("daqp", "proxsuite", "clarabel")


def installed_solvers() -> tuple[str, ...]:
    """The names in :data:`SOLVERS` whose Python module is importable here."""
    return tuple(name for name in SOLVERS if importlib.util.find_spec(name) is not None)


#: The default solver: DAQP (dual active set, the fastest on this problem).
DEFAULT_SOLVER = D.QP_SOLVER


_BIG = 1e20


class QPSolver:
    """Solves :class:`QPProblem` s with one solver, reusing its workspace across steps.

    Args:
        solver: ``"daqp"`` (dense dual active set; the equalities are kept active from the
            start, and the active set of the previous step seeds the next one while the
            dimensions are unchanged), ``"proxsuite"`` (dense proximal augmented
            Lagrangian, box constraints, workspace reused while the dimensions are
            unchanged) or ``"clarabel"`` (interior point).
        eps_abs: absolute tolerance of the solver (residuals in N, m/s^2...); for DAQP its
            primal feasibility tolerance (its equalities hold to round-off).
        warm_start: proxsuite: start from the previous step's solution (else from the
            equality-constrained guess, which measured faster on the standing VH); DAQP:
            seed the active set with the previous step's (on by default: fewer
            iterations; a seed DAQP rejects is dropped and the QP solved cold).
    """

    def __init__(self, solver: str = DEFAULT_SOLVER, eps_abs: float = D.QP_SOLVER_EPS_ABS,
                 warm_start: bool | None = None) -> None:
        if solver not in SOLVERS:
            raise ValueError(f"unknown QP solver {solver!r}; use one of {SOLVERS}")
        if importlib.util.find_spec(solver) is None:
            raise ValueError(f"QP solver {solver!r} is not installed (pip install {solver}); "
                             f"installed: {installed_solvers()}")
        self.solver = solver
        self.eps_abs = eps_abs
        self.warm_start = (solver == "daqp") if warm_start is None else bool(warm_start)
        self._qp = None
        self._dims: tuple[int, int, int] | None = None
        self._active: np.ndarray | None = None    # DAQP: sense flags of the last solution
        self._active_key: tuple | None = None
        self._buffers: tuple[np.ndarray, ...] | None = None  # DAQP's inputs, reused

    def reset(self) -> None:
        """Forget the workspace and the warm start."""
        self._qp = None
        self._buffers = None
        self._dims = None
        self._active = None
        self._active_key = None

    def solve(self, problem: QPProblem, build_time_s: float = 0.0) -> QPResult:
        """Solve; raise :class:`ControllerQPFailed` if the solver does not succeed."""
        t0 = time.perf_counter()
        if self.solver == "daqp":
            x, iters = self._solve_daqp(problem)
        elif self.solver == "proxsuite":
            x, iters = self._solve_proxsuite(problem)
        else:
            x, iters = self._solve_clarabel(problem)
        t_solve = time.perf_counter() - t0
        if not math.isfinite(x.sum()) and not np.isfinite(x).all():   # a finite sum: all are
            raise ControllerQPFailed(f"{self.solver} returned a non-finite solution",
                                     time_s=problem.time_s, reason="non_finite")
        nv = problem.nv
        s = problem.slack(x)
        used = {int(problem.soft_joints[k]): abs(float(s[k]))
                for k in np.flatnonzero(np.abs(s) > 1e-6)}
        relaxed = problem.relaxed is not None
        return QPResult(status="relaxed" if relaxed else "solved", solver=self.solver,
                        vdot=x[:nv].copy(), tau=problem.tau(x),
                        lam=x[problem.lam_slice].copy(), solve_time_s=t_solve,
                        build_time_s=build_time_s, iterations=iters, joint_limit_slack=used,
                        relaxation=_relaxation_used(problem, x) if relaxed else {},
                        problem=problem, x=x)

    # -- daqp ------------------------------------------------------------------------
    _DAQP_EXIT = {-1: "primal_infeasible", -2: "cycling", -3: "unbounded",
                  -4: "iteration_limit", -5: "nonconvex", -6: "overdetermined_initial_set",
                  -7: "time_limit"}

    def _solve_daqp(self, p: QPProblem) -> tuple[np.ndarray, int]:
        import daqp

        s = 1.0 / (p.dt * p.dt)
        n, ne = p.n, p.A.shape[0]
        if p.stacked is not None:
            AC, low, upp = p.stacked
        else:
            AC = np.vstack([p.A, p.C])
            low = np.concatenate([p.lb, p.b, p.l])
            upp = np.concatenate([p.ub, p.b, p.u])
        key = (n, ne, AC.shape[0], tuple(p.contacts), p.relaxed is not None)
        # the arrays DAQP takes, filled in place (allocated again only when the problem's
        # dimensions change): the cost scaled by 1/dt^2, finite bounds (+-1e30 is DAQP's
        # "unbounded"), the constraint types
        buf = self._buffers
        if buf is None or buf[0].shape != p.H.shape or buf[2].shape != low.shape:
            buf = (np.empty_like(p.H), np.empty_like(p.g), np.empty_like(low),
                   np.empty_like(upp), np.empty(low.size, dtype=np.int32),
                   np.empty(low.size, dtype=np.int32))
            self._buffers = buf
        H, f, low_c, upp_c, sense, seeded = buf
        np.multiply(p.H, s, out=H)
        np.multiply(p.g, s, out=f)
        np.maximum(low, -1e30, out=low_c)
        np.minimum(upp, 1e30, out=upp_c)
        low, upp = low_c, upp_c
        # filled at every call: DAQP writes its working set into the array it is given
        sense.fill(0)
        sense[n:n + ne] = 5                     # equality: active + immutable
        seed = self._active if self.warm_start and self._active_key == key else None
        warm = seed is not None
        if seed is not None:
            np.bitwise_or(sense, seed, out=seeded)
            x, _, flag, info = daqp.solve(H, f, AC, upp, low, seeded, primal_tol=self.eps_abs)
            if flag < 1:                          # a rejected seed: solve cold
                warm = False
        if not warm:
            x, _, flag, info = daqp.solve(H, f, AC, upp, low, sense, primal_tol=self.eps_abs)
        if flag < 1:
            self._active = None
            reason = self._DAQP_EXIT.get(int(flag), f"exitflag_{int(flag)}")
            raise ControllerQPFailed(
                f"daqp did not solve the whole-body QP: {reason} (exit flag {int(flag)}) "
                f"after {info['iterations']} iterations; check the contact set, torque and "
                "joint limits", time_s=p.time_s, reason=reason)
        if self.warm_start:
            lam = info["lam"]
            active = (lam != 0.0).astype(np.int32)          # 1: active
            active[lam < 0.0] |= 2                          # 2: at the lower bound
            active[n:n + ne] = 0                            # equalities: set above
            self._active, self._active_key = active, key
        return np.asarray(x), int(info["iterations"])

    # -- proxsuite -------------------------------------------------------------------
    def _solve_proxsuite(self, p: QPProblem) -> tuple[np.ndarray, int]:
        import proxsuite

        s = 1.0 / (p.dt * p.dt)
        dims = (p.n, p.A.shape[0], p.C.shape[0])
        lb = np.maximum(p.lb, -_BIG)
        ub = np.minimum(p.ub, _BIG)
        if self._qp is None or self._dims != dims:
            qp = proxsuite.proxqp.dense.QP(dims[0], dims[1], dims[2], True)
            qp.settings.eps_abs = self.eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = 1000
            qp.settings.verbose = False
            # initial ALM penalty on the inequalities: 1 instead of 0.1 took 16 instead of
            # 26 iterations (median) on the standing VH, same residuals
            qp.settings.default_mu_in = 1.0
            guess = proxsuite.proxqp.InitialGuess
            qp.settings.initial_guess = (guess.WARM_START_WITH_PREVIOUS_RESULT if self.warm_start
                                         else guess.EQUALITY_CONSTRAINED_INITIAL_GUESS)
            qp.init(p.H * s, p.g * s, p.A, p.b, p.C, p.l, p.u, lb, ub)
            self._qp, self._dims = qp, dims
        else:
            qp = self._qp
            qp.update(p.H * s, p.g * s, p.A, p.b, p.C, p.l, p.u, lb, ub,
                      update_preconditioner=False)
        qp.solve()
        info = qp.results.info
        if info.status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
            self._qp = None   # do not warm start from a failed solve
            raise ControllerQPFailed(
                f"proxsuite did not solve the whole-body QP: {info.status.name} after "
                f"{info.iter} iterations (primal residual {info.pri_res:.3g}, dual "
                f"{info.dua_res:.3g}); check the contact set, torque and joint limits",
                time_s=p.time_s, reason=str(info.status.name).lower())
        return np.array(qp.results.x), int(info.iter)

    # -- clarabel --------------------------------------------------------------------
    def _solve_clarabel(self, p: QPProblem) -> tuple[np.ndarray, int]:
        import clarabel
        import scipy.sparse as sp  # here: ~0.25 s to import, for this back-end only

        s = 1.0 / (p.dt * p.dt)
        n = p.n
        eye = sp.identity(n, format="csr")
        fin_u = np.isfinite(p.ub)
        fin_l = np.isfinite(p.lb)
        Aineq = sp.vstack([sp.csr_matrix(p.C), -sp.csr_matrix(p.C), eye[fin_u], -eye[fin_l]])
        bineq = np.concatenate([p.u, -p.l, p.ub[fin_u], -p.lb[fin_l]])
        Acl = sp.vstack([sp.csr_matrix(p.A), Aineq]).tocsc()
        bcl = np.concatenate([p.b, bineq])
        P = sp.triu(sp.csc_matrix(p.H * s)).tocsc()
        cones = [clarabel.ZeroConeT(p.A.shape[0]), clarabel.NonnegativeConeT(bineq.size)]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_feas = self.eps_abs
        settings.tol_gap_rel = 1e-10
        sol = clarabel.DefaultSolver(P, p.g * s, Acl, bcl, cones, settings).solve()
        if sol.status != clarabel.SolverStatus.Solved:
            raise ControllerQPFailed(
                f"clarabel did not solve the whole-body QP: {sol.status}; check the contact "
                "set, torque and joint limits", time_s=p.time_s, reason=str(sol.status).lower())
        return np.array(sol.x), int(sol.iterations)


def _relaxation_used(p: QPProblem, x: np.ndarray, tol: float = 1e-6) -> dict[str, float]:
    """The non-zero parts of a relaxed problem's relaxation at ``x``.

    See :attr:`QPResult.relaxation`.
    """
    r = p.relaxed
    if r is None:  # a hard problem has no relaxation
        return {}
    out = {}
    e = x[r.accel_pos] - x[r.accel_neg]
    if e.size and np.max(np.abs(e)) > tol:
        out["contact_acceleration"] = float(np.max(np.abs(e)))
    sf = x[r.force_slack]
    if sf.size and np.max(sf) > tol:
        out["min_normal_force_N"] = float(np.max(sf))
    lo = x[r.outer_rays]
    if lo.size:
        fn = sum(float(np.sum(lo[16 * i:16 * (i + 1)])) / np.sqrt(1.0 + s.mu * s.mu)
                 for i, s in enumerate(p.surfaces))
        if fn > tol:
            out["cop_margin_N"] = fn
    return out
