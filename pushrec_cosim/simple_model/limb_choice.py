"""Automatic limb choice (``method.limb = "auto"``).

A contact change of each foot in contact (a contact addition of each foot off the ground)
is planned and one is picked by a stated criterion.

Criterion (:data:`CRITERION`): among the feasible plans, the largest static margin, the
distance of the planned final COM (the end of the predicted trajectory, t_F) inside the
static region after the step (stance contacts plus the new one), horizontal, m. It is the
plan that stays stable under the largest error of the final state, which is what the gap
between the simple model and the whole body produces. A plan that needs no support change
is taken as is (the fall indicator's decision does not depend on the limb). The record
names the chosen limb, the runner-up and every candidate's margin or reason.

Hands (:func:`hands_in_reach`): a contact addition of a hand joins the candidates when a
patch a hand may use (a wall, a rail, a top: ``HAND_MIN_NORMAL_Z``) has a point where the
whole palm fits within the arm's reach from the shoulder at t_BR grown by the COM's travel
bound over the step (``|Xd_BR| step_time``) and below the hand's height cap; the support
change then decides with the exact reach at t_E. The record's ``hands_in_reach`` says which
patch made each hand a candidate (only when one did: without a surface in reach the record
and the choice are the feet's alone).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pushrec_cosim.geometry.polygon import halfplanes_of_polygon
from pushrec_cosim.model.environment import ContactPatch
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.timeline import Plan

CRITERION = ("largest static margin: the planned final COM's horizontal distance inside "
             "the static region after the step")


@dataclass(frozen=True)
class LimbCandidate:
    """One limb's plan (``plan``) or why it has none (``reason``)."""

    limb: str
    plan: Plan | None
    reason: str | None = None

    @property
    def margin_m(self) -> float | None:
        """The static margin of :data:`CRITERION`, m (None without a bounded region)."""
        return None if self.plan is None else static_margin_m(self.plan)


def static_margin_m(plan: Plan) -> float | None:
    """Static margin of a plan, m; None if its region after the step is missing or unbounded.

    The signed horizontal distance (positive inside) of the plan's final COM from the
    edges of the static region after the step.
    """
    region = plan.region_after
    if region is None or not region.bounded or len(region.vertices) < 3:
        return None
    A, b = halfplanes_of_polygon(np.asarray(region.vertices, dtype=float))
    x = np.asarray(plan.com_world, dtype=float)[-1, :2]
    return float(np.min(b - A @ x))


def _score(c: LimbCandidate) -> float:
    """Rank of a candidate, larger is better.

    A stable plan first, then the static margin (m), then a plan whose region after the
    step is unknown or unbounded.
    """
    if c.plan is not None and not c.plan.support_change:
        return np.inf
    margin = c.margin_m
    return -np.inf if margin is None else margin


def choose_limb(limbs: Sequence[str], plan_for: Callable[[str], LimbCandidate]
                ) -> tuple[LimbCandidate, dict]:
    """Plan each of ``limbs`` with ``plan_for`` and pick one (see the module docstring).

    Returns the chosen candidate (without a plan when none is feasible: its ``reason``
    joins the candidates' reasons) and the choice record.
    """
    candidates: list[LimbCandidate] = []
    for limb in limbs:
        c = plan_for(limb)
        candidates.append(c)
        if c.plan is not None and not c.plan.support_change:
            break  # stable: no step is needed, whichever the limb
    feasible = [c for c in candidates if c.plan is not None]
    ranked = sorted(feasible, key=_score, reverse=True)
    record: dict[str, Any] = {"criterion": CRITERION,
              "candidates": [{"limb": c.limb, "feasible": c.plan is not None,
                              "support_change": None if c.plan is None
                              else c.plan.support_change,
                              "margin_m": None if c.margin_m is None
                              else round(c.margin_m, 6), "reason": c.reason}
                             for c in candidates]}
    if not ranked:
        reason = "; ".join(f"{c.limb}: {c.reason}" for c in candidates)
        record.update(chosen=None, runner_up=None)
        return LimbCandidate("auto", None, "planner infeasible (no_limb): no limb has a "
                             f"stabilising plan ({reason})"), record
    record.update(chosen=ranked[0].limb,
                  runner_up=ranked[1].limb if len(ranked) > 1 else None)
    return ranked[0], record


def hands_in_reach(stance: Sequence[ContactSurface], patches: Sequence[ContactPatch],
                   com_world: np.ndarray, com_vel_world: np.ndarray, step_time_s: float,
                   mass_kg: float) -> dict[str, str]:
    """The hands that are candidates (module docstring): ``{hand: why}``, in HANDS order.

    ``why`` names the nearest patch in reach and its distance from the shoulder, m.
    """
    import dataclasses

    from pushrec_cosim.model.hand import HANDS
    from pushrec_cosim.simple_model.support_change import candidate_regions, hand_limb

    if not stance:
        return {}
    com = np.asarray(com_world, float)
    travel = float(np.linalg.norm(np.asarray(com_vel_world, float)[:2])) * step_time_s
    out = {}
    for name in HANDS:
        limb = hand_limb(name, mass_kg)
        grown = dataclasses.replace(limb, reach_m=limb.reach_m + travel)
        shoulder = com + np.asarray(limb.hip_offset_from_com_m)
        cands = candidate_regions(stance, patches, grown, shoulder)
        if not cands:
            continue
        dist = {id(c): _distance(c, shoulder) for c in cands}
        best = min(cands, key=lambda c: dist[id(c)])
        out[name] = (f"{best['patch'].name} within reach: {dist[id(best)]:.3f} m from "
                     f"the shoulder at t_BR (arm reach {limb.reach_m:.3f} m + COM travel "
                     f"bound {travel:.3f} m)")
    return out


def _distance(cand: dict, shoulder: np.ndarray) -> float:
    """Distance from the shoulder to the nearest palm-centre axis point of a candidate, m."""
    from pushrec_cosim.geometry.polygon import point_polygon_distance

    plane = abs(cand["patch"].signed_distance(shoulder - cand["ank"]))
    inplane = point_polygon_distance(cand["disk"][0], cand["reg"])
    return math.hypot(plane, inplane)
