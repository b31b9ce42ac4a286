"""The top-view geometry of one run: soles, static regions, X_bd, COM paths, P, landing region.

Everything the planner used is drawn from its own record (the first plan of the run's
summary, :meth:`pushrec_cosim.simple_model.timeline.Plan.to_json`): the contacts at t_BR
as the planner was given them (with the friction fraction and the COP-margin-reduced
soles of the closed loop), the static regions before and after the step, X_bd, the
predicted COM path, the new sole at P. The feasible landing region is recomputed from the
plan's recorded inputs (:func:`~pushrec_cosim.simple_model.landing_region.
landing_region_from_record`: stance contacts, COM state at t_E, limb, patches as used):
sampling it is too slow for the planner itself. Nothing is re-planned: a run whose plan
has no such records (an older store) shows what it has, with a note; an unbounded static
region is a note, not a polygon. Nothing here raises.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from pushrec_cosim.errors import PushRecError
from pushrec_cosim.recovery import columns as C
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


def _vec(x) -> np.ndarray | None:
    if x is None or (not hasattr(x, "__len__") and is_missing(x)):
        return None
    v = np.asarray(x, dtype=float)
    return v if v.size and np.all(np.isfinite(v)) else None


def run_geometry(row: pd.Series, ts: pd.DataFrame, env, run=None,
                 reference: dict | None = None, landing: bool = True,
                 spacing_m: float = 0.05, plan: dict | None = None) -> RunGeometry:
    """The top-view geometry of one run (see the module docstring).

    ``run`` is accepted for the callers' convenience and not used: the plan's record has
    what the planner used. ``plan``: that record (default: the run's first plan).
    """
    g = RunGeometry()
    plan = plan if plan is not None else first_plan(row)
    if env is not None:
        for p in env.contact_patches():
            if p.normal_world[2] < 0.999:
                g.slopes[p.name] = p.vertices_world[:, :2]
    if set(C.COM[:2]) <= set(ts.columns):
        g.actual_com = ts[C.COM[:2]].to_numpy(dtype=float)
    g.P = _vec(row.get("P"))
    g.touchdown = _vec(row.get("touchdown_position"))
    if reference and "P" in reference:
        g.paper_P = _vec(reference["P"].get("value"))
    if not plan:
        g.notes.append("no planner record in this run: soles, static regions and the "
                       "landing region are not drawn")
        return g
    fi = plan.get("fall_indicator") or {}
    g.X_bd = _vec(fi.get("X_bd"))
    g.stop_point = _vec(fi.get("stop_point"))
    traj = plan.get("com_trajectory") or {}
    g.predicted_com = _vec(traj.get("com"))
    if g.predicted_com is not None and g.predicted_com.ndim != 2:
        g.predicted_com = None
    if "contacts" not in plan:
        g.notes.append("the run's plan has no record of its contacts and static regions "
                       "(an older planner): they are not drawn")
        return g
    try:
        _from_record(g, plan, landing, spacing_m)
    except (PushRecError, ValueError, KeyError, TypeError) as exc:
        g.notes.append(f"the planner's record could not be read: {exc}")
    return g


def _from_record(g: RunGeometry, plan: dict, landing: bool, spacing_m: float) -> None:
    from pushrec_cosim.simple_model.contact import ContactSurface

    contacts = [ContactSurface.from_json(c) for c in plan.get("contacts") or []]
    g.soles_before = {c.name: c.vertices_world[:, :2] for c in contacts}
    if plan.get("new_contact"):
        g.sole_after = ContactSurface.from_json(plan["new_contact"]).vertices_world[:, :2]
    regions = plan.get("static_regions") or {}
    for when in ("before", "after"):
        rec = regions.get(when)
        if rec is None:
            continue
        if rec.get("bounded") and rec.get("vertices"):
            setattr(g, f"region_{when}", np.asarray(rec["vertices"], dtype=float))
        else:
            g.notes.append(f"static region {when} the step: {rec.get('reason', 'unbounded')}"
                           " (not drawn)")
    if landing and plan.get("landing_inputs"):
        from pushrec_cosim.simple_model.landing_region import landing_region_from_record

        try:
            g.landing = landing_region_from_record(plan, spacing_m)
            g.landing_source = ("the planner's recorded inputs at t_E (COM state, stance "
                                "contacts, limb, patches as used)")
        except PushRecError as exc:
            g.notes.append(f"landing region: {exc}")
