"""The relaxed QP: the same step with the constraints that can become impossible made soft.

When the QP of :func:`~pushrec_cosim.wbc.qp.formulate.build_qp` is infeasible (a sole rolling,
or a limb at its joint limit at high speed, where the joint-limit braking, the contact
condition of a moving sole and the torque bounds cannot all hold), the controller solves
this problem instead. It always has a solution (``lambda = 0``, any torque within its
bounds and the free-floating accelerations satisfy every hard row), and it is the best
*physically consistent* answer. Hard: the 6 floating-base rows of the dynamics (1), the
torque bounds, the friction pyramids at the corners of the real, unshrunk soles (the COP
stays in the sole). Soft, from the first given up to the last (each level costs far more,
per unit, than the levels before it):

1. **joint limits**: every bound soft on both sides, ``a_lo <= vdot_j + s_j <= a_hi``,
   penalty ``joint_limit_weight / 2 s_j^2`` (the plant has its own joint stops);
2. **COP margin**: rays at the unshrunk sole corners (``G_outer``) besides those at the
   corners moved ``cop_margin_m`` inwards, at ``cop_weight`` J per N of ray intensity;
3. **minimum normal force**: ``n . f_i + s_i >= f_min``, ``s_i >= 0``, ``min_force_weight``
   J per N;
4. **contact acceleration**: ``J_c vdot + Jdot_c v + k_c J_c v = e+ - e-``, ``e+- >= 0`` at
   ``accel_weight`` J per m/s^2 (rotation rows: per rad/s^2 times ``rotation_length_m``): a
   contact being lost is let go by as little as possible.

Levels 2-4 are exact (L1) penalties plus a small quadratic term (``quad_weight``) that keeps
the Hessian positive definite: a level is given up only when the levels above cannot be
held otherwise. What was given up is in
:attr:`~pushrec_cosim.wbc.qp.problem.QPResult.relaxation`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.wbc.clearance import ClearanceRows
from pushrec_cosim.wbc.contacts import N_RAYS, SupportSurface, contact_wrench_matrix
from pushrec_cosim.wbc.dynamics import DynamicsTerms
from pushrec_cosim.wbc.qp.formulate import build_qp
from pushrec_cosim.wbc.qp.problem import (
    JointLimits,
    PostureTask,
    QPProblem,
    QPWeights,
    RelaxedLayout,
    SwingTask,
)


@dataclass(frozen=True)
class QPRelaxation:
    """Penalties of the relaxed QP (see the module docstring for the hierarchy).

    Attributes:
        joint_limit_weight: weight of every joint-limit slack of the relaxed problem, J
            per (rad/s^2)^2 (far below the normal problem's ``JointLimits.slack_weight``:
            here the joint limits give first; still above the energies' own weight of a
            joint acceleration, about ``h_E^2`` times its inertia).
        cop_weight: J per N of ray intensity at the unshrunk sole corners.
        min_force_weight: J per N of normal force below ``f_min``.
        accel_weight: J per m/s^2 of contact-acceleration error.
        rotation_length_m: a rotation error of 1 rad/s^2 weighs as this many m/s^2, m.
        quad_weight: quadratic term of every relaxation variable, J per unit^2.
    """

    joint_limit_weight: float = D.RELAX_JOINT_LIMIT_WEIGHT
    cop_weight: float = D.RELAX_COP_WEIGHT
    min_force_weight: float = D.RELAX_MIN_FORCE_WEIGHT
    accel_weight: float = D.RELAX_ACCEL_WEIGHT
    rotation_length_m: float = D.RELAX_ROTATION_LENGTH_M
    quad_weight: float = D.RELAX_QUAD_WEIGHT


def build_relaxed_qp(terms: DynamicsTerms, v: np.ndarray, q_joints: np.ndarray, *,
                     time_s: float, dt: float,
                     contacts: dict[str, tuple[str, SupportSurface]], limits: JointLimits,
                     weights: QPWeights, swing: SwingTask | None = None,
                     contact_velocity_gain: float = 0.0, min_normal_force_N: float = 0.0,
                     relaxation: QPRelaxation = QPRelaxation(),
                     posture_task: PostureTask | None = None,
                     clearance: ClearanceRows | None = None) -> QPProblem:
    """Build the relaxed QP of one control step.

    Arguments as :func:`~pushrec_cosim.wbc.qp.formulate.build_qp`, plus the penalties.

    Variables: ``(vdot, lambda, lambda_outer, s_joints, s_clearance, e+, e-, s_force)``;
    the rows are those of the normal problem with every joint-limit bound soft (the
    arm-body clearance rows as soft as there: a relaxed step must not drive an arm into
    the body, docs/robustness.md, Session 8).
    """
    soft_limits = replace(limits, soft_accel_threshold=np.inf,
                          slack_weight=relaxation.joint_limit_weight)
    hard = build_qp(terms, v, q_joints, time_s=time_s, dt=dt, contacts=contacts,
                    limits=soft_limits, weights=weights, swing=swing,
                    contact_velocity_gain=contact_velocity_gain,
                    min_normal_force_N=min_normal_force_N, posture_task=posture_task,
                    clearance=clearance)
    rx = relaxation
    nv, nc = hard.nv, len(hard.contacts)
    na = nv - 6
    nl = N_RAYS * nc
    ns = hard.soft_joints.size
    nk = hard.n - (nv + nl + ns)          # the clearance rows' slacks
    nf = nc if min_normal_force_N > 0.0 else 0
    outer = [s.cop_margin_m > 0.0 for s in hard.surfaces]
    nlo = nl if any(outer) else 0
    assert hard.stacked is not None  # build_qp always stacks its rows
    AC0, low0, upp0 = hard.stacked
    n0 = hard.n
    rows = AC0.shape[0]
    ne = 6 + 6 * nc
    # new columns: vdot | lambda | lambda_outer | s_joints | e+ | e- | s_force
    c_lo = nv + nl
    c_s = c_lo + nlo
    c_k = c_s + ns
    c_ep = c_k + nk
    c_em = c_ep + 6 * nc
    c_f = c_em + 6 * nc
    n = c_f + nf
    AC = np.zeros((rows, n))
    AC[:, :c_lo] = AC0[:, :c_lo]
    AC[:, c_s:c_ep] = AC0[:, c_lo:]
    G_outer = []
    for i, limb in enumerate(hard.contacts):
        frame, surface = contacts[limb]
        fs = terms.frames[frame]
        cols = slice(c_lo + N_RAYS * i, c_lo + N_RAYS * (i + 1))
        if nlo:
            Go = contact_wrench_matrix(fs.rotation_world, replace(surface, cop_margin_m=0.0))
            if not outer[i]:
                Go = np.zeros_like(Go)     # no margin: the inner rays are the sole's
            G_outer.append(Go)
            JGo = fs.jacobian.T @ Go
            AC[:6, cols] = -JGo[:6]
            AC[ne:ne + na, cols] = -JGo[6:]
            if nf:
                AC[ne + na + i, cols] = 1.0 / np.sqrt(1.0 + surface.mu ** 2)
        r6 = slice(6 + 6 * i, 12 + 6 * i)
        AC[r6, c_ep + 6 * i:c_ep + 6 * (i + 1)] = np.eye(6)
        AC[r6, c_em + 6 * i:c_em + 6 * (i + 1)] = -np.eye(6)
        if nf:
            AC[ne + na + i, c_f + i] = 1.0
    # bounds: [variables, rows]
    low = np.empty(n + rows)
    upp = np.empty(n + rows)
    low[:c_lo], upp[:c_lo] = low0[:c_lo], upp0[:c_lo]
    low[c_lo:c_s], upp[c_lo:c_s] = 0.0, np.inf
    low[c_s:c_k], upp[c_s:c_k] = -np.inf, np.inf         # joint-limit slacks: both sides
    low[c_k:c_ep], upp[c_k:c_ep] = 0.0, np.inf           # clearance slacks: one side
    low[c_ep:n], upp[c_ep:n] = 0.0, np.inf
    low[n:], upp[n:] = low0[n0:], upp0[n0:]
    # cost: the normal problem's, plus the penalties
    H = np.zeros((n, n))
    g = np.zeros(n)
    H[:c_lo, :c_lo] = hard.H[:c_lo, :c_lo]
    H[c_s:c_ep, c_s:c_ep] = hard.H[c_lo:, c_lo:]
    g[:c_lo] = hard.g[:c_lo]
    d = H.reshape(-1)[::n + 1]                            # a view of the diagonal
    d[c_lo:c_s] = weights.reg_force
    g[c_lo:c_s] = rx.cop_weight
    d[c_ep:n] = rx.quad_weight
    row_w = np.tile(np.r_[np.ones(3), np.full(3, rx.rotation_length_m)], nc)
    g[c_ep:c_em] = rx.accel_weight * row_w
    g[c_em:c_f] = rx.accel_weight * row_w
    g[c_f:n] = rx.min_force_weight
    A, C = AC[:ne], AC[ne:]
    layout = RelaxedLayout(outer_rays=slice(c_lo, c_s), accel_pos=slice(c_ep, c_em),
                           accel_neg=slice(c_em, c_f), force_slack=slice(c_f, n),
                           penalised=np.r_[np.arange(c_lo, c_s), np.arange(c_ep, n)],
                           clearance_slack=slice(c_k, c_ep))
    return QPProblem(time_s=time_s, dt=dt, nv=nv, contacts=hard.contacts, frames=hard.frames,
                     surfaces=hard.surfaces, H=H, g=g, c=hard.c, A=A, b=low[n:n + ne],
                     C=C, l=low[n + ne:], u=upp[n + ne:], lb=low[:n], ub=upp[:n],
                     M_a=hard.M_a, h_a=hard.h_a, JG_a=-C[:na, nv:c_s], G=hard.G, v=v,
                     M_v=hard.M_v, M_w=hard.M_w, weights=weights, track=hard.track,
                     posture=hard.posture, stacked=(AC, low, upp), soft_joints=hard.soft_joints,
                     soft_sign=hard.soft_sign, n_rays=nl + nlo, G_outer=G_outer or None,
                     relaxed=layout)
