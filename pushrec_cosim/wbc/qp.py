"""The whole-body QP of one control step: build (matrices) separately from solve.

Variables ``x = (vdot, lambda, s)``: ``vdot`` (nv,) the generalised acceleration (the
paper's T-dot, Pinocchio ordering), ``lambda`` (16 per established contact) the friction
pyramid ray intensities of :mod:`pushrec_cosim.wbc.contacts` and ``s`` (one per soft
joint-limit bound, often none) the joint-limit slacks. The joint torques are eliminated
with the actuated rows of the dynamics (1) (``F = F_contact``):

    tau = M_a vdot + h_a - (J^T G)_a lambda,

so the problem is

    min  w_v E_KCOM(T+) + w_w E_KINT(T+) + s w_t |J_s vdot + Jdot_s v - a_des|^2_W
         + eps_a/2 |vdot|^2 + eps_f/2 |lambda|^2 + rho/2 |s|^2,   T+ = v + h_E vdot
    s.t. M_u vdot + h_u = (J^T G)_u lambda              (6 floating-base rows of (1))
         J_c vdot + Jdot_c v = -k_c J_c v               (established contacts, 6 each)
         tau_min <= tau(vdot, lambda) <= tau_max        (torque bounds)
         n_i . f_i(lambda) >= f_min                     (established contacts)
         vdot_min <= vdot_joints (+- s) <= vdot_max     (joint limits, see below)
         lambda >= 0, s >= 0                            (cones, COP in the soles)

``W = diag(1, 1, 1, r, r, r)`` weighs rotation errors (``r = rotation_weight``). The
regularisation ``eps_a`` (1/s^2 scaled, see ``QPWeights``) makes the Hessian positive
definite when ``w_v`` or ``w_w`` is zero and ``eps_f`` picks the smallest corner forces
among those giving the same wrench; both are small enough not to change the motion
(checked in the tests).

Measures beyond the paper's formulation (each off with its default argument here; the
controller's defaults in :class:`~pushrec_cosim.wbc.controller.ControllerParams` turn
them on, see there for the reasons):

* energy horizon ``h_E`` (``QPWeights.energy_horizon_s``; default ``dt``): the energies
  are evaluated at ``v + h_E vdot``;
* contact velocity gain ``k_c`` (``contact_velocity_gain``; default 0, the paper's zero
  acceleration ``J_c vdot + Jdot_c v = 0``);
* minimum normal force ``f_min`` (``min_normal_force_N``; default 0, unilateral only),
  one inequality row per contact after the torque rows;
* COP margin: the corners of :class:`ContactSurface` moved inwards (``cop_margin_m``);
* soft joint limits (below).

Joint limits: ``q + h v + h^2/2 vdot`` stays in ``[q_min, q_max]`` (``h`` = dt times
``JointLimits.horizon_steps``); the resulting bounds are capped at ``accel_cap`` towards
the inside of the range so that a joint already beyond its limit is not asked for an
infeasible deceleration. A bound is *soft* when it is tight (a lower bound above
``-soft_accel_threshold`` or an upper bound below ``+soft_accel_threshold``: the joint is
close to, moving towards, or beyond its limit): it becomes an inequality row
``vdot_j + sigma_j s_j`` in the bounds with a slack ``s_j >= 0`` (``sigma_j = +1`` at a
lower, ``-1`` at an upper bound) penalised by ``slack_weight / 2 s_j^2``, so that joint
limits can never make the QP infeasible; far bounds stay simple (hard) bounds. The
slacks used are reported in :attr:`QPResult.joint_limit_slack`.

The cost is divided by ``dt^2`` inside the solver (same minimiser, better conditioned); the
reported cost terms are in joules.
"""

from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from pushrec_cosim.errors import ControllerQPFailed
from pushrec_cosim.wbc.contacts import N_RAYS, ContactSurface, contact_wrench_matrix
from pushrec_cosim.wbc.dynamics import DynamicsTerms

#: The QP solvers :class:`QPSolver` knows (each an optional import).
SOLVERS = ("daqp", "proxsuite", "clarabel")


def installed_solvers() -> tuple[str, ...]:
    """The names in :data:`SOLVERS` whose Python module is importable here."""
    return tuple(name for name in SOLVERS if importlib.util.find_spec(name) is not None)


#: The default solver: DAQP (dual active set, fastest on this problem: about 4x proxsuite
#: on the 45-dof VH), proxsuite where DAQP is not installed.
DEFAULT_SOLVER = "daqp" if importlib.util.find_spec("daqp") is not None else "proxsuite"


@dataclass(frozen=True)
class QPWeights:
    """Weights of the cost (5) and the regularisation.

    Attributes:
        w_v: weight of E_KCOM (dimensionless).
        w_omega: weight of E_KINT (dimensionless).
        w_t: weight of the swing tracking term, J / (m/s^2)^2.
        rotation_weight: relative weight of rotation errors in the tracking term, m^2.
        reg_vdot: regularisation of ``vdot``, as a fraction of ``dt^2``: adds
            ``reg_vdot dt^2 / 2 |vdot|^2`` (J).
        reg_force: regularisation of the ray intensities, J / N^2.
        energy_horizon_s: the energies are evaluated at ``T+ = v + h_E vdot`` with
            ``h_E = energy_horizon_s`` (s; ``None``: the control period, the next step).
    """

    w_v: float = 1.0
    w_omega: float = 1.0
    w_t: float = 1.0
    rotation_weight: float = 1.0
    reg_vdot: float = 1e-6
    reg_force: float = 1e-10
    energy_horizon_s: float | None = None


@dataclass(frozen=True)
class JointLimits:
    """Actuated joint limits (Pinocchio joint order, size nv - 6).

    Attributes:
        q_min, q_max: joint position bounds, rad.
        tau_max: torque bounds (symmetric), N m.
        accel_cap: cap of the joint-limit acceleration bounds towards the range, rad/s^2.
        horizon_steps: the bound keeps ``q + h v + h^2/2 vdot`` in the range with
            ``h = horizon_steps dt`` (1: the next step only; more: earlier, gentler braking).
        soft_accel_threshold: a joint whose bound towards its limit is tighter than this
            (rad/s^2: a lower bound above ``-threshold`` or an upper bound below
            ``+threshold``) gets a soft bound (a slack variable), see the module docstring.
        slack_weight: penalty ``slack_weight / 2 s^2`` (J per (rad/s^2)^2) of a slack;
            0 makes every joint-limit bound hard.
    """

    q_min: np.ndarray
    q_max: np.ndarray
    tau_max: np.ndarray
    accel_cap: float = 200.0
    horizon_steps: int = 4
    soft_accel_threshold: float = 25.0
    slack_weight: float = 100.0


@dataclass(frozen=True)
class SwingTask:
    """Tracking task of the swing sole: its frame name and desired acceleration (6,)."""

    frame: str
    a_des: np.ndarray


@dataclass
class QPProblem:
    """Matrices of one control step; ``x = (vdot, lambda)``, cost ``1/2 x'Hx + g'x + c``.

    ``H, g, c`` are in J (not divided by dt^2). Box bounds ``lb <= x <= ub`` (``inf`` where
    unbounded), equalities ``A x = b``, inequalities ``l <= C x <= u``.
    """

    time_s: float
    dt: float
    nv: int
    contacts: list[str]              # limb names of the established contacts, in order
    frames: list[str]                # their sole frames
    surfaces: list[ContactSurface]
    H: np.ndarray
    g: np.ndarray
    c: float
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    # pieces to recover tau, wrenches and cost terms
    M_a: np.ndarray = field(repr=False)
    h_a: np.ndarray = field(repr=False)
    JG_a: np.ndarray = field(repr=False)
    G: list[np.ndarray] = field(repr=False)
    v: np.ndarray = field(repr=False)
    M_v: np.ndarray = field(repr=False)
    M_w: np.ndarray = field(repr=False)
    weights: QPWeights = field(repr=False, default_factory=QPWeights)
    track: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(repr=False, default=None)
    #: ``(AC, low, upp)``: ``[A; C]`` and the bounds ``[lb, b, l]``, ``[ub, b, u]`` as built
    #: (``A, C, b, ...`` are views of them); ``None`` for a hand-made problem.
    stacked: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(repr=False,
                                                                      default=None)
    #: soft joint limits: actuated joint indices with a slack variable (after the rays),
    #: the sign of the slack in their row (+1 lower, -1 upper bound)
    soft_joints: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    soft_sign: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    #: number of ray intensities (``None``: all variables after ``vdot``)
    n_rays: int | None = field(repr=False, default=None)

    @property
    def n(self) -> int:
        return self.H.shape[0]

    @property
    def lam_slice(self) -> slice:
        nl = self.JG_a.shape[1] if self.n_rays is None else self.n_rays
        return slice(self.nv, self.nv + nl)

    def tau(self, x: np.ndarray) -> np.ndarray:
        return self.M_a @ x[:self.nv] + self.h_a - self.JG_a @ x[self.lam_slice]

    def slack(self, x: np.ndarray) -> np.ndarray:
        """Joint-limit slacks (rad/s^2, >= 0), one per :attr:`soft_joints`."""
        return x[self.lam_slice.stop:]

    def wrenches(self, x: np.ndarray) -> dict[str, np.ndarray]:
        nv = self.nv
        return {limb: G @ x[nv + N_RAYS * i: nv + N_RAYS * (i + 1)]
                for i, (limb, G) in enumerate(zip(self.contacts, self.G, strict=True))}

    def objective(self, x: np.ndarray) -> float:
        return 0.5 * float(x @ self.H @ x) + float(self.g @ x) + self.c


@dataclass(frozen=True)
class QPResult:
    """Solution of one control step.

    Attributes:
        status: ``"solved"`` (a failed solve raises :class:`ControllerQPFailed`).
        solver: solver name.
        vdot: (nv,) generalised acceleration (Pinocchio ordering).
        tau: (nv - 6,) joint torques, N m.
        wrenches: limb -> (6,) contact wrench (force N, torque about the sole origin N m,
            world axes).
        lam: ray intensities, N.
        e_kcom, e_kint: kinetic energies at ``T+ = v + h_E vdot``, J (``h_E``: the
            energy horizon, by default the control period).
        tracking: ``s w_t |a_c - a_des|^2_W`` (J), regularisation: the regularisation (J),
        objective: total cost, J.
        solve_time_s, build_time_s: wall times, s.
        iterations: solver iterations.
        joint_limit_slack: actuated joint index -> slack used (rad/s^2) by the soft
            joint-limit bounds (only the non-zero ones; empty: every bound held).
    """

    status: str
    solver: str
    vdot: np.ndarray
    tau: np.ndarray
    wrenches: dict[str, np.ndarray]
    lam: np.ndarray
    e_kcom: float
    e_kint: float
    tracking: float
    regularisation: float
    objective: float
    solve_time_s: float
    build_time_s: float = 0.0
    iterations: int = 0
    joint_limit_slack: dict[int, float] = field(default_factory=dict)


def build_qp(terms: DynamicsTerms, v: np.ndarray, q_joints: np.ndarray, *, time_s: float,
             dt: float, contacts: dict[str, tuple[str, ContactSurface]],
             limits: JointLimits, weights: QPWeights, swing: SwingTask | None = None,
             contact_velocity_gain: float = 0.0, min_normal_force_N: float = 0.0
             ) -> QPProblem:
    """Build the QP of one control step.

    Args:
        terms: dynamics at the current state.
        v: (nv,) current velocity; q_joints: (nv - 6,) current joint positions, rad.
        time_s: current time (for error messages), s; dt: control period, s.
        contacts: established contacts, limb -> (sole frame, surface), in a stable order.
        limits: joint limits and torque bounds.
        weights: cost weights.
        swing: the tracking task when ``s = 1`` (else ``None``).
        contact_velocity_gain: ``k_c`` (1/s) of the established contacts' condition
            ``J_c vdot + Jdot_c v = -k_c J_c v`` (0: the paper's zero acceleration).
        min_normal_force_N: each established contact presses with at least this normal
            force (N) (one inequality row per contact, after the torque rows).
    """
    nv = terms.M.shape[0]
    na = nv - 6
    limbs = list(contacts)
    nc = len(limbs)
    nl = N_RAYS * nc
    if limits.tau_max.size != na:
        raise ValueError(f"JointLimits.tau_max has {limits.tau_max.size} entries, the model "
                         f"has {na} actuated joints")
    # joint-limit acceleration bounds (see the module docstring), and which are soft
    hz = dt * limits.horizon_steps
    inv_dt2 = 2.0 / (hz * hz)
    qj_next = q_joints + hz * v[6:]
    a_lo = np.minimum((limits.q_min - qj_next) * inv_dt2, limits.accel_cap)
    a_hi = np.maximum((limits.q_max - qj_next) * inv_dt2, -limits.accel_cap)
    if limits.slack_weight > 0.0:
        soft_lo = a_lo > -limits.soft_accel_threshold
        soft_hi = (a_hi < limits.soft_accel_threshold) & ~soft_lo
        soft = np.flatnonzero(soft_lo | soft_hi)
    else:
        soft_lo = soft_hi = np.zeros(na, dtype=bool)
        soft = np.zeros(0, dtype=int)
    ns = soft.size
    n = nv + nl + ns
    ne = 6 + 6 * nc
    M, h = terms.M, terms.h
    # One block for the equality and inequality rows (A on top of C: torque rows, the
    # minimum normal force rows, the soft joint-limit rows), one vector each for the
    # lower and upper bounds
    # [lb, b, l] / [ub, b, u]: the solvers that stack them take these as they are; A, C,
    # b, l, u, lb, ub are views.
    nf = nc if min_normal_force_N > 0.0 else 0
    ni = na + nf + ns
    AC = np.zeros((ne + ni, n))
    low = np.empty(n + ne + ni)
    upp = np.empty(n + ne + ni)
    A, C = AC[:ne], AC[ne:]
    lb, b, l = low[:n], low[n:n + ne], low[n + ne:]
    ub, b_up, u = upp[:n], upp[n:n + ne], upp[n + ne:]
    Ct = C[:na]
    Gs = []
    A[:6, :nv] = M[:6]
    np.negative(h[:6], out=b[:6])
    kc = contact_velocity_gain
    for i, limb in enumerate(limbs):
        frame, surface = contacts[limb]
        fs = terms.frames[frame]
        G = contact_wrench_matrix(fs.rotation_world, surface)
        Gs.append(G)
        cols = slice(nv + N_RAYS * i, nv + N_RAYS * (i + 1))
        JG = fs.jacobian.T @ G
        np.negative(JG[:6], out=A[:6, cols])
        np.negative(JG[6:], out=Ct[:, cols])
        A[6 + 6 * i:12 + 6 * i, :nv] = fs.jacobian
        bi = b[6 + 6 * i:12 + 6 * i]
        np.negative(fs.drift, out=bi)
        if kc != 0.0:
            bi -= kc * fs.twist_world
    b_up[:] = b
    # rows 0-5 of AC[:, nv:] hold -(J^T G)_u, the torque rows -(J^T G)_a
    M_a, h_a = M[6:], h[6:]
    JG_a = -Ct[:, nv:nv + nl]
    Ct[:, :nv] = M_a
    np.subtract(-limits.tau_max, h_a, out=l[:na])
    np.subtract(limits.tau_max, h_a, out=u[:na])
    # cost
    Q = weights.w_v * terms.M_v
    if weights.w_omega != 0.0:
        Q += weights.w_omega * terms.M_w
    H = np.zeros((n, n))
    g = np.zeros(n)
    Hv = H[:nv, :nv]
    he = dt if weights.energy_horizon_s is None else weights.energy_horizon_s
    np.multiply(Q, he * he, out=Hv)
    Hv.flat[::nv + 1] += dt * dt * weights.reg_vdot
    Qv = Q @ v
    np.multiply(Qv, he, out=g[:nv])
    c = 0.5 * float(v @ Qv)
    H.flat[nv * (n + 1):(nv + nl) * (n + 1):n + 1] = weights.reg_force
    track = None
    if swing is not None:
        Js = terms.frames[swing.frame].jacobian
        r = terms.frames[swing.frame].drift - swing.a_des
        Wd = np.array([1.0, 1.0, 1.0] + [weights.rotation_weight] * 3) * weights.w_t
        JW = Js.T * Wd
        Hv += 2.0 * JW @ Js
        g[:nv] += 2.0 * JW @ r
        c += float(r @ (Wd * r))
        track = (Js, r, Wd)
    # bounds
    lb[:6] = -np.inf
    ub[:6] = np.inf
    lb[nv:nv + nl] = 0.0
    ub[nv:nv + nl] = np.inf
    if nf:
        # n . f_i = sum_j lambda_ij / sqrt(1 + mu^2) >= f_min (unit pyramid edges)
        for i, limb in enumerate(limbs):
            mu = contacts[limb][1].mu
            C[na + i, nv + N_RAYS * i:nv + N_RAYS * (i + 1)] = 1.0 / np.sqrt(1.0 + mu * mu)
        l[na:na + nf] = min_normal_force_N
        u[na:na + nf] = np.inf
    lb[6:nv] = a_lo
    ub[6:nv] = a_hi
    if ns:
        # soft joint limits: vdot_j + sigma_j s_j within the bounds, s_j >= 0 (sigma_j = +1
        # at a lower, -1 at an upper bound), penalty slack_weight / 2 s_j^2 (J)
        sig = np.where(soft_lo[soft], 1.0, -1.0)
        rows = np.arange(ns)
        Cs = C[na + nf:]
        Cs[rows, 6 + soft] = 1.0
        Cs[rows, nv + nl + rows] = sig
        l[na + nf:] = a_lo[soft]
        u[na + nf:] = a_hi[soft]
        lb[6 + soft] = -np.inf
        ub[6 + soft] = np.inf
        lb[nv + nl:] = 0.0
        ub[nv + nl:] = np.inf
        H.flat[(nv + nl) * (n + 1)::n + 1] = limits.slack_weight
    problem = QPProblem(time_s=time_s, dt=dt, nv=nv, contacts=limbs,
                        frames=[contacts[k][0] for k in limbs],
                        surfaces=[contacts[k][1] for k in limbs], H=H, g=g, c=c, A=A, b=b,
                        C=C, l=l, u=u, lb=lb, ub=ub, M_a=M_a, h_a=h_a, JG_a=JG_a, G=Gs, v=v,
                        M_v=terms.M_v, M_w=terms.M_w, weights=weights, track=track,
                        stacked=(AC, low, upp), soft_joints=soft,
                        soft_sign=(np.where(soft_lo[soft], 1.0, -1.0) if ns else
                                   np.zeros(0)), n_rays=nl)
    return problem


def cost_terms(problem: QPProblem, x: np.ndarray) -> dict[str, float]:
    """Cost terms (J) at ``x``: E_KCOM and E_KINT at ``T+``, tracking, regularisation."""
    nv, dt, w = problem.nv, problem.dt, problem.weights
    vdot = x[:nv]
    he = dt if w.energy_horizon_s is None else w.energy_horizon_s
    t_next = problem.v + he * vdot
    e_kcom = 0.5 * float(t_next @ problem.M_v @ t_next)
    e_kint = 0.5 * float(t_next @ problem.M_w @ t_next)
    tracking = 0.0
    if problem.track is not None:
        Js, r, Wd = problem.track
        e = Js @ vdot + r
        tracking = float(e @ (Wd * e))
    lam = x[problem.lam_slice]
    reg = 0.5 * dt * dt * w.reg_vdot * float(vdot @ vdot) + 0.5 * w.reg_force * float(
        lam @ lam)
    s = problem.slack(x)
    slack = 0.5 * float(np.diag(problem.H)[problem.lam_slice.stop:] @ (s * s)) if s.size else 0.0
    return {"e_kcom": e_kcom, "e_kint": e_kint, "tracking": tracking, "regularisation": reg,
            "objective": w.w_v * e_kcom + w.w_omega * e_kint + tracking + reg + slack}


def residuals(problem: QPProblem, x: np.ndarray) -> dict[str, float]:
    """Max constraint violations at ``x``: equalities, torque rows, bounds."""
    cx = problem.C @ x
    return {
        "equality": float(np.max(np.abs(problem.A @ x - problem.b), initial=0.0)),
        "inequality": float(max(np.max(cx - problem.u, initial=0.0),
                                np.max(problem.l - cx, initial=0.0), 0.0)),
        "bounds": float(max(np.max(x - problem.ub, initial=0.0),
                            np.max(problem.lb - x, initial=0.0), 0.0)),
    }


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

    def __init__(self, solver: str = "proxsuite", eps_abs: float = 1e-7,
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

    def reset(self) -> None:
        """Forget the workspace and the warm start."""
        self._qp = None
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
        if not np.all(np.isfinite(x)):
            raise ControllerQPFailed(f"{self.solver} returned a non-finite solution",
                                     time_s=problem.time_s, reason="non_finite")
        terms = cost_terms(problem, x)
        nv = problem.nv
        s = problem.slack(x)
        used = {int(j): float(sj) for j, sj in zip(problem.soft_joints, s, strict=True)
                if sj > 1e-6}
        return QPResult(status="solved", solver=self.solver, vdot=x[:nv].copy(),
                        tau=problem.tau(x), wrenches=problem.wrenches(x),
                        lam=x[problem.lam_slice].copy(), solve_time_s=t_solve,
                        build_time_s=build_time_s, iterations=iters, joint_limit_slack=used,
                        **terms)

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
        # DAQP wants finite bounds: +-1e30 is its "unbounded"
        low = np.maximum(low, -1e30)
        upp = np.minimum(upp, 1e30)
        sense = np.zeros(low.size, dtype=np.int32)
        sense[n:n + ne] = 5                     # equality: active + immutable
        key = (n, ne, AC.shape[0], tuple(p.contacts))
        warm = self.warm_start and self._active is not None and self._active_key == key
        H, f = p.H * s, p.g * s
        if warm:
            x, _, flag, info = daqp.solve(H, f, AC, upp, low, sense | self._active,
                                          primal_tol=self.eps_abs)
            if flag < 1:                          # a rejected seed: solve cold
                warm = False
        if not warm:
            x, _, flag, info = daqp.solve(H, f, AC, upp, low, sense,
                                          primal_tol=self.eps_abs)
        if flag < 1:
            self._active = None
            reason = self._DAQP_EXIT.get(int(flag), f"exitflag_{int(flag)}")
            raise ControllerQPFailed(
                f"daqp did not solve the whole-body QP: {reason} (exit flag {int(flag)}) "
                f"after {info['iterations']} iterations; check the contact set, torque and "
                "joint limits", time_s=p.time_s, reason=reason)
        if self.warm_start:
            lam = np.asarray(info["lam"])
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
