"""The top-view geometry of one run: soles, static regions, X_bd, COM paths, P, landing region.

Contacts at t_BR come from the logged configuration (forward kinematics of ``q_*`` at the
first plan's time, else at t_BR) and the environment patch under each sole; a run without
``q`` columns (e.g. the stand-in) uses the paper's Table I soles. The static region
before the step is the one of these contacts; after the step, of the stance contacts plus
the new sole at P on its surface. The feasible landing region
(:mod:`pushrec_cosim.simple_model.landing_region`) is computed from the run's state at the
plan time when there is one, else (paper studies) from the published state after the push
(``com_after_push``, ``com_vel_after_push`` of the reference) on the Table I soles.
Anything that cannot be computed is left out with a note; nothing here raises.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from pushrec_cosim.config.constants import GRAVITY_MPS2, VH_MASS_KG
from pushrec_cosim.errors import PushRecError
from pushrec_cosim.report.data import first_plan, is_missing

if TYPE_CHECKING:
    from pushrec_cosim.simple_model.landing_region import LandingRegion


@dataclass
class RunGeometry:
    """Top-view geometry of one run (x-y, m, world); what cannot be computed is left None."""

    soles_before: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (N, 2)
    sole_after: np.ndarray | None = None
    region_before: np.ndarray | None = None
    region_after: np.ndarray | None = None
    X_bd: np.ndarray | None = None
    stop_point: np.ndarray | None = None
    predicted_com: np.ndarray | None = None  # (N, 3)
    actual_com: np.ndarray | None = None  # (N, 2)
    P: np.ndarray | None = None
    touchdown: np.ndarray | None = None
    paper_P: np.ndarray | None = None
    slopes: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (N, 2) outline
    landing: LandingRegion | None = None
    landing_source: str = ""
    notes: list[str] = field(default_factory=list)


@functools.lru_cache(maxsize=1)
def _vh_model():
    from pushrec_cosim.model.pinocchio_model import load_pinocchio
    from pushrec_cosim.model.vh import build_vh

    vh = build_vh()
    model, data = load_pinocchio(vh)
    return vh, model, data


def vh_mass_kg() -> float:
    """Mass of the VH model, kg (the paper's mass if the model cannot be built here)."""
    try:
        return float(_vh_model()[0].mass_kg)
    except Exception:  # noqa: BLE001 (the model cannot be built here: the paper's mass)
        return VH_MASS_KG


def sole_poses(q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """World position (m) and rotation of each sole frame at configuration ``q``."""
    import pinocchio as pin

    vh, model, data = _vh_model()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    out = {}
    for limb, frame in vh.sole_frames.items():
        m = data.oMf[model.getFrameId(frame)]
        out[limb] = (m.translation.copy(), m.rotation.copy())
    return out


def _row_at(ts: pd.DataFrame, t: float) -> pd.Series | None:
    tcol = "t" if "t" in ts else ("time_s" if "time_s" in ts else None)
    if tcol is None or ts.empty:
        return None
    i = int(np.argmin(np.abs(ts[tcol].to_numpy() - t)))
    return ts.iloc[i]


def _vec(x) -> np.ndarray | None:
    if x is None or (not hasattr(x, "__len__") and is_missing(x)):
        return None
    v = np.asarray(x, dtype=float)
    return v if v.size and np.all(np.isfinite(v)) else None


def contacts_at(ts: pd.DataFrame, t: float, env, mass_kg: float):
    """(contacts, com, com_vel, source) at time t of the run (Table I soles without q)."""
    from pushrec_cosim.recovery.offline import current_contacts
    from pushrec_cosim.simple_model.contact import table1_contacts

    row = _row_at(ts, t)
    qcols = [c for c in ts.columns if c.startswith("q_")]
    com = vel = None
    if row is not None:
        if {"com_x", "com_y"} <= set(ts.columns):
            com = np.array([row["com_x"], row["com_y"], row.get("com_z", 0.86)], float)
        if {"com_vx", "com_vy"} <= set(ts.columns):
            vel = np.array([row["com_vx"], row["com_vy"], row.get("com_vz", 0.0)], float)
    if row is not None and qcols and env is not None:
        q = row[qcols].to_numpy(dtype=float)
        poses = sole_poses(q)
        in_contact = {lb: bool(row.get(f"{lb}_contact", 1.0) > 0.5) for lb in poses}
        if not any(in_contact.values()):  # the logged flag lags: take both soles
            in_contact = dict.fromkeys(poses, True)
        contacts = current_contacts(poses, in_contact, env.contact_patches(), mass_kg)
        return contacts, com, vel, "logged configuration"
    return table1_contacts(mass_kg), com, vel, "Table I soles"


def run_geometry(row: pd.Series, ts: pd.DataFrame, env, run=None,
                 reference: dict | None = None, landing: bool = True,
                 spacing_m: float = 0.05) -> RunGeometry:
    """The top-view geometry of one run (see the module docstring)."""
    from pushrec_cosim.simple_model.static_region import static_region

    g = RunGeometry()
    mass = float(row.get("mass_kg") or vh_mass_kg()) if not is_missing(row.get("mass_kg")) \
        else vh_mass_kg()
    plan = first_plan(row)
    t_br = row.get("t_BR")
    t_plan = plan.get("t_s") if plan else (None if is_missing(t_br) else float(t_br))
    if env is not None:
        for p in env.contact_patches():
            if p.normal_world[2] < 0.999:
                g.slopes[p.name] = p.vertices_world[:, :2]
    if {"com_x", "com_y"} <= set(ts.columns):
        g.actual_com = ts[["com_x", "com_y"]].to_numpy(dtype=float)
    g.P = _vec(row.get("P"))
    g.touchdown = _vec(row.get("touchdown_position"))
    if reference and "P" in reference:
        g.paper_P = _vec(reference["P"].get("value"))
    if plan:
        fi = plan.get("fall_indicator") or {}
        g.X_bd = _vec(fi.get("X_bd"))
        g.stop_point = _vec(fi.get("stop_point"))
        traj = plan.get("com_trajectory") or {}
        g.predicted_com = _vec(traj.get("com"))
        if g.predicted_com is not None and g.predicted_com.ndim != 2:
            g.predicted_com = None
    if t_plan is None:
        t_plan = 0.1
    try:
        contacts, com, vel, source = contacts_at(ts, float(t_plan), env, mass)
    except (PushRecError, ValueError, KeyError) as exc:
        g.notes.append(f"contacts at t_BR not available: {exc}")
        return g
    g.soles_before = {c.name: c.vertices_world[:, :2] for c in contacts}
    try:
        g.region_before = static_region(contacts, mass)
    except PushRecError as exc:
        g.notes.append(f"static region before the step: {exc}")
    limb = (plan or {}).get("limb") or row.get("limb") or row.get("method.limb") or "left_foot"
    reaction = row.get("method.reaction") or "contact_change"
    stance = [c for c in contacts if c.name != limb] if reaction == "contact_change" \
        else list(contacts)
    surface = (plan or {}).get("surface")
    if g.P is not None and env is not None and stance:
        try:
            from pushrec_cosim.model import body_geometry as bg
            from pushrec_cosim.simple_model.contact import contact_on_patch

            patch = env.patch(surface) if surface else _patch_for(env, g.P)
            new = contact_on_patch(limb, patch, g.P, bg.sole_rectangle_local(), mass * GRAVITY_MPS2)
            g.sole_after = new.vertices_world[:, :2]
            g.region_after = static_region([*stance, new], mass)
        except (PushRecError, ValueError) as exc:
            g.notes.append(f"static region after the step: {exc}")
    if landing and env is not None:
        _landing(g, row, run, env, contacts, com, vel, source, plan, reference, mass, limb,
                 reaction, spacing_m)
    return g


def _patch_for(env, P: np.ndarray):
    best = min(env.contact_patches(), key=lambda p: abs(p.signed_distance(P)))
    return best


def _landing(g, row, run, env, contacts, com, vel, source, plan, reference, mass, limb,
             reaction, spacing_m) -> None:
    from pushrec_cosim.simple_model.contact import table1_contacts
    from pushrec_cosim.simple_model.landing_region import landing_region_from_t_br
    from pushrec_cosim.simple_model.support_change import SupportChangeConfig, default_limb

    m = run.method if run is not None else None
    step_time = m.step_time if m else float(row.get("method.step_time") or 0.2)
    post = m.effective_post_step_time if m else float(
        row.get("method.effective_post_step_time") or row.get("method.post_step_time") or 0.55)
    h_pst = m.h_pst if m else int(row.get("method.h_pst") or 4)
    if plan and plan.get("support_change") and com is not None and vel is not None:
        state = (contacts, com, vel)
        g.landing_source = f"the run's state at the plan time ({source})"
    elif reference and "com_after_push" in reference and "com_vel_after_push" in reference:
        state = (table1_contacts(mass), np.asarray(reference["com_after_push"]["value"], float),
                 np.asarray(reference["com_vel_after_push"]["value"], float))
        g.landing_source = "the paper's published state after the push (Table I soles)"
    else:
        return
    try:
        g.landing = landing_region_from_t_br(
            state[0], mass, state[1], state[2], env.contact_patches(),
            default_limb(limb, mass), step_time,
            SupportChangeConfig(post_step_time_s=post, h_pst=h_pst), reaction,
            spacing_m=spacing_m)
    except PushRecError as exc:
        g.notes.append(f"landing region: {exc}")
