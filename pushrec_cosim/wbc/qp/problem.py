"""The data of the whole-body QP: weights, limits, the problem's matrices, the result.

See :mod:`pushrec_cosim.wbc.qp` for the formulation; :mod:`.formulate` and :mod:`.relax` fill
:class:`QPProblem`, :mod:`.solvers` turns it into a :class:`QPResult`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import overload

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.wbc.contacts import N_RAYS, SupportSurface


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

    w_v: float = D.W_V
    w_omega: float = D.W_OMEGA
    w_t: float = D.W_T
    rotation_weight: float = D.ROTATION_WEIGHT_M2
    reg_vdot: float = D.REG_VDOT
    reg_force: float = 1e-10
    energy_horizon_s: float | None = None

    def energy_horizon(self, dt: float) -> float:
        """``h_E``, s: ``energy_horizon_s``, or the control period ``dt`` if None."""
        return dt if self.energy_horizon_s is None else self.energy_horizon_s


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
        braking_accel: deceleration (rad/s^2) of the velocity-acceleration barrier: the
            speed towards a limit after the step stays below ``sqrt(2 braking_accel d)``,
            ``d`` the distance left to the limit, so that the joint can still stop in time;
            ``None``: ``accel_cap`` (the largest braking the bounds ask for); 0 (default):
            no barrier (the position horizon only). Off by default; what it changes:
            ``docs/controller.md``.
        velocity_max: joint speed bound, rad/s (``inf``: none). The bound is a velocity
            damper: ``vdot`` is kept in ``[(-v_max - v) / T_v, (v_max - v) / T_v]`` with
            ``T_v = velocity_horizon_s``, so a joint approaches ``v_max`` smoothly and one
            above it is brought back within ``T_v``. It is soft like the position bounds.
        velocity_horizon_s: ``T_v``, s.
        muscle_max_speed: Hill's force-velocity relation of the torque bounds
            (:func:`pushrec_cosim.model.muscle.torque_bounds`, the plant's), rad/s; 0: off.
        muscle_curvature: its Hill curvature ``a / F0``.
    """

    q_min: np.ndarray
    q_max: np.ndarray
    tau_max: np.ndarray
    accel_cap: float = D.JOINT_ACCEL_CAP_RAD_S2
    horizon_steps: int = D.JOINT_LIMIT_HORIZON_STEPS
    soft_accel_threshold: float = D.JOINT_SOFT_ACCEL_THRESHOLD_RAD_S2
    slack_weight: float = D.JOINT_SLACK_WEIGHT
    braking_accel: float | None = D.JOINT_BRAKING_ACCEL_RAD_S2
    velocity_max: float | np.ndarray = np.inf
    velocity_horizon_s: float = D.JOINT_SPEED_HORIZON_S
    muscle_max_speed: float = 0.0
    muscle_curvature: float = D.PLANT_MUSCLE_CURVATURE


@dataclass(frozen=True)
class SwingTask:
    """Tracking task of the swing sole: its frame name and desired acceleration (6,).

    ``joint``: optionally one actuated joint (index into the joints, 0-based) tracked too,
    at the desired acceleration ``joint_a_des`` (rad/s^2), weighed like a rotation (a
    swinging hand's wrist, :mod:`pushrec_cosim.wbc.controller`).
    """

    frame: str
    a_des: np.ndarray
    joint: int | None = None
    joint_a_des: float = 0.0


@dataclass(frozen=True)
class ComTask:
    """A COM acceleration task: ``weight |a_xy - a_des_xy|^2 + weight_z (a_z - a_des_z)^2`` (J).

    ``a_com = sum of the contact forces / m + g`` (the floating-base rows of the dynamics);
    ``a_des_world`` (3,) m/s^2; ``weight``, ``weight_z`` J/(m/s^2)^2 (0: that part off).
    """

    a_des_world: np.ndarray
    weight: float
    weight_z: float = 0.0


@dataclass(frozen=True)
class PostureTask:
    """A joint-space rest-posture task: ``sum_j weight_j (vdot_j - a_des_j)^2`` (J).

    Over the actuated joints (Pinocchio order, size nv - 6): ``a_des`` rad/s^2,
    ``weight`` J/(rad/s^2)^2 per joint (0: the joint is free of it).
    """

    a_des: np.ndarray
    weight: np.ndarray


@dataclass(frozen=True)
class RelaxedLayout:
    """Where the relaxation variables of a relaxed :class:`QPProblem` are.

    Attributes:
        outer_rays: the ray intensities at the unshrunk sole corners (COP margin), N.
        accel_pos, accel_neg: ``e+, e- >= 0`` of the contact-acceleration rows
            ``J_c vdot + e+ - e- = -(Jdot_c v + k_c J_c v)`` (6 per contact: m/s^2, rad/s^2).
        force_slack: shortfall of each contact's normal force below ``f_min``, N.
        penalised: every relaxation variable (indices), for the penalty's cost term.
        clearance_slack: the arm-body clearance rows' slacks (m/s^2), after the
            joint-limit ones, at the normal problem's quadratic weight.
    """

    outer_rays: slice
    accel_pos: slice
    accel_neg: slice
    force_slack: slice
    penalised: np.ndarray
    clearance_slack: slice = field(default_factory=lambda: slice(0, 0))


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
    surfaces: list[SupportSurface]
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
    #: ``(S, r, weight)`` of a :class:`ComTask`: ``weight |S lambda + r|^2`` (J)
    com: tuple[np.ndarray, np.ndarray, float] | None = field(repr=False, default=None)
    #: ``(a_des, weight)`` of a :class:`PostureTask` (actuated joints)
    posture: tuple[np.ndarray, np.ndarray] | None = field(repr=False, default=None)
    #: ``(AC, low, upp)``: ``[A; C]`` and the bounds ``[lb, b, l]``, ``[ub, b, u]`` as built
    #: (``A, C, b, ...`` are views of them); ``None`` for a hand-made problem.
    stacked: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(repr=False,
                                                                      default=None)
    #: soft joint limits: actuated joint indices with a slack variable (after the rays),
    #: the sign of the slack in their row (+1 lower, -1 upper bound)
    soft_joints: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    soft_sign: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    #: number of ray intensities (``None``: all variables after ``vdot``); in a relaxed
    #: problem the rays at the sole corners (``G_outer``) follow the inner ones
    n_rays: int | None = field(repr=False, default=None)
    #: relaxed problem (:func:`~pushrec_cosim.wbc.qp.relax.build_relaxed_qp`): the
    #: wrench matrices of the rays at the unshrunk sole corners, per contact (or ``None``)
    G_outer: list[np.ndarray] | None = field(repr=False, default=None)
    #: relaxed problem: where its relaxation variables are (``None``: a hard problem)
    relaxed: RelaxedLayout | None = field(repr=False, default=None)

    @property
    def n(self) -> int:
        """Number of QP variables."""
        return self.H.shape[0]

    @property
    def lam_slice(self) -> slice:
        """Where the ray intensities lambda (N) are in ``x``."""
        nl = self.JG_a.shape[1] if self.n_rays is None else self.n_rays
        return slice(self.nv, self.nv + nl)

    def tau(self, x: np.ndarray) -> np.ndarray:
        """Actuated joint torques (nv - 6,), N m, of a solution ``x``."""
        return self.M_a @ x[:self.nv] + self.h_a - self.JG_a @ x[self.lam_slice]

    def slack(self, x: np.ndarray) -> np.ndarray:
        """Joint-limit slacks (rad/s^2), one per :attr:`soft_joints`.

        >= 0 in a hard problem; free, both bounds soft, in a relaxed one.
        """
        s0 = self.lam_slice.stop
        return x[s0:s0 + self.soft_joints.size]

    def wrenches(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Contact wrench per limb (force N, torque N m about the sole origin, world) of ``x``."""
        nv = self.nv
        out = {limb: G @ x[nv + N_RAYS * i: nv + N_RAYS * (i + 1)]
               for i, (limb, G) in enumerate(zip(self.contacts, self.G, strict=True))}
        if self.G_outer:
            o = nv + N_RAYS * len(self.contacts)
            for i, (limb, G) in enumerate(zip(self.contacts, self.G_outer, strict=True)):
                out[limb] = out[limb] + G @ x[o + N_RAYS * i: o + N_RAYS * (i + 1)]
        return out

    def objective(self, x: np.ndarray) -> float:
        """The cost ``1/2 x'Hx + g'x + c`` of ``x``, J."""
        return 0.5 * float(x @ self.H @ x) + float(self.g @ x) + self.c


class _CostTerm:
    """A cost term of :class:`QPResult`, read-only, J.

    Its term of the same name in :func:`cost_terms`, all terms computed when one is first read.
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, obj: None, objtype: type | None = None) -> _CostTerm: ...
    @overload
    def __get__(self, obj: QPResult, objtype: type | None = None) -> float: ...

    def __get__(self, obj: QPResult | None, objtype: type | None = None
                ) -> float | _CostTerm:
        return self if obj is None else obj._terms[self.name]


@dataclass(frozen=True)
class QPResult:
    """Solution of one control step.

    Attributes:
        status: ``"solved"``, or ``"relaxed"`` for a relaxed problem (a failed solve
            raises :class:`~pushrec_cosim.errors.ControllerQPFailed`).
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
        joint_limit_slack: actuated joint index -> slack used (rad/s^2, magnitude) by the
            soft joint-limit bounds (only the non-zero ones; empty: every bound held).
        relaxation: what a relaxed problem gave up (only the non-zero ones; empty for a
            hard problem or when nothing was given up): ``"contact_acceleration"`` the
            largest error of an established contact's acceleration condition (m/s^2 or
            rad/s^2), ``"min_normal_force_N"`` the largest shortfall below ``f_min``,
            ``"cop_margin_N"`` the normal force carried beyond the COP margin (N).
            ``status`` is then ``"relaxed"``.
        relaxation_cost: the penalty of the relaxation (J, in ``objective``).
        com_centring: the COM-centring task's term (J, in ``objective``; 0 without it).
        posture: the rest-posture task's term (J, in ``objective``; 0 without it).
        problem, x: the problem and its solution; ``wrenches`` and the cost terms (from
            ``e_kcom`` to ``posture``) are computed from them when first read.
    """

    status: str
    solver: str
    vdot: np.ndarray
    tau: np.ndarray
    lam: np.ndarray
    solve_time_s: float
    build_time_s: float = 0.0
    iterations: int = 0
    joint_limit_slack: dict[int, float] = field(default_factory=dict)
    relaxation: dict[str, float] = field(default_factory=dict)
    #: the problem and its solution ``x``: the cost terms and wrenches are computed from
    #: them on first access (a closed loop reads neither)
    problem: QPProblem | None = field(default=None, repr=False, compare=False)
    x: np.ndarray | None = field(default=None, repr=False, compare=False)

    @cached_property
    def wrenches(self) -> dict[str, np.ndarray]:
        """Contact wrench per limb (see the class docstring)."""
        assert self.problem is not None and self.x is not None
        return self.problem.wrenches(self.x)

    @cached_property
    def _terms(self) -> dict[str, float]:
        assert self.problem is not None and self.x is not None
        return cost_terms(self.problem, self.x)

    # the cost terms, each read from _terms (the class docstring says what each is)
    e_kcom = _CostTerm()
    e_kint = _CostTerm()
    tracking = _CostTerm()
    regularisation = _CostTerm()
    objective = _CostTerm()
    relaxation_cost = _CostTerm()
    com_centring = _CostTerm()
    posture = _CostTerm()


def cost_terms(problem: QPProblem, x: np.ndarray) -> dict[str, float]:
    """Cost terms (J) at ``x`` and their weighted sum (``objective``, the QP's own cost).

    E_KCOM and E_KINT at ``T+``, tracking, COM centring, rest posture, regularisation,
    slack and relaxation penalties.
    """
    nv, dt, w = problem.nv, problem.dt, problem.weights
    vdot = x[:nv]
    he = w.energy_horizon(dt)
    t_next = problem.v + he * vdot
    e_kcom = 0.5 * float(t_next @ problem.M_v @ t_next)
    e_kint = 0.5 * float(t_next @ problem.M_w @ t_next)
    tracking = 0.0
    if problem.track is not None:
        Js, r, Wd = problem.track
        e = Js @ vdot + r
        tracking = float(e @ (Wd * e))
    lam = x[problem.lam_slice]
    com = 0.0
    if problem.com is not None:
        S, r_com, w_com = problem.com
        e_com = S @ lam + r_com
        com = w_com * float(e_com @ e_com)
    posture = 0.0
    if problem.posture is not None:
        a_des, w_p = problem.posture
        e_p = vdot[6:] - a_des
        posture = float(w_p @ (e_p * e_p))
    reg = 0.5 * dt * dt * w.reg_vdot * float(vdot @ vdot) + 0.5 * w.reg_force * float(
        lam @ lam)
    s = problem.slack(x)
    s0 = problem.lam_slice.stop
    hd = problem.H.diagonal()
    slack = (0.5 * float(hd[s0:s0 + s.size] @ (s * s)) if s.size else 0.0)
    # the arm-body clearance's slacks, after the joint-limit ones
    ks = (slice(s0 + s.size, None) if problem.relaxed is None
          else problem.relaxed.clearance_slack)
    sk = x[ks]
    if sk.size:
        slack += 0.5 * float(hd[ks] @ (sk * sk))
    relax = 0.0
    if problem.relaxed is not None:
        # the penalties of the relaxation variables (diagonal; the outer rays' quadratic
        # part is regularisation, counted above)
        k = problem.relaxed.penalised
        xr = x[k]
        o = problem.relaxed.outer_rays
        hd = problem.H.diagonal()[k]   # a copy (fancy indexing)
        hd[(k >= o.start) & (k < o.stop)] = 0.0
        relax = float(problem.g[k] @ xr) + 0.5 * float(hd @ (xr * xr))
    return {"e_kcom": e_kcom, "e_kint": e_kint, "tracking": tracking, "com_centring": com,
            "posture": posture, "regularisation": reg, "relaxation_cost": relax,
            "objective": (w.w_v * e_kcom + w.w_omega * e_kint + tracking + com + posture
                          + reg + slack + relax)}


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
