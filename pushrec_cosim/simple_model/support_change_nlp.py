"""The support change's nonlinear program (CasADi).

Built once per structure and process (the SQP solver compiled and cached on disk across
processes by :mod:`.nlp_cache`), solved by SQP with an IPOPT fallback built on first
need. The problem itself is
described in :mod:`.support_change`.

Split from :mod:`.support_change` (the candidate search and the public API) so that each
module holds one concept; :mod:`.landing_region` reuses :func:`solve_candidate`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.geometry.polygon import point_polygon_distance
from pushrec_cosim.simple_model import nlp_cache
from pushrec_cosim.simple_model.dynamics import GRAVITY_WORLD, period_maps
from pushrec_cosim.simple_model.stop_bound import cannot_stop

if TYPE_CHECKING:
    from pushrec_cosim.simple_model.support_change import LegBounds

_REG = 1e-6
CHECK_TOL = 1e-5  # on scaled wrenches (units of m g) and m/s


_SOLVERS: dict[tuple, _Solvers] = {}


def build_nlp(rows_stance: tuple[int, ...], rows_new: int, h: int, n_edges: int,
              final: str) -> _Solvers:
    """The solvers of one candidate structure, made once per process (see _Solvers)."""
    key = (rows_stance, rows_new, h, n_edges, final)
    if key not in _SOLVERS:
        _SOLVERS[key] = _Solvers(key)
    return _SOLVERS[key]


def _graph(key: tuple) -> _Graph:
    """CasADi NLP of one candidate; every number is a parameter (see module docstring)."""
    rows_stance, rows_new, h, n_edges, final = key
    ns = len(rows_stance)
    nc = ns + 1
    h_w = h + (1 if final == "static_after" else 0)
    nw = 6 * nc * h_w
    x = ca.SX.sym("x", nw + 2)
    w = ca.reshape(x[:nw], 6 * nc, h_w)
    u = x[nw:]
    ps: dict[str, ca.SX] = {}

    def par(name, *shape):
        ps[name] = ca.SX.sym(name, *shape)
        return ps[name]

    X0, V0, T, m = par("X0", 3), par("V0", 3), par("T", 1), par("m", 1)
    O = [par(f"O{i}", 3) for i in range(ns)]
    A = [par(f"A{i}", r, 6) for i, r in enumerate(rows_stance)] + [par("An", rows_new, 6)]
    b = [par(f"b{i}", r) for i, r in enumerate(rows_stance)] + [par("bn", rows_new)]
    po, pr = par("po", 3), par("pr", 3, 2)
    pa, pb = par("pa", n_edges, 2), par("pb", n_edges)
    gu, hu = par("gu", 2), par("hu", 1)
    ank, hip, reach, nom = par("ank", 3), par("hip", 3), par("reach", 1), par("nom", 2)
    hz = par("hz", 2)   # the height term's weight and target height (0, 0: none)
    # the legs over the post-step (:class:`LegBounds`): each stance leg's ankle point,
    # hip offset from the COM and reach, and the COM's lowest height
    SA = [par(f"SA{i}", 3) for i in range(ns)]
    SH = [par(f"SH{i}", 3) for i in range(ns)]
    SR = [par(f"SR{i}", 1) for i in range(ns)]
    zmin = par("zmin", 1)
    P = po + pr @ u
    origins = O + [P]
    g = ca.DM(GRAVITY_WORLD)
    mg = m * GRAVITY_MPS2
    eqs, ineqs = [], []
    X, V = X0, V0
    for k in range(h_w):
        fsum: ca.SX | int = 0
        mom: ca.SX | int = 0
        for i in range(nc):
            wi = w[6 * i:6 * i + 6, k]
            fsum = fsum + wi[:3]
            mom = mom + ca.cross(origins[i] - X, wi[:3]) + wi[3:]
            ineqs.append(A[i] @ wi - b[i] / mg)
        eqs.append(mom)
        acc = fsum * mg / m + g
        if k < h:
            X, V = X + T * V + 0.5 * T**2 * acc, V + T * acc
            # every leg reaches its ankle from its hip and the COM stays above zmin at the
            # end of every period, not only at t_E (the hip offsets held at their t_E value)
            dk = P + ank - (X + hip - X0)
            ineqs.append(ca.dot(dk, dk) - reach**2)
            for i in range(ns):
                di = SA[i] - (X + SH[i])
                ineqs.append(ca.dot(di, di) - SR[i]**2)
            ineqs.append(zmin - X[2])
            if k == h - 1:
                eqs.append(V)
                if final == "last_period":
                    eqs.append(acc)
        else:
            eqs.append(acc)
    ineqs.append(pa @ u - pb)
    ineqs.append(hu - gu.T @ u)
    dh = P + ank - hip
    ineqs.append(ca.dot(dh, dh) - reach**2)
    ge, gi = ca.vertcat(*eqs), ca.vertcat(*ineqs)
    cost = ca.sumsqr(P[:2] - nom) + hz[0] * (P[2] - hz[1])**2 + _REG * ca.sumsqr(x[:nw])
    names = list(ps)
    pvec = ca.vertcat(*[ca.vec(ps[n]) for n in names])
    nlp = {"x": x, "p": pvec, "f": cost, "g": ca.vertcat(ge, gi)}
    lbg = np.concatenate([np.zeros(ge.shape[0]), np.full(gi.shape[0], -np.inf)])
    ubg = np.zeros(ge.shape[0] + gi.shape[0])
    traj = ca.Function("traj", [x, pvec], [ca.horzcat(*_traj(w, X0, V0, T, m, nc, h, g))])
    return _Graph(nlp, names, lbg, ubg, traj)


@dataclass(frozen=True)
class _Graph:
    """An NLP structure's CasADi graph and what a solve needs of it.

    ``nlp`` (the SX expressions, for building solvers in memory), the parameters' names in
    the order of the parameter vector, the bounds of the constraints (equalities first)
    and the COM trajectory function ``traj(x, p)``.
    """

    nlp: dict | None
    names: list
    lbg: np.ndarray
    ubg: np.ndarray
    traj: ca.Function

    def to_json(self) -> dict:
        """The graph without ``nlp``, for :func:`.nlp_cache.save_meta`."""
        n_eq = int(np.sum(np.isfinite(self.lbg)))
        return {"names": self.names, "n_eq": n_eq, "n_g": len(self.lbg),
                "traj": self.traj.serialize()}

    @classmethod
    def from_json(cls, d: dict) -> _Graph:
        """The graph of :meth:`to_json` (no ``nlp``: solvers then come from the cache)."""
        n_eq, n_g = int(d["n_eq"]), int(d["n_g"])
        lbg = np.concatenate([np.zeros(n_eq), np.full(n_g - n_eq, -np.inf)])
        return cls(None, list(d["names"]), lbg, np.zeros(n_g),
                   ca.Function.deserialize(d["traj"]))


#: IPOPT, the last resort after the SQPs. It mostly meets candidates that have no feasible
#: point (the SQPs fail on those too), so its infeasibility heuristics are on: they enter
#: the restoration phase sooner and declare the problem infeasible in fewer iterations.
_IPOPT_OPTS: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
               "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 200,
               "ipopt.mu_strategy": "adaptive", "ipopt.expect_infeasible_problem": "yes"}


#: SQP (exact Hessian, dense active-set QPs by DAQP): much faster per candidate than
#: IPOPT, which stays as the fallback when the SQP stops early.
_SQP_OPTS: dict[str, Any] = {"print_time": False, "print_header": False, "print_iteration": False,
             "print_status": False, "max_iter": 50, "tol_pr": 1e-9, "tol_du": 1e-9,
             "qpsol": "daqp",
             "qpsol_options": {"error_on_fail": False, "daqp": {"primal_tol": 1e-10}}}
#: SQP restarts from the end point (zero multipliers) before the IPOPT fallback. In Tables
#: IV and V the first SQP run stalls (line search fails at iteration 2 with a QP point off
#: a linear constraint by ~5e-4: DAQP's default primal tolerance, hence ``primal_tol``
#: 1e-10); a restart converges in 1-3 iterations, faster than a warm IPOPT.
_SQP_RESTARTS = 3
#: The SQP again with its QPs' Hessian made positive definite (a multiple of the identity
#: added where DAQP's Cholesky needs it), tried when the SQP and its restarts fail and
#: before IPOPT. Where the cost is flat along a direction (a hand's on a wall without its
#: height term) the exact Hessian is singular, DAQP gives no step and the plain SQP stops
#: at its first iteration; regularised, it converges in about 10. Where it diverges (an
#: infeasible candidate) its evaluation warnings are not printed.
_SQP_CONVEX_OPTS: dict[str, Any] = {**_SQP_OPTS, "convexify_strategy": "regularize",
                                    "convexify_margin": 1e-6, "show_eval_warnings": False}
#: An SQP end point closer than this to feasibility (scaled units) warm-starts IPOPT.
_WARM_VIOL = 0.1
_WARM_OPTS: dict[str, Any] = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-5,
              "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6}


class _Solvers:
    """The solvers of one NLP structure, each built on its first use.

    The SQP (used by every plan) comes from the compiled library of the on-disk cache when
    there is one (:mod:`.nlp_cache`; ``sqp_source`` says ``"compiled"``), else it is built
    in memory (``"memory"``) and its compilation is scheduled for the next process. The
    IPOPT fallbacks, rarely needed, are built in memory when first needed. The CasADi graph
    (~20 ms) is built only for a solver built in memory: the parameters' names, the
    bounds and the trajectory function come from the cache's record of the structure when
    it has one (:func:`.nlp_cache.load_meta`).
    """

    def __init__(self, key: tuple) -> None:
        self.key = key
        self.sqp_source = ""

    @cached_property
    def graph(self) -> _Graph:
        """The structure's CasADi graph, built now."""
        g = _graph(self.key)
        nlp_cache.save_meta(self.digest, g.to_json())
        return g

    @cached_property
    def _meta(self) -> _Graph:
        """What a solve needs: the cache's record of the structure, else :attr:`graph`."""
        d = nlp_cache.load_meta(self.digest)
        if d is not None:
            try:
                return _Graph.from_json(d)
            except (KeyError, TypeError, ValueError, RuntimeError):
                nlp_cache.remove_meta(self.digest)   # unusable: rebuilt and written again
        return self.graph

    @property
    def nlp(self) -> dict:
        """The NLP's SX expressions (builds the graph)."""
        nlp = self.graph.nlp
        assert nlp is not None
        return nlp

    @property
    def names(self) -> list:
        """The parameters' names, in the order of the parameter vector."""
        return self._meta.names

    @property
    def lbg(self) -> np.ndarray:
        """Lower bounds of the constraints (0: the equalities, first; -inf)."""
        return self._meta.lbg

    @property
    def ubg(self) -> np.ndarray:
        """Upper bounds of the constraints (0)."""
        return self._meta.ubg

    @property
    def traj(self) -> ca.Function:
        """``traj(x, p)``: the COM position and velocity at each period's start."""
        return self._meta.traj

    @cached_property
    def digest(self) -> str:
        """Digest of the SQP's structure, code and options (the on-disk cache's key)."""
        return self._digest(_SQP_OPTS)

    def _digest(self, opts: dict) -> str:
        return nlp_cache.digest((self.key, tuple(GRAVITY_WORLD)), (Path(__file__),),
                                "sqpmethod", opts)

    def _cached_sqp(self, name: str, opts: dict) -> tuple[ca.Function, str]:
        """An SQP solver and its source, ``"compiled"`` or ``"memory"``.

        Compiled from the cache, else built in memory and compiled for the next process.
        """
        dig = self._digest(opts)
        solver = nlp_cache.load(name, "sqpmethod", opts, dig, self._n_x, self._n_p,
                                len(self.lbg))
        if solver is not None:
            return solver, "compiled"
        solver = ca.nlpsol(name, "sqpmethod", self.nlp, opts)
        nlp_cache.schedule_compile(solver, dig)
        return solver, "memory"

    @property
    def _n_x(self) -> int:
        return int(self.traj.size1_in(0))

    @property
    def _n_p(self) -> int:
        return int(self.traj.size1_in(1))

    @cached_property
    def sqp(self) -> ca.Function:
        """SQP solver (DAQP QPs): compiled from the cache, else built and scheduled."""
        solver, self.sqp_source = self._cached_sqp("support_change_sqp", _SQP_OPTS)
        return solver

    @cached_property
    def sqp_convex(self) -> ca.Function:
        """The SQP with regularised QP Hessians (``_SQP_CONVEX_OPTS``), built on first need."""
        return self._cached_sqp("support_change_sqp_convex", _SQP_CONVEX_OPTS)[0]

    @cached_property
    def ipopt(self) -> ca.Function:
        """IPOPT from a cold start (the fallback when the SQP fails far from feasible)."""
        return ca.nlpsol("support_change", "ipopt", self.nlp, _IPOPT_OPTS)

    @cached_property
    def ipopt_warm(self) -> ca.Function:
        """IPOPT warm-started from the SQP's end point."""
        return ca.nlpsol("support_change_warm", "ipopt", self.nlp,
                         {**_IPOPT_OPTS, **_WARM_OPTS})


def _traj(w, X0, V0, T, m, nc, h, g):
    X, V = X0, V0
    out = [ca.vertcat(X, V)]
    for k in range(h):
        fsum = sum(w[6 * i:6 * i + 3, k] for i in range(nc))
        acc = fsum * GRAVITY_MPS2 + g
        X, V = X + T * V + 0.5 * T**2 * acc, V + T * acc
        out.append(ca.vertcat(X, V))
    return out


_UNBOUNDED = 1e3  # m: an inf bound as the NLP's finite parameter
def solve_candidate(stance, contact, mass, X, V, T, h, final, patch, pa, pb_s, gu, hu, ank,
                     hip, reach, nom, reg, disk, legs: LegBounds | None = None,
                     reach_reg: np.ndarray | None = None,
                     height: tuple[float, float] = (0.0, 0.0)):
    """Solve the NLP on one candidate patch region (SQP, regularised SQP, then IPOPT).

    ``legs``: the stance legs' reach and the COM's lowest height over the post-step (None:
    only the new leg's reach is bounded, at every period). ``reach_reg``: ``reg`` clipped
    to a polygon around the reach disk (a superset of P, patch coordinates), for the
    proof of :mod:`.stop_bound` that no P of the region can stop the COM, which skips
    the NLP (None: ``reg``). ``height``: ``(w, z)`` adds ``w (P_z - z)^2`` to the cost
    (m^2; a hand's tie-break along a wall, :data:`.support_change.HAND_HEIGHT_WEIGHT`;
    (0, 0): none).

    Returns ``(cost, P, wrenches, trajectory, u)`` (cost: squared distance to the nominal
    P, m^2; P world, m; u in the patch frame), or None when no solver reaches a point that
    passes the re-check of the constraints and of the moment balance.
    """
    if cannot_stop(stance, contact, mass, X, V, T, h, patch,
                   reg if reach_reg is None else reach_reg, disk, legs):
        return None  # no P of the region can stop the COM (:mod:`.stop_bound`)
    allc = list(stance) + [contact]
    cons = [c.constraints_world() for c in allc]
    rows = tuple(len(a) for a, _ in cons)
    solvers = build_nlp(rows[:-1], rows[-1], h, len(pa), final)
    names, lbg, ubg, traj = solvers.names, solvers.lbg, solvers.ubg, solvers.traj
    vals = {"X0": X, "V0": V, "T": T, "m": mass, "po": patch.origin_world,
            "pr": patch.rotation_world[:, :2], "pa": pa, "pb": pb_s, "gu": gu, "hu": hu,
            "ank": ank, "hip": hip, "reach": reach, "nom": nom[:2], "hz": height}
    for i, c in enumerate(stance):
        vals[f"O{i}"] = c.origin_world
        vals[f"A{i}"], vals[f"b{i}"] = cons[i]
        if legs is None or not np.isfinite(legs.reaches_m[i]):
            vals[f"SA{i}"], vals[f"SH{i}"], vals[f"SR{i}"] = X, np.zeros(3), _UNBOUNDED
        else:
            vals[f"SA{i}"] = legs.ankles_world[i]
            vals[f"SH{i}"] = legs.hip_offsets_world[i]
            vals[f"SR{i}"] = legs.reaches_m[i]
    vals["zmin"] = (-_UNBOUNDED if legs is None or not np.isfinite(legs.min_com_height_m)
                    else legs.min_com_height_m)
    vals["An"], vals["bn"] = cons[-1]
    p = np.concatenate([np.asarray(vals[n], float).reshape(-1, order="F") for n in names])
    nc = len(allc)
    h_w = h + (1 if final == "static_after" else 0)
    w0 = np.zeros((6 * nc, h_w))
    w0[2::6, :] = 1.0 / nc
    # initial P: the nominal projected into the candidate region (local coordinates)
    u_nom = (np.append(nom[:2], 0.0) - patch.origin_world) @ patch.rotation_world[:, :2]
    centre, rad = disk
    off = u_nom - centre
    if np.linalg.norm(off) > 0.95 * rad:  # start inside the reach disk
        u_nom = centre + 0.95 * rad * off / np.linalg.norm(off)
    u0 = u_nom if point_polygon_distance(u_nom, reg) == 0.0 else reg.mean(axis=0)
    x0 = np.concatenate([w0.reshape(-1, order="F"), u0])
    n_eq = int(np.sum(np.isinf(lbg) == 0))

    def violation(sol) -> float:
        gv = np.array(sol["g"]).ravel()
        return max(float(np.max(np.abs(gv[:n_eq]))), float(np.max(gv[n_eq:], initial=0.0)))

    # SQP first, then the SQP with regularised Hessians from the same start; IPOPT (warm
    # from the SQP end point when it is nearly feasible, else from the same start) when
    # both stop early or their points fail the re-check.
    sol = solvers.sqp(x0=x0, p=p, lbg=lbg, ubg=ubg)
    ok = solvers.sqp.stats()["success"] and violation(sol) <= CHECK_TOL
    for _ in range(_SQP_RESTARTS):
        if ok or not np.all(np.isfinite(np.array(sol["x"]))):
            break
        sol = solvers.sqp(x0=sol["x"], p=p, lbg=lbg, ubg=ubg)
        ok = solvers.sqp.stats()["success"] and violation(sol) <= CHECK_TOL
    if not ok:
        convex = solvers.sqp_convex(x0=x0, p=p, lbg=lbg, ubg=ubg)
        if solvers.sqp_convex.stats()["success"] and violation(convex) <= CHECK_TOL:
            sol, ok = convex, True
    if not ok:
        if violation(sol) <= _WARM_VIOL and np.all(np.isfinite(np.array(sol["x"]))):
            ipopt = solvers.ipopt_warm
            sol = ipopt(x0=sol["x"], lam_g0=sol["lam_g"], lam_x0=sol["lam_x"], p=p,
                        lbg=lbg, ubg=ubg)
        else:
            ipopt = solvers.ipopt
            sol = ipopt(x0=x0, p=p, lbg=lbg, ubg=ubg)
        if not ipopt.stats()["success"] or violation(sol) > CHECK_TOL:
            return None
    xs = np.array(sol["x"]).ravel()
    u = xs[-2:]
    P = patch.origin_world + patch.rotation_world[:, :2] @ u
    nw = 6 * nc * h_w
    w = xs[:nw].reshape((6 * nc, h_w), order="F")
    wr = (w.T.reshape(h_w, nc, 6)) * mass * GRAVITY_MPS2
    tr = np.array(traj(xs, p)).T
    # independent check of the moment with numpy maps
    for k in range(h):
        mp = period_maps(np.array([c.origin_world for c in stance] + [P]), tr[k, :3])
        if np.max(np.abs(mp.moment @ wr[k].ravel())) > CHECK_TOL * mass * GRAVITY_MPS2:
            return None
    return float(np.sum((P[:2] - nom[:2]) ** 2)), P, wr, tr, u
