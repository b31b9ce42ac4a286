"""Per-run diagnostics from a run's time series: what bound first, and where.

Computed once at the end of a run (:func:`diagnose`) from the :mod:`.log` frame, so that
they are the same for every master that logs one. Each names a failure class:

* ``peak_joint_speed_rad_s`` (and its joint and time): the fastest actuated joint;
* ``peak_sole_force_N`` (limb, time): the largest contact force on a sole;
* ``joint_limit_hits``: per joint, the first time it came within :data:`LIMIT_NEAR_RAD`
  of a bound (at most :data:`MAX_LISTED` joints, earliest first);
* ``cop_edge_t_s`` (limb): the first time a loaded sole's centre of pressure came within
  :data:`COP_EDGE_M` of the sole's edge (the sole about to roll);
* ``max_sole_tilt_deg`` (limb, time): the largest angle between a loaded sole's normal and
  the normal of the environment patch under it (a sole rolling on an edge tilts; a flat
  one does not);
* ``first_qp_relaxation_t_s`` and ``first_qp_relaxation``: the first step whose hard QP was
  infeasible and what its relaxed form gave up (:data:`~.roles.QP_FLAGS`);
  ``first_joint_slack_t_s``: the first step whose joint-limit bounds used slack;
  ``relaxed_steps``: how many steps were relaxed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery.roles import QP_FLAGS, qp_flag_names

if TYPE_CHECKING:
    import pandas as pd

    from pushrec_cosim.model.environment import ContactPatch
    from pushrec_cosim.model.vh import VirtualHuman

#: A joint this close to a bound (rad) counts as at its limit.
LIMIT_NEAR_RAD = 0.01
#: A sole is loaded above this normal force (N, along the sole's normal).
LOADED_N = 50.0
#: A centre of pressure this close to the sole's edge (m) is at the edge.
COP_EDGE_M = 0.005
#: At most this many joints are listed in ``joint_limit_hits``.
MAX_LISTED = 8


def _round(x: float, nd: int = 4) -> float:
    return float(round(float(x), nd))


def diagnose(frame: pd.DataFrame, vh: VirtualHuman, limbs: tuple[str, ...],
             patches: Sequence[ContactPatch] = ()) -> dict[str, Any]:
    """The diagnostics of one run (module docstring) from its log ``frame``.

    ``patches``: the environment's contact patches (the sole tilt is measured against the
    nearest one's normal; none given: against the world vertical).
    """
    out: dict[str, Any] = {}
    if frame is None or len(frame) == 0:
        return out
    t = frame[C.T].to_numpy()
    nj = vh.n_joints
    qj = frame[C.q_names(vh.joint_names)[7:]].to_numpy()
    vj = frame[C.v_names(vh.joint_names)[6:]].to_numpy()
    k, j = np.unravel_index(int(np.argmax(np.abs(vj))), vj.shape)
    out.update(peak_joint_speed_rad_s=_round(abs(vj[k, j]), 3),
               peak_joint_speed_joint=vh.joint_names[j], peak_joint_speed_t_s=_round(t[k]))
    near = (qj <= vh.lower_rad + LIMIT_NEAR_RAD) | (qj >= vh.upper_rad - LIMIT_NEAR_RAD)
    hits = [(float(t[np.argmax(near[:, i])]), vh.joint_names[i])
            for i in range(nj) if near[:, i].any()]
    out["joint_limit_hits"] = [{"joint": n, "t_s": _round(ti)}
                               for ti, n in sorted(hits)[:MAX_LISTED]]
    out["joints_at_limit"] = len(hits)
    out.update(_soles(frame, t, vh, tuple(lb for lb in limbs if lb in vh.sole_frames),
                      patches))
    flags: np.ndarray = (frame[C.QP_FLAGS].to_numpy().astype(np.int64) if C.QP_FLAGS in frame
                         else np.zeros(0, np.int64))
    relaxed = np.flatnonzero(flags & QP_FLAGS["relaxed"])
    slack = np.flatnonzero(flags & QP_FLAGS["joint_limit_slack"])
    out["relaxed_steps"] = int(len(relaxed))
    out["first_qp_relaxation_t_s"] = _round(t[relaxed[0]]) if len(relaxed) else None
    out["first_qp_relaxation"] = ([n for n in qp_flag_names(int(flags[relaxed[0]]))
                                   if n not in ("relaxed", "joint_limit_slack")]
                                  if len(relaxed) else None)
    out["first_joint_slack_t_s"] = _round(t[slack[0]]) if len(slack) else None
    return out


def _soles(frame: pd.DataFrame, t: np.ndarray, vh: VirtualHuman, limbs: tuple[str, ...],
           patches: Sequence[ContactPatch]) -> dict[str, Any]:
    """Peak sole force, COP-at-edge time and sole tilt (module docstring)."""
    model, _ = load_pinocchio(vh)
    data = model.createData()
    fids = {lb: model.getFrameId(vh.sole_frames[lb]) for lb in limbs}
    q_all = frame[C.q_names(vh.joint_names)].to_numpy()
    w, heel, toe = bg.SOLE_HALF_WIDTH_M, bg.SOLE_HEEL_M, bg.SOLE_TOE_M
    peak: tuple[float, str | None, float | None] = (0.0, None, None)
    edge: tuple[float, str] | None = None
    tilt: tuple[float, str | None, float | None] = (0.0, None, None)
    wrench = {lb: frame[C.wrench(lb)].to_numpy() for lb in limbs}
    contact = {lb: frame[C.contact(lb)].to_numpy() > 0.5 for lb in limbs}
    normals = [np.asarray(s.normal_world, float) for s in patches]
    up = np.array([0, 0, 1.0])
    for k in range(len(t)):
        # the soles' placements only (the same products as every frame's)
        pin.forwardKinematics(model, data, q_all[k])
        for lb in limbs:
            oMf = pin.updateFramePlacement(model, data, fids[lb])
            f = wrench[lb][k, :3]
            norm = float(np.linalg.norm(f))
            if norm > peak[0]:
                peak = (norm, lb, float(t[k]))
            if not contact[lb][k]:
                continue
            R = oMf.rotation
            fl = R.T @ f
            if fl[2] <= LOADED_N:
                continue
            tl = R.T @ wrench[lb][k, 3:]
            p = oMf.translation
            normal = (min(zip(patches, normals, strict=True),
                          key=lambda s: abs(s[0].signed_distance(p)))[1] if patches else up)
            angle = float(np.arccos(min(max(R[:, 2] @ normal, -1.0), 1.0)))
            if angle > tilt[0]:
                tilt = (angle, lb, float(t[k]))
            # centre of pressure in the sole frame (sole plane z = 0): x across, y along
            cop_x, cop_y = -tl[1] / fl[2], tl[0] / fl[2]
            inside = min(w - abs(cop_x), cop_y + heel, toe - cop_y)
            if edge is None and inside < COP_EDGE_M:
                edge = (float(t[k]), lb)
    return {"peak_sole_force_N": _round(peak[0], 1), "peak_sole_force_limb": peak[1],
            "peak_sole_force_t_s": None if peak[2] is None else _round(peak[2]),
            "cop_edge_t_s": None if edge is None else _round(edge[0]),
            "cop_edge_limb": None if edge is None else edge[1],
            "max_sole_tilt_deg": _round(np.degrees(tilt[0]), 2),
            "max_sole_tilt_limb": tilt[1],
            "max_sole_tilt_t_s": None if tilt[2] is None else _round(tilt[2])}
