"""What a run's 3D replay draws, frame by frame (:func:`build_scene`; no viewer code here).

From a run's stored time series (:mod:`pushrec_cosim.recovery.columns`), its resolved
parameters and its summary:

* the VH: Pinocchio's visual geometry of the generated URDF (boxes, cylinders, spheres),
  each with its world pose per logged row (``updateGeometryPlacements`` on ``q``);
* the push: an arrow on the pushed link's centre of mass (the joint body's), pointing
  along the force and ending at the link, drawn while the push acts (``onset <= t <
  onset + duration``), :data:`ARROW_M_PER_N` long per newton;
* the soles' contact forces: arrows at each loaded sole's centre of pressure, along the
  measured force;
* the COM, a vertical line to its projection on the highest environment patch below it,
  and that projection;
* the planner's records: each plan's P, the planned sole at P and the predicted COM path,
  and (``landing=True``) the first plan's feasible landing region, sampled as in the report;
* the environment: the patches of its planes (clipped to :data:`PATCH_HALF_M`) and its
  boxes.

All positions are world, m; quaternions (x, y, z, w).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.recovery import columns as C

#: Arrow length per newton (m/N): a 600 N push is 0.6 m long.
ARROW_M_PER_N = 1e-3
#: A sole's force is drawn above this normal load, N.
LOADED_N = 10.0
#: Half side of the square the planes' patches are drawn in, m.
PATCH_HALF_M = 2.5


@dataclass
class Shape:
    """One visual geometry of the VH, with its pose per frame.

    ``kind``: box (``size`` its full edges), cylinder (``size`` = radius, length along its
    z axis) or sphere (``size`` = radius,).
    """

    name: str
    kind: str
    size: tuple[float, ...]
    position: np.ndarray  # (n, 3)
    quaternion: np.ndarray  # (n, 4) x, y, z, w


@dataclass
class Arrow:
    """An arrow per frame: ``tail`` (n, 3) and ``vector`` (n, 3, m; zero: not drawn)."""

    name: str
    tail: np.ndarray
    vector: np.ndarray


@dataclass
class Scene:
    """Everything a replay draws (module docstring)."""

    title: str
    times: np.ndarray
    shapes: list[Shape]
    arrows: list[Arrow]
    com: np.ndarray  # (n, 3)
    com_ground: np.ndarray  # (n, 3)
    plans: list[dict[str, Any]]  # {"t_s", "P" (3,), "sole" (k, 3) | None, "com_path" (m, 3)}
    patches: list[tuple[str, np.ndarray, bool]]  # (name, vertices (k, 3), inclined)
    boxes: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]  # name, centre, size, R
    events: dict[str, float] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    landing: np.ndarray | None = None  # (m, 3) feasible landing samples of the first plan


def _quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.Quaternion(np.asarray(R, float)).coeffs(), float)


def _shape(obj) -> tuple[str, tuple[float, ...]]:
    g = obj.geometry
    kind = type(g).__name__.lower()
    if kind == "box":
        return "box", tuple(float(2 * x) for x in g.halfSide)
    if kind == "cylinder":
        return "cylinder", (float(g.radius), float(2 * g.halfLength))
    if kind == "sphere":
        return "sphere", (float(g.radius),)
    raise StudySpecError(f"the VH's visual geometry {obj.name!r} is a {type(g).__name__}",
                         fix="the replay draws boxes, cylinders and spheres")


def _ground_z(patches, xy: np.ndarray) -> float:
    """Height of the highest non-vertical patch under ``xy`` (0 if none)."""
    best = None
    for p in patches:
        n, o = np.asarray(p.normal_world, float), np.asarray(p.origin_world, float)
        if n[2] < 0.2:
            continue
        z = o[2] - (n[0] * (xy[0] - o[0]) + n[1] * (xy[1] - o[1])) / n[2]
        if p.contains(np.array([xy[0], xy[1], z]), tol_m=1e-3) and (best is None or z > best):
            best = z
    return 0.0 if best is None else float(best)


def _events(summary: dict[str, Any], push) -> dict[str, float]:
    ev = {"t_I": float(push.onset), "t_B": float(push.onset + push.duration)}
    for k in ("t_BR", "t_E"):
        if summary.get(k) is not None:
            ev[k] = float(summary[k])
    return ev


def build_scene(frame: pd.DataFrame, run, summary: dict[str, Any], title: str = "", *,
                landing: bool = False, spacing_m: float = 0.05) -> Scene:
    """The scene of one run (module docstring).

    ``run`` is its :class:`~pushrec_cosim.config.run.ResolvedRun`, ``summary`` its stored
    summary (with the planner's ``plans``). ``landing``: also sample the first plan's
    feasible landing region every ``spacing_m`` (the report's, from the planner's recorded
    inputs; seconds of solver time).

    Raises:
        StudySpecError: the time series has no configurations (a failed run, or the
            stand-in point mass): there is no VH to draw.
    """
    import pinocchio as pin

    from pushrec_cosim.model.environment import box_rotation
    from pushrec_cosim.model.vh import build_vh, urdf_path
    from pushrec_cosim.report.series import cop_local
    from pushrec_cosim.simple_model.contact import ContactSurface

    vh = build_vh()
    qcols = C.q_names(vh.joint_names)
    if len(frame) == 0 or not set(qcols) <= set(frame.columns):
        raise StudySpecError("this run has no logged configurations (q.* columns) to replay",
                             key="RUN_DIR", fix="give a closed-loop run that finished "
                             "(status done), not a failed run or a stand-in's")
    model = pin.buildModelFromUrdf(str(urdf_path(vh)), pin.JointModelFreeFlyer())
    visual = pin.buildGeomFromUrdf(model, str(urdf_path(vh)), pin.GeometryType.VISUAL)
    data, vdata = model.createData(), pin.GeometryData(visual)
    t = frame[C.T].to_numpy(float)
    q_all = frame[qcols].to_numpy(float)
    n = len(t)
    objs = list(visual.geometryObjects)
    pos = np.zeros((len(objs), n, 3))
    quat = np.zeros((len(objs), n, 4))
    push = run.scenario.push
    link_joint = model.frames[model.getFrameId(push.link)].parentJoint \
        if model.existFrame(push.link) else None
    env = run.environment()
    patches = env.contact_patches(extent_m=PATCH_HALF_M)
    limbs = [lb for lb in C.limbs_of(list(frame.columns)) if lb in vh.sole_frames
             and set(C.wrench(lb)) <= set(frame.columns)]
    sole_ids = {lb: model.getFrameId(vh.sole_frames[lb]) for lb in limbs}
    force = np.asarray(push.force, float)
    push_tail, push_vec = np.zeros((n, 3)), np.zeros((n, 3))
    sole_tail = {lb: np.zeros((n, 3)) for lb in limbs}
    sole_vec = {lb: np.zeros((n, 3)) for lb in limbs}
    wrenches = {lb: frame[C.wrench(lb)].to_numpy(float) for lb in limbs}
    contacts = {lb: frame[C.contact(lb)].to_numpy(float) for lb in limbs}
    for k in range(n):
        pin.forwardKinematics(model, data, q_all[k])
        pin.updateFramePlacements(model, data)
        pin.updateGeometryPlacements(model, data, visual, vdata)
        for i in range(len(objs)):
            M = vdata.oMg[i]
            pos[i, k], quat[i, k] = M.translation, _quaternion_xyzw(M.rotation)
        if link_joint is not None and push.onset - 1e-9 <= t[k] < push.onset + push.duration \
                - 1e-9:
            com_link = data.oMi[link_joint].act(model.inertias[link_joint].lever)
            push_vec[k] = force * ARROW_M_PER_N
            push_tail[k] = com_link - push_vec[k]
        for lb in limbs:
            w = wrenches[lb][k]
            Msole = data.oMf[sole_ids[lb]]
            fl, ml = Msole.rotation.T @ w[:3], Msole.rotation.T @ w[3:]
            if fl[2] <= LOADED_N or contacts[lb][k] < 0.5:
                continue
            cop = np.array([*cop_local(fl, ml)[0], 0.0])
            sole_tail[lb][k] = Msole.act(cop)
            sole_vec[lb][k] = w[:3] * ARROW_M_PER_N
    shapes = []
    for i, o in enumerate(objs):
        kind, size = _shape(o)
        shapes.append(Shape(o.name, kind, size, pos[i], quat[i]))
    com = frame[C.COM].to_numpy(float) if set(C.COM) <= set(frame.columns) else \
        np.array([pin.centerOfMass(model, data, q) for q in q_all])
    ground = np.array([[c[0], c[1], _ground_z(patches, c[:2])] for c in com])
    plans = []
    for rec in summary.get("plans") or []:
        if rec.get("P") is None:
            continue
        sole = None
        if rec.get("new_contact"):
            sole = ContactSurface.from_json(rec["new_contact"]).vertices_world
        path = (rec.get("com_trajectory") or {}).get("com")
        plans.append({"t_s": float(rec.get("t_s") or 0.0), "P": np.asarray(rec["P"], float),
                      "sole": sole, "com_path": None if not path else np.asarray(path, float)})
    planes = {s.name for s in env.surfaces if s.type == "plane"}
    drawn = [(p.name, np.asarray(p.vertices_world, float), bool(p.normal_world[2] < 0.999))
             for p in patches if (p.base_name or p.name) in planes]
    boxes = [(s.name, np.asarray(s.center, float), np.asarray(s.size, float),
              box_rotation(s.rpy_deg)) for s in env.surfaces if s.type == "box"]
    arrows = [Arrow("push", push_tail, push_vec)] + [
        Arrow(f"force_{lb}", sole_tail[lb], sole_vec[lb]) for lb in limbs]
    info = {"push_link": push.link, "push_force_N": force.tolist(),
            "limb": summary.get("limb"), "outcome": summary.get("outcome"),
            "recovered": summary.get("recovered"), "fall_reason": summary.get("fall_reason"),
            "environment": env.name}
    scene = Scene(title, t, shapes, arrows, com, ground, plans, drawn, boxes,
                  _events(summary, push), info)
    if landing:
        scene.landing = _landing(summary, spacing_m, info)
    return scene


def _landing(summary: dict[str, Any], spacing_m: float, info: dict[str, Any]
             ) -> np.ndarray | None:
    """Feasible landing samples (m, 3) of the first plan with recorded inputs, or None."""
    from pushrec_cosim.errors import PushRecError
    from pushrec_cosim.simple_model.landing_region import landing_region_from_record

    for rec in summary.get("plans") or []:
        if rec.get("landing_inputs"):
            try:
                region = landing_region_from_record(rec, spacing_m)
            except PushRecError as exc:
                info["landing_note"] = f"landing region: {exc}"
                return None
            if region is None:
                info["landing_note"] = "the plan records no landing region"
                return None
            pts = [p[region.feasible[n]] for n, p in region.points_world.items()]
            return np.vstack(pts) if pts else np.zeros((0, 3))
    info["landing_note"] = "no plan with recorded landing inputs"
    return None
