"""Derived time series of one run, for the figures: what the paper argues with.

From the stored ``q``, ``v`` and contact wrenches (:mod:`pushrec_cosim.recovery.columns`):

* centroidal momentum: linear (N s) and angular about the COM (N m s), world axes,
  Pinocchio's ``computeCentroidalMomentum`` (the run does not store them);
* per contact (a sole, or a hand's palm: the same path, its frame from
  :func:`~pushrec_cosim.model.hand.contact_frames`): the force **along the normal of the
  surface it touches** (the 30 deg slope's, a wall's, not the world vertical), its
  tangential part and the friction use ``|f_t| / (mu f_n)`` (1 = on the cone's edge;
  ``mu`` the surface's); a limb that never touches is left out;
* the centre of pressure in the contact frame (m), beside the sole's or palm's outline;
* the joints that come nearest their torque limits, with their speeds and limits.

Nothing here raises for missing data: a quantity that cannot be computed is absent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.replay_scene import LOADED_N as REPLAY_LOADED_N

#: A sole counts as loaded (normal force, COP, friction use) above this normal force, N
#: (the replay's: it draws a sole's force from the same load on).
LOADED_N = REPLAY_LOADED_N
#: A sole is on a patch when its origin is this close to the patch's plane, m.
ON_PATCH_M = 0.03


def normal_and_tangential(force_world: np.ndarray, normal_world: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """``(f_n (N,), |f_t| (N,))`` of forces (N, 3) against unit normals (N, 3) or (3,), N."""
    f = np.atleast_2d(np.asarray(force_world, float))
    n = np.broadcast_to(np.asarray(normal_world, float), f.shape)
    fn = np.einsum("ij,ij->i", f, n)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    return fn, ft


def friction_use(fn: np.ndarray, ft: np.ndarray, mu: np.ndarray | float) -> np.ndarray:
    """``|f_t| / (mu f_n)`` (NaN where the sole is not loaded, ``f_n <= LOADED_N``)."""
    fn, ft = np.asarray(fn, float), np.asarray(ft, float)
    mu = np.broadcast_to(np.asarray(mu, float), fn.shape)
    out = np.full(fn.shape, np.nan)
    ok = fn > LOADED_N
    out[ok] = ft[ok] / np.maximum(mu[ok] * fn[ok], 1e-12)
    return out


def cop_local(force_local: np.ndarray, moment_local: np.ndarray) -> np.ndarray:
    """COP (N, 2) in the sole frame from its wrench about the sole origin, sole axes.

    The sole plane is z = 0 of its frame: ``x = -m_y / f_z``, ``y = m_x / f_z``.
    """
    f, m = np.atleast_2d(force_local), np.atleast_2d(moment_local)
    fz = np.where(np.abs(f[:, 2]) > 1e-9, f[:, 2], np.nan)
    return np.column_stack([-m[:, 1] / fz, m[:, 0] / fz])


@dataclass
class ContactSeries:
    """One limb's contact over time (NaN where it is not loaded)."""

    limb: str
    normal_force_N: np.ndarray
    tangential_force_N: np.ndarray
    friction_use: np.ndarray
    cop_sole_m: np.ndarray  # (n, 2), contact frame
    surface: list[str]  # per sample: the patch under the sole ("" if none)
    mu: np.ndarray  # per sample (NaN off a patch)
    outline_m: np.ndarray | None = None  # (k, 2) the sole's or palm's polygon, its frame


@dataclass
class JointSeries:
    """A joint's torque (N m) and speed (rad/s) with their limits."""

    name: str
    tau_Nm: np.ndarray
    speed_rad_s: np.ndarray | None
    tau_limit_Nm: float
    speed_limit_rad_s: float
    peak_ratio: float  # max |tau| / limit over the run


@dataclass
class RunSeries:
    """Derived series of one run (module docstring); ``t`` in s."""

    t: np.ndarray
    momentum_linear_Ns: np.ndarray | None = None  # (n, 3) world
    momentum_angular_Nms: np.ndarray | None = None  # (n, 3) world, about the COM
    com_from_q_m: np.ndarray | None = None  # (n, 3): Pinocchio's COM of the stored q
    contacts: dict[str, ContactSeries] = field(default_factory=dict)
    joints: list[JointSeries] = field(default_factory=list)
    sole_outline_m: np.ndarray | None = None  # (k, 2) sole polygon in its frame


def run_series(ts: pd.DataFrame, env=None, n_joints: int = 4) -> RunSeries | None:
    """The derived series of a run's time series ``ts`` (None without ``t``).

    ``env``: the run's :class:`~pushrec_cosim.model.environment.Environment` (the
    surfaces' normals and friction); ``n_joints``: how many of the most loaded joints.
    """
    if C.T not in ts or len(ts) < 2:
        return None
    from pushrec_cosim.model import body_geometry as geo
    from pushrec_cosim.model.hand import HANDS, contact_frames, palm_rectangle_local
    from pushrec_cosim.report.geometry import _vh_model

    vh, model, data = _vh_model()
    out = RunSeries(ts[C.T].to_numpy(float))
    w, h, toe = geo.SOLE_HALF_WIDTH_M, geo.SOLE_HEEL_M, geo.SOLE_TOE_M
    out.sole_outline_m = np.array([[-w, -h], [w, -h], [w, toe], [-w, toe]])
    out.joints = most_loaded_joints(ts, list(vh.joint_names), np.asarray(vh.effort_Nm, float),
                                    n_joints)
    qc, vc = C.q_names(vh.joint_names), C.v_names(vh.joint_names)
    if not (set(qc) | set(vc)) <= set(ts.columns):
        return out
    import pinocchio as pin

    q_all, v_all = ts[qc].to_numpy(float), ts[vc].to_numpy(float)
    n = len(out.t)
    hl, ha, com = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    frames = contact_frames(vh.sole_frames)
    limbs = [lb for lb in C.limbs_of(list(ts.columns))
             if lb in frames and set(C.wrench(lb)) <= set(ts.columns)
             and bool((ts[C.contact(lb)].to_numpy(float) > 0.5).any())]
    sole_ids = {lb: model.getFrameId(frames[lb]) for lb in limbs}
    sole_pos = {lb: np.zeros((n, 3)) for lb in limbs}
    sole_rot = {lb: np.zeros((n, 3, 3)) for lb in limbs}
    for k in range(n):
        hg = pin.computeCentroidalMomentum(model, data, q_all[k], v_all[k])
        hl[k], ha[k], com[k] = hg.linear, hg.angular, data.com[0]
        pin.updateFramePlacements(model, data)  # computeCentroidalMomentum ran the FK
        for lb in limbs:
            M = data.oMf[sole_ids[lb]]
            sole_pos[lb][k], sole_rot[lb][k] = M.translation, M.rotation
    out.momentum_linear_Ns, out.momentum_angular_Nms, out.com_from_q_m = hl, ha, com
    patches = env.contact_patches() if env is not None else []
    for lb in limbs:
        out.contacts[lb] = _contact(ts, lb, sole_pos[lb], sole_rot[lb], patches)
        out.contacts[lb].outline_m = palm_rectangle_local() if lb in HANDS \
            else out.sole_outline_m
    return out


def _contact(ts: pd.DataFrame, limb: str, pos: np.ndarray, rot: np.ndarray,
             patches) -> ContactSeries:
    wr = ts[C.wrench(limb)].to_numpy(float)
    f, m = wr[:, :3], wr[:, 3:]
    n = len(f)
    touching = ts[C.contact(limb)].to_numpy(float) > 0.5
    normals = rot[:, :, 2].copy()  # off a patch: the sole's own normal
    mu = np.full(n, np.nan)
    names = [""] * n
    for k in np.flatnonzero(touching):
        best = None
        for p in patches:
            d = abs(p.signed_distance(pos[k]))
            if d <= ON_PATCH_M and p.contains(pos[k] - p.signed_distance(pos[k])
                                              * p.normal_world, tol_m=0.1):
                if best is None or d < best[0]:
                    best = (d, p)
        if best is not None:
            normals[k], mu[k], names[k] = best[1].normal_world, best[1].mu, best[1].name
    fn, ft = normal_and_tangential(f, normals)
    loaded = touching & (fn > LOADED_N)
    fn_out = np.where(touching, fn, np.nan)
    use = friction_use(np.where(loaded, fn, 0.0), ft, np.where(np.isnan(mu), 1.0, mu))
    use[np.isnan(mu)] = np.nan
    fl = np.einsum("kji,kj->ki", rot, f)  # R^T f
    ml = np.einsum("kji,kj->ki", rot, m)
    cop = cop_local(fl, ml)
    cop[~loaded] = np.nan
    return ContactSeries(limb, fn_out, np.where(touching, ft, np.nan), use, cop, names, mu)


def most_loaded_joints(ts: pd.DataFrame, joint_names: list[str], effort_Nm: np.ndarray,
                       n: int = 4) -> list[JointSeries]:
    """The ``n`` joints of highest ``max |tau| / limit`` over the run, highest first."""
    from pushrec_cosim.model.joint_limits import VELOCITY_LIMIT_RAD_S

    logged = set(C.joint_names_of(list(ts.columns), "tau"))
    cand = [(j, float(effort_Nm[i])) for i, j in enumerate(joint_names) if j in logged]
    if not cand:
        return []
    ratios = []
    for j, lim in cand:
        tau = ts[C.name(f"tau.{j}")].to_numpy(float)
        ratios.append(float(np.nanmax(np.abs(tau))) / max(lim, 1e-9))
    order = np.argsort(ratios)[::-1][:n]
    out = []
    for i in order:
        j, lim = cand[i]
        vcol = C.name(f"v.{j}")
        out.append(JointSeries(j, ts[C.name(f"tau.{j}")].to_numpy(float),
                               ts[vcol].to_numpy(float) if vcol in ts else None, lim,
                               float(VELOCITY_LIMIT_RAD_S), ratios[i]))
    return out
