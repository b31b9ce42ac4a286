r"""The feasible landing region: every P for which the support change problem is feasible.

:func:`solve_support_change` picks *one* P. For a report it helps to see the whole set:
sample P on a grid of each reachable patch (spacing ``spacing_m`` in the patch's own
(t1, t2) axes) and test, for each sample, whether the support change problem with P fixed
there has a solution (the same constraints: contact wrench constraints of every contact
and every period, the exact moment equations, ``Xd_F = Xdd_F = 0``, the whole sole on the
patch, reach, no overlap with the stance sole).

Feasibility of a fixed P is tested with the support change NLP of the candidate region
that contains the sample, the sample itself as the nominal point and the start point: the
cost ``||P - nominal||^2`` is 0 exactly when P = sample is feasible, so a sample is
*feasible* when the solver ends within ``tol_m`` of it. A local solver can miss a feasible
sample (never the other way round: every accepted solution is re-checked), so the region
drawn is an inner approximation at the grid resolution. Samples outside every candidate
region (off the patch, beyond reach, overlapping the stance sole) are not tested and are
infeasible by geometry.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.geometry.polygon import point_polygon_distance
from pushrec_cosim.model.environment import ContactPatch
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.kinetic import solve_kinetic_steps
from pushrec_cosim.simple_model.support_change import (
    LimbSpec,
    SupportChangeConfig,
    candidate_regions,
    leg_bounds,
)
from pushrec_cosim.simple_model.support_change_nlp import solve_candidate

#: Default grid spacing, m.
DEFAULT_SPACING_M = 0.05
#: A sample is feasible when the solver's P is this close to it, m.
DEFAULT_TOL_M = 1e-3


@dataclass(frozen=True)
class LandingRegion:
    """Samples of P (world, m) per patch name, and which are feasible.

    Attributes:
        points_world: ``{patch: (N, 3)}`` tested samples (inside a candidate region).
        feasible: ``{patch: (N,) bool}``.
        com_world / com_vel_world: (3,) the COM state at touch-down t_E used, m, m/s.
        spacing_m: grid spacing.
        solve_time: wall time, s.
    """

    points_world: dict[str, np.ndarray]
    feasible: dict[str, np.ndarray]
    com_world: np.ndarray
    com_vel_world: np.ndarray
    spacing_m: float
    solve_time: float = 0.0
    n_tested: int = 0
    outlines_world: dict[str, list[np.ndarray]] = field(default_factory=dict)

    def feasible_points(self) -> dict[str, np.ndarray]:
        """The feasible samples per patch, ``{patch: (M, 3)}``, m, world."""
        return {k: v[self.feasible[k]] for k, v in self.points_world.items()}


def landing_region(stance: Sequence[ContactSurface], mass_kg: float, com_world: np.ndarray,
                   com_vel_world: np.ndarray, patches: Sequence[ContactPatch], limb: LimbSpec,
                   config: SupportChangeConfig | None = None,
                   spacing_m: float = DEFAULT_SPACING_M, tol_m: float = DEFAULT_TOL_M,
                   max_samples: int = 4000) -> LandingRegion:
    """Sample the feasible P of the support change from the COM state at t_E (module doc)."""
    t0 = time.perf_counter()
    config = config or SupportChangeConfig()
    X, V = np.asarray(com_world, float), np.asarray(com_vel_world, float)
    h = int(config.h_pst)
    T = config.post_step_time_s / h
    hip = X + np.asarray(limb.hip_offset_from_com_m)
    cands = candidate_regions(stance, patches, limb, hip) if stance else []
    legs = leg_bounds(stance) if config.leg_bounds and stance else None
    by_patch: dict[str, list[dict]] = {}
    for c in cands:
        by_patch.setdefault(c["patch"].name, []).append(c)
    points: dict[str, np.ndarray] = {}
    feasible: dict[str, np.ndarray] = {}
    outlines: dict[str, list[np.ndarray]] = {}
    n_tested = 0
    for name, group in by_patch.items():
        patch = group[0]["patch"]
        r2 = patch.rotation_world[:, :2]
        outlines[name] = [c["reg_xy"] for c in group]
        # the candidate regions clipped to their reach disks (the patch may be 10 m wide)
        allv = np.vstack([np.clip(c["reg"], c["disk"][0] - c["disk"][1],
                                  c["disk"][0] + c["disk"][1]) for c in group])
        lo, hi = allv.min(axis=0), allv.max(axis=0)
        # a grid aligned with the patch axes, anchored at the patch origin
        i0, i1 = math.floor(lo[0] / spacing_m), math.ceil(hi[0] / spacing_m)
        j0, j1 = math.floor(lo[1] / spacing_m), math.ceil(hi[1] / spacing_m)
        pts, ok = [], []
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                u = np.array([i * spacing_m, j * spacing_m])
                inside = [c for c in group if np.linalg.norm(u - c["disk"][0]) <= c["disk"][1]
                          and point_polygon_distance(u, c["reg"]) == 0.0]
                if not inside or n_tested >= max_samples:
                    continue
                n_tested += 1
                P = patch.origin_world + r2 @ u
                pts.append(P)
                ok.append(any(_feasible_at(P, c, stance, mass_kg, X, V, T, h, config, limb,
                                           hip, tol_m, legs) for c in inside))
        if pts:
            points[name] = np.array(pts)
            feasible[name] = np.array(ok, dtype=bool)
    return LandingRegion(points, feasible, X, V, spacing_m, time.perf_counter() - t0,
                         n_tested, outlines)


def _feasible_at(P: np.ndarray, c: dict, stance, mass_kg, X, V, T, h, config, limb, hip,
                 tol_m, legs) -> bool:
    patch = c["patch"]
    contact = ContactSurface(limb.name, patch.origin_world, patch.rotation_world,
                             limb.sole_local, patch.mu, limb.f_max_n, config.alpha,
                             config.n_facets, config.contact_model)
    out = solve_candidate(stance, contact, mass_kg, X, V, T, h, config.final, patch,
                           c["pa"], c["pb"], c["gu"], c["hu"], c["ank"], hip, limb.reach_m,
                           P, c["reg"], c["disk"], legs, c["reach_reg"])
    return out is not None and math.sqrt(out[0]) <= tol_m


def landing_region_from_t_br(contacts: Sequence[ContactSurface], mass_kg: float,
                             com_world: np.ndarray, com_vel_world: np.ndarray,
                             patches: Sequence[ContactPatch], limb: LimbSpec,
                             step_time_s: float, config: SupportChangeConfig,
                             reaction: str = "contact_change", step_period_s: float = 0.05,
                             spacing_m: float = DEFAULT_SPACING_M) -> LandingRegion:
    """The landing region of the first support change planned from the state at t_BR.

    The remaining contacts (all but the limb's for a contact change) minimise the kinetic
    energy during the step (as :func:`~pushrec_cosim.simple_model.timeline.plan_recovery`
    does) to predict the COM state at t_E; then :func:`landing_region`.
    Raises :class:`~pushrec_cosim.errors.PlannerInfeasible` when the step phase is.
    """
    stance = [c for c in contacts if c.name != limb.name] if reaction == "contact_change" \
        else list(contacts)
    step = solve_kinetic_steps(stance, mass_kg, com_world, com_vel_world, step_time_s,
                               step_period_s)
    return landing_region(stance, mass_kg, step.com_world[-1], step.com_vel_world[-1],
                          patches, limb, config, spacing_m)


def landing_region_from_record(plan_json: dict, spacing_m: float = DEFAULT_SPACING_M
                               ) -> LandingRegion | None:
    """The landing region of a recorded plan (:meth:`.timeline.Plan.to_json`).

    From its recorded inputs: the stance contacts, the COM state at t_E, the limb, the
    patches (mu as the planner used them) and the horizon. Nothing is re-planned; None
    when the plan has no support change (or was recorded without these inputs).
    """
    inp = plan_json.get("landing_inputs")
    if not inp:
        return None
    stance_names = set(plan_json.get("stance") or [])
    stance = [ContactSurface.from_json(c) for c in plan_json.get("contacts") or []
              if c["name"] in stance_names]
    patches = [ContactPatch(p["name"], np.asarray(p["origin"], float),
                            _orthonormal(p["rotation"]), np.asarray(p["vertices"], float),
                            float(p["mu"])) for p in inp["patches"]]
    lb = inp["limb"]
    limb = LimbSpec(lb["name"], tuple(lb["hip_offset_from_com_m"]), lb["reach_m"],
                    np.asarray(lb["sole_local"], float), lb["ankle_height_m"], lb["f_max_n"],
                    lb["min_normal_z"], lb["clearance_m"], lb.get("source", "custom"),
                    **({"swing_leg_clearance_m": None, "kind": "hand",
                        "max_rise_m": lb.get("max_rise_m")}
                       if lb.get("kind") == "hand" else {}))
    c = dict(inp["config"])  # a Parquet round trip turns the integers into floats
    c["h_pst"], c["n_facets"] = int(c["h_pst"]), int(c["n_facets"])
    cfg = SupportChangeConfig(**c)
    return landing_region(stance, float(plan_json["mass_kg"]), np.asarray(inp["com_world"]),
                          np.asarray(inp["com_vel_world"]), patches, limb, cfg, spacing_m)


def _orthonormal(r) -> np.ndarray:
    u, _, vt = np.linalg.svd(np.asarray(r, float))
    return u @ vt
