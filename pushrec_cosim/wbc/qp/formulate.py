"""Formulate the QP of one control step (matrices only; :mod:`.solvers` solves it).

The formulation, the measures and the soft joint limits are described in
:mod:`pushrec_cosim.wbc.qp`.
"""

from __future__ import annotations

import math

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_WORLD_MPS2
from pushrec_cosim.model.muscle import torque_bounds
from pushrec_cosim.wbc.clearance import ClearanceRows
from pushrec_cosim.wbc.contacts import N_RAYS, SupportSurface, contact_wrench_matrix
from pushrec_cosim.wbc.dynamics import DynamicsTerms
from pushrec_cosim.wbc.qp.problem import (
    ComTask,
    JointLimits,
    PostureTask,
    QPProblem,
    QPWeights,
    SwingTask,
)


def joint_limit_bounds(limits: JointLimits, q_joints: np.ndarray, v_joints: np.ndarray,
                       dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Acceleration bounds of the actuated joints from their position limits.

    Returns ``(a_lo, a_hi, soft_lo, soft_hi)``: the bounds (rad/s^2; ``q + h v + h^2/2
    vdot`` in ``[q_min, q_max]`` with ``h = horizon_steps dt`` and the velocity-acceleration
    barrier ``|v + dt vdot| <= sqrt(2 a_b d)`` towards each limit, ``d`` the distance to it
    after the step at the current speed, ``a_b = braking_accel``; the velocity damper
    ``(+-v_max - v) / T_v`` of :class:`JointLimits`; all capped at
    ``accel_cap`` towards the inside of the range) and which bound of each joint gets the
    slack: the
    tight one (see the module docstring of :mod:`pushrec_cosim.wbc.qp`); where both are
    tight (always with ``soft_accel_threshold = inf``) the tighter of the two, so that
    the bound left hard is the looser one.
    """
    hz = dt * limits.horizon_steps
    inv_dt2 = 2.0 / (hz * hz)
    qj_next = q_joints + hz * v_joints
    a_lo = np.subtract(limits.q_min, qj_next)
    a_lo *= inv_dt2
    a_hi = np.subtract(limits.q_max, qj_next, out=qj_next)
    a_hi *= inv_dt2
    a_b = limits.accel_cap if limits.braking_accel is None else limits.braking_accel
    if a_b > 0.0:
        # velocity-acceleration barrier: the speed after the step lets the joint stop
        # before its limit with deceleration a_b (the position horizon alone lets a fast
        # joint run into its limit: its bound saturates at the cap too late to brake)
        q1 = q_joints + dt * v_joints
        v_up = np.sqrt(2.0 * a_b * np.maximum(limits.q_max - q1, 0.0))
        v_dn = np.sqrt(2.0 * a_b * np.maximum(q1 - limits.q_min, 0.0))
        np.minimum(a_hi, (v_up - v_joints) / dt, out=a_hi)
        np.maximum(a_lo, (-v_dn - v_joints) / dt, out=a_lo)
    vmax = limits.velocity_max
    if (math.isfinite(vmax) if isinstance(vmax, float) else np.isfinite(vmax).any()):
        # velocity damper: |v| stays below velocity_max (a joint above it is brought back
        # within velocity_horizon_s)
        tv = limits.velocity_horizon_s
        t = np.subtract(vmax, v_joints)
        t /= tv
        np.minimum(a_hi, t, out=a_hi)
        np.subtract(-vmax, v_joints, out=t)
        t /= tv
        np.maximum(a_lo, t, out=a_lo)
    np.minimum(a_lo, limits.accel_cap, out=a_lo)
    np.maximum(a_hi, -limits.accel_cap, out=a_hi)
    if limits.slack_weight > 0.0:
        thr = limits.soft_accel_threshold
        tight_lo = a_lo > -thr
        tight_hi = a_hi < thr
        soft_lo = tight_lo & (~tight_hi | (a_lo >= -a_hi))
        soft_hi = tight_hi & ~soft_lo
    else:
        soft_lo = soft_hi = np.zeros(a_lo.size, dtype=bool)
    return a_lo, a_hi, soft_lo, soft_hi


def build_qp(terms: DynamicsTerms, v: np.ndarray, q_joints: np.ndarray, *, time_s: float,
             dt: float, contacts: dict[str, tuple[str, SupportSurface]],
             limits: JointLimits, weights: QPWeights, swing: SwingTask | None = None,
             contact_velocity_gain: float = 0.0, min_normal_force_N: float = 0.0,
             com_task: ComTask | None = None,
             posture_task: PostureTask | None = None,
             clearance: ClearanceRows | None = None) -> QPProblem:
    """Build the QP of one control step.

    Args:
        terms: dynamics at the current state.
        v: (nv,) current velocity.
        q_joints: (nv - 6,) current joint positions, rad.
        time_s: current time (for error messages), s.
        dt: control period, s.
        contacts: established contacts, limb -> (sole frame, surface), in a stable order.
        limits: joint limits and torque bounds.
        weights: cost weights.
        swing: the tracking task when ``s = 1`` (else ``None``).
        contact_velocity_gain: ``k_c`` (1/s) of the established contacts' condition
            ``J_c vdot + Jdot_c v = -k_c J_c v`` (0: the paper's zero acceleration).
        min_normal_force_N: each established contact presses with at least this normal
            force (N) (one inequality row per contact, after the torque rows).
        com_task: a COM acceleration task on the contact forces (None: none).
        posture_task: a joint-space rest-posture task (None: none).
        clearance: soft rows ``J vdot + s >= a_min`` (the arm-body clearance,
            :mod:`pushrec_cosim.wbc.clearance`), their slacks after the joint-limit ones.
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
    a_lo, a_hi, soft_lo, soft_hi = joint_limit_bounds(limits, q_joints, v[6:], dt)
    soft = np.flatnonzero(soft_lo | soft_hi)
    ns = soft.size
    nk = 0 if clearance is None else clearance.a_min.size
    n = nv + nl + ns + nk
    ne = 6 + 6 * nc
    M, h = terms.M, terms.h
    # One block for the equality and inequality rows (A on top of C: torque rows, the
    # minimum normal force rows, the soft joint-limit rows), one vector each for the
    # lower and upper bounds
    # [lb, b, l] / [ub, b, u]: the solvers that stack them take these as they are; A, C,
    # b, l, u, lb, ub are views.
    nf = nc if min_normal_force_N > 0.0 else 0
    ni = na + nf + ns + nk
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
    if limits.muscle_max_speed > 0.0:   # what the muscles deliver at these rates
        tau_lo, tau_hi = torque_bounds(limits.tau_max, v[6:], limits.muscle_max_speed,
                                       limits.muscle_curvature)
        np.subtract(tau_lo, h_a, out=l[:na])
        np.subtract(tau_hi, h_a, out=u[:na])
    else:
        np.subtract(-limits.tau_max, h_a, out=l[:na])
        np.subtract(limits.tau_max, h_a, out=u[:na])
    # cost
    Q = weights.w_v * terms.M_v
    if weights.w_omega != 0.0:
        Q += weights.w_omega * terms.M_w
    H = np.zeros((n, n))
    g = np.zeros(n)
    Hv = H[:nv, :nv]
    he = weights.energy_horizon(dt)
    np.multiply(Q, he * he, out=Hv)
    Hf = H.reshape(-1)   # a view: H's diagonal as strided slices of it
    Hf[:nv * (n + 1):n + 1] += dt * dt * weights.reg_vdot
    Qv = Q @ v
    np.multiply(Qv, he, out=g[:nv])
    c = 0.5 * float(v @ Qv)
    Hf[nv * (n + 1):(nv + nl) * (n + 1):n + 1] = weights.reg_force
    track = None
    if swing is not None:
        Js = terms.frames[swing.frame].jacobian
        r = terms.frames[swing.frame].drift - swing.a_des
        Wd = np.array([1.0, 1.0, 1.0] + [weights.rotation_weight] * 3) * weights.w_t
        if swing.joint is not None:   # one joint row: vdot_j - a_des_j
            row = np.zeros((1, nv))
            row[0, 6 + swing.joint] = 1.0
            Js = np.vstack([Js, row])
            r = np.append(r, -swing.joint_a_des)
            Wd = np.append(Wd, weights.rotation_weight * weights.w_t)
        JW = Js.T * Wd
        Hv += 2.0 * JW @ Js
        g[:nv] += 2.0 * JW @ r
        c += float(r @ (Wd * r))
        track = (Js, r, Wd)
    com = None
    if com_task is not None and nc and (com_task.weight > 0.0 or com_task.weight_z > 0.0):
        # a_com = S lambda / m + g: S holds the rays' world force components (x, y; z with
        # a vertical part, its rows scaled by sqrt(weight_z / weight) so that one weight
        # multiplies the whole residual)
        S = np.hstack([Gi[:3] for Gi in Gs]) / terms.mass_kg
        r = np.asarray(GRAVITY_WORLD_MPS2, float) - np.asarray(com_task.a_des_world, float)
        w = com_task.weight
        if com_task.weight_z <= 0.0:
            S, r = S[:2], r[:2]
        elif w <= 0.0:
            S, r, w = S[2:], r[2:], com_task.weight_z
        else:
            k = math.sqrt(com_task.weight_z / w)
            S[2] *= k
            r[2] *= k
        H[nv:nv + nl, nv:nv + nl] += 2.0 * w * (S.T @ S)
        g[nv:nv + nl] += 2.0 * w * (S.T @ r)
        c += w * float(r @ r)
        com = (S, r, w)
    posture = None
    if posture_task is not None:
        a_p = np.asarray(posture_task.a_des, float)
        w_p = np.asarray(posture_task.weight, float)
        Hf[6 * (n + 1):nv * (n + 1):n + 1] += 2.0 * w_p
        g[6:nv] -= 2.0 * w_p * a_p
        c += float(w_p @ (a_p * a_p))
        posture = (a_p, w_p)
    # bounds
    lb[:6] = -np.inf
    ub[:6] = np.inf
    lb[nv:nv + nl] = 0.0
    ub[nv:nv + nl] = np.inf
    if nf:
        # n . f_i = sum_j lambda_ij / sqrt(1 + mu^2) >= f_min (unit pyramid edges)
        for i, limb in enumerate(limbs):
            mu = contacts[limb][1].mu
            C[na + i, nv + N_RAYS * i:nv + N_RAYS * (i + 1)] = 1.0 / math.sqrt(1.0 + mu * mu)
        l[na:na + nf] = min_normal_force_N
        u[na:na + nf] = np.inf
    lb[6:nv] = a_lo
    ub[6:nv] = a_hi
    if ns:
        # soft joint limits: vdot_j + sigma_j s_j within the bounds, s_j >= 0 (sigma_j = +1
        # at a lower, -1 at an upper bound), penalty slack_weight / 2 s_j^2 (J)
        sig = np.where(soft_lo[soft], 1.0, -1.0)
        rows = np.arange(ns)
        Cs = C[na + nf:na + nf + ns]
        Cs[rows, 6 + soft] = 1.0
        Cs[rows, nv + nl + rows] = sig
        l[na + nf:na + nf + ns] = a_lo[soft]
        u[na + nf:na + nf + ns] = a_hi[soft]
        lb[6 + soft] = -np.inf
        ub[6 + soft] = np.inf
        lb[nv + nl:nv + nl + ns] = 0.0
        ub[nv + nl:nv + nl + ns] = np.inf
        Hf[(nv + nl) * (n + 1):(nv + nl + ns) * (n + 1):n + 1] = limits.slack_weight
    if nk:
        # arm-body clearance: J vdot + s >= a_min, s >= 0, penalty weight / 2 s^2 (J)
        assert clearance is not None
        o = nv + nl + ns
        rows = np.arange(nk)
        Ck = C[na + nf + ns:]
        Ck[:, :nv] = clearance.J
        Ck[rows, o + rows] = 1.0
        l[na + nf + ns:] = clearance.a_min
        u[na + nf + ns:] = np.inf
        lb[o:] = 0.0
        ub[o:] = np.inf
        Hf[o * (n + 1)::n + 1] = clearance.weight
    problem = QPProblem(time_s=time_s, dt=dt, nv=nv, contacts=limbs,
                        frames=[contacts[k][0] for k in limbs],
                        surfaces=[contacts[k][1] for k in limbs], H=H, g=g, c=c, A=A, b=b,
                        C=C, l=l, u=u, lb=lb, ub=ub, M_a=M_a, h_a=h_a, JG_a=JG_a, G=Gs, v=v,
                        M_v=terms.M_v, M_w=terms.M_w, weights=weights, track=track, com=com,
                        posture=posture,
                        stacked=(AC, low, upp), soft_joints=soft,
                        soft_sign=sig if ns else np.zeros(0), n_rays=nl)
    return problem
