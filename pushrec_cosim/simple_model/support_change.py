r"""Support change algorithm (paper Section II-D): where to put the new contact P.

Given the remaining (stance) contacts, the COM state ``(X_E, Xd_E)`` at t_E, the
environment patches and the limb, find wrenches ``W_h = (W_1 .. W_h)`` over
``h = h_Pst`` periods of ``T = post_step_time / h_Pst`` and a new contact position P on a
patch such that, with the closed forms of :mod:`.dynamics`:

* every period satisfies the contact constraints of every contact (stance + new) and the
  exact bilinear moment equation ``sum_i (O_i - X_k) x f_ik + tau_ik = 0`` (``O_new = P``,
  ``X_k`` the COM at the start of period k, a function of the earlier wrenches);
* ``Xd_F = 0`` and ``Xdd_F = 0`` at ``t_F = t_E + post_step_time`` (``final``: the last
  period's acceleration, the paper's, or that of an extra static period after t_F);
* P is on the patch with the whole sole inside it, flat on it, its frame the patch's
  (t1, t2, n): on the ground and the slope "forward stays forward";
* reachable: ``||P + ankle_height n - hip(t_E)|| <= reach``, ``hip(t_E) = X_E + hip_offset``;
* no overlap with the stance sole: the new sole lies beyond one edge of the nearest stance
  sole (separating axis on the horizontal projections, with a ``clearance``): one
  candidate problem per edge;
* the swing leg does not pass through the stance leg (:func:`separating_halfplanes`): a
  crossover only entirely in front of the stance toe or behind its heel; three half-planes
  on P, one candidate problem each (they replace the stance-edge half-planes).

Choice of P (``SupportChangeConfig.nominal``, default ``"mid_range"``): the centre of the
feasible range along the push direction, the largest margin to both ends. The other rules
and the swing-leg rule's geometry: ``docs/planner.md``.

Solving: one cached CasADi NLP per (patch, edge) candidate, by SQP (DAQP QPs, restarted
when it stalls), IPOPT as fallback; candidates visited in the order of a lower bound of
their cost and pruned by it; a solution must pass a numpy re-check of all constraints.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.constants import FALL_PELVIS_HEIGHT_M, GRAVITY_MPS2, VH_MASS_KG
from pushrec_cosim.errors import PlannerInfeasible, StudySpecError
from pushrec_cosim.geometry.plane import world_to_plane
from pushrec_cosim.geometry.polygon import (
    clip_by_halfplane,
    clip_by_halfplanes,
    convex_hull,
    counterclockwise,
    halfplane_intersection,
    halfplanes_of_polygon,
    inset_halfplanes,
    point_polygon_distance,
    polygon_centroid,
    signed_area,
)
from pushrec_cosim.model.body_geometry import leg_footprint_local
from pushrec_cosim.model.environment import ContactPatch
from pushrec_cosim.simple_model.contact import (
    DEFAULT_ALPHA,
    DEFAULT_FACETS,
    DEFAULT_MODEL,
    ContactSurface,
)

LEG_FOOTPRINT_M = leg_footprint_local()


@dataclass(frozen=True)
class LimbSpec:
    """The limb that makes the new contact.

    Attributes:
        name: e.g. ``"left_foot"``.
        hip_offset_from_com_m: (3,) hip position minus COM position, world frame, m.
        reach_m: maximal hip-to-ankle distance, m.
        sole_local: (N, 2) sole polygon about the ankle projection, m.
        ankle_height_m: ankle above the sole plane, m.
        f_max_n: maximal normal force of the new contact, N.
        min_normal_z: patches whose normal has a smaller z component are not candidates.
        clearance_m: minimal gap between the new sole and the stance sole, m.
        source: where the hip offset and reach come from (``"vh"`` or ``"custom"``).
        swing_leg_clearance_m: clearance of the swing-leg rule, m
            (:func:`separating_halfplanes`); None: no rule, the new sole may be beside any
            edge of the stance sole (the paper's constraints).
        leg_footprint_m: ``(half_width, heel, toe)`` of a leg's horizontal footprint about
            its ankle, m (:func:`pushrec_cosim.model.body_geometry.leg_footprint_local`),
            for the swing and the stance leg alike.
        kind: ``"foot"`` or ``"hand"``. A hand (:func:`hand_limb`): ``hip_offset_from_com_m``
            is the shoulder's, ``reach_m`` the arm's, ``sole_local`` the palm,
            ``ankle_height_m`` the palm centre's offset from the surface; it has no
            stance-sole separation (one candidate per patch: the palm is not beside a
            foot) but a height cap (:func:`hand_height_cap`).
        max_rise_m: a hand's palm centre (axis point) at most this high above the
            shoulder, m (negative: below it); None: no cap.

    Reach is measured from the hip joint centre to the ankle point ``P + ankle_height_m n``,
    as :class:`pushrec_cosim.model.vh.LimbGeometry` defines it.
    """

    name: str
    hip_offset_from_com_m: tuple[float, float, float]
    reach_m: float
    sole_local: np.ndarray
    ankle_height_m: float
    f_max_n: float
    min_normal_z: float = 0.5
    clearance_m: float = 0.01
    source: str = "custom"
    swing_leg_clearance_m: float | None = D.SWING_LEG_CLEARANCE_M
    leg_footprint_m: tuple[float, float, float] = LEG_FOOTPRINT_M
    kind: str = "foot"
    max_rise_m: float | None = None


#: How far a hand's P may lie beyond the body's midline, on the other hand's side, m (half
#: the palm's width).
ACROSS_BODY_TOLERANCE_M = 0.04


def check_own_side(limb: LimbSpec, P: np.ndarray, com_world: np.ndarray) -> None:
    """PlannerInfeasible (``across_body``) when a hand's P is across the body.

    The reach set is a ball about the shoulder: alone it lets the left hand reach a wall on
    the right through the chest. Across: P's offset from the COM, along the hand's
    shoulder offset (the body's lateral axis towards that hand), below
    ``-ACROSS_BODY_TOLERANCE_M``. Feet: no rule here (the swing-leg rule).
    """
    if limb.kind != "hand":
        return
    side = np.array([limb.hip_offset_from_com_m[0], limb.hip_offset_from_com_m[1], 0.0])
    lateral = float((np.asarray(P, float) - np.asarray(com_world, float))
                    @ (side / np.linalg.norm(side)))
    if lateral < -ACROSS_BODY_TOLERANCE_M:
        raise PlannerInfeasible(f"{limb.name}'s P is {-lateral:.3f} m beyond the body's "
                                "midline, on the other hand's side", reason="across_body")


def hand_limb(name: str, mass_kg: float = VH_MASS_KG) -> LimbSpec:
    """A hand of the VH as a contact limb (:mod:`pushrec_cosim.model.hand`)."""
    from pushrec_cosim.model import hand

    return LimbSpec(name, hand.shoulder_offset_from_com_m(name), hand.arm_reach_m(),
                    hand.palm_rectangle_local(), hand.PALM_OFFSET_M,
                    hand.HAND_F_MAX_BODY_WEIGHT_FRACTION * mass_kg * GRAVITY_MPS2,
                    min_normal_z=hand.HAND_MIN_NORMAL_Z, clearance_m=0.0, source="vh",
                    swing_leg_clearance_m=None, kind="hand", max_rise_m=hand.max_rise_m())


def default_limb(name: str = "left_foot", mass_kg: float = VH_MASS_KG) -> LimbSpec:
    """The VH's limb (hip offset and reach from :func:`pushrec_cosim.model.vh.build_vh`).

    A hand: :func:`hand_limb` (shoulder offset, arm reach, palm).
    """
    from pushrec_cosim.model import body_geometry as bg
    from pushrec_cosim.model.hand import HANDS
    from pushrec_cosim.model.vh import build_vh

    if name in HANDS:
        return hand_limb(name, mass_kg)

    limbs = build_vh().limbs
    if name not in limbs:
        raise StudySpecError(f"unknown limb {name!r}", key="method.limb",
                             fix=f"use one of: {', '.join(sorted(limbs))}")
    limb = limbs[name]
    hx, hy, hz = (float(x) for x in limb.hip_offset_from_com_m)
    hip = (hx, hy, hz)
    return LimbSpec(name, hip, float(limb.reach_m), bg.sole_rectangle_local(),
                    bg.ANKLE_HEIGHT_M, mass_kg * GRAVITY_MPS2, source="vh")


@dataclass(frozen=True)
class SupportChangeConfig:
    """Horizon of the support change: ``post_step_time_s = h_pst T``.

    ``contact_model``, ``alpha``, ``n_facets``: the new contact's wrench constraints
    (:class:`ContactSurface`; the timeline passes those of the stance contacts).
    """

    post_step_time_s: float = D.POST_STEP_TIME_S
    h_pst: int = D.H_PST
    final: str = "last_period"
    nominal: str = "mid_range"
    n_directions: int = 8
    alpha: float | None = DEFAULT_ALPHA
    n_facets: int = DEFAULT_FACETS
    contact_model: str = DEFAULT_MODEL
    #: bound the stance legs' reach and keep the COM above the fall height over the whole
    #: post-step (:func:`leg_bounds`); False: the new leg's reach only
    leg_bounds: bool = True


@dataclass(frozen=True)
class SupportChangeResult:
    """Outcome of :func:`solve_support_change`.

    Attributes:
        status: ``"ok"``.
        P: (3,) new contact position (sole frame origin on the patch), m.
        surface: patch name.
        contact: the new :class:`ContactSurface`.
        nominal: (3,) the nominal point (capture point at t_E, on the ground plane), m.
        wrenches: (h, n_contacts, 6) wrenches, N and N m (stance contacts first).
        com_world / com_vel_world: (h+1, 3) predicted COM states from t_E, m, m/s.
        candidates: per candidate (patch, edge) the outcome, for inspection.
        solve_time: wall time, s.
    """

    status: str
    P: np.ndarray
    surface: str
    contact: ContactSurface
    nominal: np.ndarray
    wrenches: np.ndarray
    com_world: np.ndarray
    com_vel_world: np.ndarray
    candidates: list = field(default_factory=list)
    solve_time: float = 0.0


@dataclass(frozen=True)
class LegBounds:
    """The legs' bounds over the post-step (every period's end, not only t_E).

    Attributes:
        ankles_world: (ns, 3) ankle point of each stance contact, m (any point of a contact
            that is not a leg, with an unbounded reach).
        hip_offsets_world: (ns, 3) its hip minus the COM, m.
        reaches_m: (ns,) its maximal hip-to-ankle distance, m (inf: no bound).
        min_com_height_m: the COM's lowest height, m, world (-inf: no bound).
    """

    ankles_world: np.ndarray
    hip_offsets_world: np.ndarray
    reaches_m: np.ndarray
    min_com_height_m: float = -np.inf


def leg_bounds(stance: Sequence[ContactSurface]) -> LegBounds:
    """The VH's legs over the post-step, as :class:`LegBounds`.

    Every stance foot within leg reach of its hip; the COM no lower than where the pelvis
    would reach the run monitor's fall height. A plan that breaks either is a stance the
    whole body cannot hold or one the monitor counts as a fall; contacts that are not a VH
    foot are not bounded.
    """
    from pushrec_cosim.model import body_geometry as bg
    from pushrec_cosim.model.vh import build_vh

    vh = build_vh()
    feet = {n: lb for n, lb in vh.limbs.items() if n in vh.sole_frames}
    ankles, hips, reaches = [], [], []
    for c in stance:
        lb = feet.get(c.name)
        normal = np.asarray(c.rotation_world, float)[:, 2]
        ankles.append(np.asarray(c.origin_world, float) + bg.ANKLE_HEIGHT_M * normal)
        hips.append(np.zeros(3) if lb is None else np.asarray(lb.hip_offset_from_com_m, float))
        reaches.append(np.inf if lb is None else float(lb.reach_m))
    com_above_pelvis = float(vh.com_position_world_m[2] - vh.standing_base_position_m[2])
    return LegBounds(np.array(ankles), np.array(hips), np.array(reaches),
                     FALL_PELVIS_HEIGHT_M + com_above_pelvis)


def nominal_point(stance: Sequence[ContactSurface], com: np.ndarray, vel: np.ndarray
                  ) -> np.ndarray:
    """Capture point at t_E on the stance plane height (see the module docstring), m."""
    z0 = float(np.mean([c.origin_world[2] for c in stance])) if stance else 0.0
    omega = math.sqrt(GRAVITY_MPS2 / max(com[2] - z0, 0.1))
    return np.array([com[0] + vel[0] / omega, com[1] + vel[1] / omega, z0])


def solve_support_change(stance: Sequence[ContactSurface], mass_kg: float,
                         com_world: np.ndarray, com_vel_world: np.ndarray,
                         patches: Sequence[ContactPatch], limb: LimbSpec,
                         config: SupportChangeConfig = SupportChangeConfig()
                         ) -> SupportChangeResult:
    """Find P and W_h (module docstring). Raises :class:`PlannerInfeasible` if none."""
    t0 = time.perf_counter()
    if config.h_pst < 1 or int(config.h_pst) != config.h_pst:
        raise PlannerInfeasible(f"h_pst must be an integer >= 1, got {config.h_pst}",
                                reason="bad_h_pst")
    if not stance:
        raise PlannerInfeasible("the support change needs at least one stance contact",
                                reason="no_contacts")
    X, V = np.asarray(com_world, float), np.asarray(com_vel_world, float)
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(V))):
        raise PlannerInfeasible("the COM state at t_E is not finite (NaN or inf)",
                                reason="bad_state")
    h = int(config.h_pst)
    T = config.post_step_time_s / h
    hip = X + np.asarray(limb.hip_offset_from_com_m)
    cands = candidate_regions(stance, patches, limb, hip)
    args = (stance, mass_kg, X, V, T, h, config, limb, hip,
            leg_bounds(stance) if config.leg_bounds else None)
    log: list[dict] = []
    if config.nominal == "capture_point":
        nom = nominal_point(stance, X, V)
    elif config.nominal == "mid_range":
        near = _search(cands, nominal_point(stance, X, V), args, log)
        if near is None:
            _raise_infeasible(limb, cands)
        vh = V[:2] / max(np.linalg.norm(V[:2]), 1e-9)
        far = _search(cands, np.append(X[:2] + _FAR_M * vh, 0.0), args, log)
        nom = near[2] if far is None else 0.5 * (near[2] + far[2])
    elif config.nominal == "feasible_centre":
        vh = V[:2] / max(np.linalg.norm(V[:2]), 1e-9)
        ext = []
        for j in range(config.n_directions):
            th = 2.0 * math.pi * j / config.n_directions
            dj = np.array([math.cos(th) * vh[0] - math.sin(th) * vh[1],
                           math.sin(th) * vh[0] + math.cos(th) * vh[1]])
            far = np.append(X[:2] + _FAR_M * dj, 0.0)
            best = _search(cands, far, args, log)
            if best is not None:
                ext.append(best[2])
        if not ext:
            _raise_infeasible(limb, cands)
        nom = _centroid(np.array(ext))
    else:
        raise PlannerInfeasible(f"unknown nominal {config.nominal!r}",
                                reason="bad_config")
    best = _search(cands, nom, args, log)
    if best is None:
        _raise_infeasible(limb, cands)
    _, patch, P, wr, traj = best
    new = ContactSurface(limb.name, P, patch.rotation_world, limb.sole_local, patch.mu,
                         limb.f_max_n, config.alpha, config.n_facets, config.contact_model)
    return SupportChangeResult("ok", P, patch.name, new, nom, wr, traj[:, :3], traj[:, 3:],
                               log, time.perf_counter() - t0)


_FAR_M = 3.0
#: Outward normals of the 16-gon circumscribing a unit disk (``a . u <= r`` on each side).
_DISK_A = np.array([[math.cos(2 * math.pi * j / 16), math.sin(2 * math.pi * j / 16)]
                    for j in range(16)])
#: Slack (m) of the edge half-plane under which a solution counts as touching the edge.
_EDGE_SLACK_M = 1e-6


def _centroid(pts: np.ndarray) -> np.ndarray:
    """Area centroid of the convex hull of 3-D points (by their x-y), z averaged.

    The mean point when the hull has no area.
    """
    hull = convex_hull(pts[:, :2])
    if len(hull) < 3 or abs(signed_area(hull)) < 1e-12:
        return pts.mean(axis=0)
    return np.append(polygon_centroid(hull), float(pts[:, 2].mean()))


def _raise_infeasible(limb: LimbSpec, cands: list) -> None:
    exc = PlannerInfeasible(
        f"no reachable stabilising position for the {limb.name} on any surface "
        f"({len(cands)} candidate regions tried): the push is too strong for one "
        "support change with these times; try a longer post_step_time, a larger h_pst, "
        "a contact addition, or a successive support change", reason="no_feasible_P",
        n_regions=len(cands))
    raise exc


def candidate_regions(stance, patches, limb: LimbSpec, hip: np.ndarray) -> list[dict]:
    """(patch, stance-sole edge) regions where the new sole may go (module docstring)."""
    ref = min(stance, key=lambda c: np.linalg.norm(c.origin_world[:2] - hip[:2]))
    ea, eb = halfplanes_of_polygon(counterclockwise(ref.vertices_world[:, :2]))
    cands = []
    for patch in patches:
        n = patch.normal_world
        if n[2] < limb.min_normal_z:
            continue
        ank = limb.ankle_height_m * n
        if abs(patch.signed_distance(hip - ank)) > limb.reach_m:
            continue
        # where the ankle may be with the whole sole on the patch
        pa, pb_s = inset_halfplanes(*halfplanes_of_polygon(patch.vertices_local),
                                    limb.sole_local)
        r2 = patch.rotation_world[:, :2]
        shrunk = halfplane_intersection(pa, pb_s)
        halfplanes = [hand_height_cap(patch, limb, hip)] if limb.kind == "hand" else [
            (ge @ r2[:2], hp - ge @ patch.origin_world[:2], ge)
            for ge, hp in separating_halfplanes(ref, limb, r2, (ea, eb))]
        for gu, hu, ge in halfplanes:
            reg = clip_by_halfplane(shrunk, -gu, -hu)
            if len(reg) < 3:
                continue
            # reach: the disk of the sphere ||P + ank - hip|| <= reach on the patch plane
            dist = patch.signed_distance(hip - ank)
            rad = math.sqrt(max(limb.reach_m**2 - dist**2, 0.0))
            centre = world_to_plane(patch.origin_world, patch.rotation_world, hip - ank)
            if point_polygon_distance(centre, reg) > rad:
                continue
            reg_xy = counterclockwise(patch.origin_world[:2] + reg @ r2[:2].T)
            # region within reach: clip by the polygon circumscribing the reach disk (a
            # superset, so the distance to it is still a lower bound of the cost)
            reach_poly = clip_by_halfplanes(reg, _DISK_A, centre @ _DISK_A.T + rad)
            if len(reach_poly) < 3:
                continue
            bound_xy = counterclockwise(patch.origin_world[:2] + reach_poly @ r2[:2].T)
            cands.append({"patch": patch, "pa": pa, "pb": pb_s, "gu": gu, "hu": hu,
                          "ank": ank, "reg": reg, "reg_xy": reg_xy, "bound_xy": bound_xy,
                          "edge": ge, "disk": (centre, rad), "reach_reg": reach_poly})
    return cands


#: A hand's cost term on P's height, towards the shoulder's (the cap,
#: ``LimbSpec.max_rise_m``, then binds), relative to the horizontal distance's
#: (dimensionless). The horizontal distance to the nominal point leaves the height on a
#: wall free: without a term the solver's path chose it (IPOPT: 0.81 m on a 0.40 m wall
#: where the SQP gave 0.94 m).
HAND_HEIGHT_WEIGHT = 0.1


def _height_target(limb: LimbSpec, hip: np.ndarray, ank: np.ndarray
                   ) -> tuple[float, float]:
    """The NLP's height term ``(weight, z)``: a hand towards its shoulder's height, else none.

    (The palm's axis point at the shoulder's height: the arm horizontal. The height cap is
    below it, so where the cap is reachable it binds: a strongly active constraint, which
    every solver meets to its tolerance.)
    """
    if limb.kind != "hand":
        return (0.0, 0.0)
    return (HAND_HEIGHT_WEIGHT, float(hip[2]) - float(ank[2]))


def hand_height_cap(patch: ContactPatch, limb: LimbSpec, hip: np.ndarray
                    ) -> tuple[np.ndarray, float, np.ndarray]:
    """A hand's one half-plane ``gu . u >= hu`` on P (patch coordinates u, m).

    The palm centre's axis point no higher than ``limb.max_rise_m`` above the shoulder
    ``hip``: ``z(P + ank) <= hip_z + max_rise`` (always true without a cap). Returns
    ``(gu, hu, edge)`` with ``edge`` the world direction recorded in the candidate log.
    """
    if limb.max_rise_m is None:
        return np.zeros(2), -1.0, np.zeros(2)
    ank_z = limb.ankle_height_m * float(patch.normal_world[2])
    top = float(hip[2]) + limb.max_rise_m - ank_z - float(patch.origin_world[2])
    return -np.asarray(patch.rotation_world[2, :2], float), -top, np.zeros(2)


def separating_halfplanes(ref: ContactSurface, limb: LimbSpec, r2: np.ndarray,
                          stance_edges: tuple[np.ndarray, np.ndarray]
                          ) -> list[tuple[np.ndarray, float]]:
    """Half-planes ``g . P_xy >= h`` (world, m) on the new ankle projection, one per candidate.

    ``ref``: the stance contact nearest the hip; ``r2``: (3, 2) the first two axes of the
    target patch (the new sole's frame); ``stance_edges``: ``ref``'s horizontal edge
    half-planes ``(G, H)``, ``G x <= H`` inside.

    Without the swing-leg rule (``limb.swing_leg_clearance_m`` None): the new sole
    (``limb.sole_local``) beyond one stance edge by ``limb.clearance_m``, one per edge.

    With it, in the stance sole's frame (``t1`` lateral, ``t2`` forward, horizontal, origin
    the stance ankle O), footprints ``(w, heel, toe)`` = ``limb.leg_footprint_m`` for both
    legs and ``c`` the clearance, every corner ``v`` of the swing footprint at P must be

    * on the swing leg's side (``m = +-t1``, the side of the limb's hip): ``m.(v - O) >=
      w + c``, beside the stance leg's corridor ``|t1.(x - O)| <= w``; or
    * in front of the stance toe: ``t2.(v - O) >= toe + c``; or
    * behind the stance heel: ``-t2.(v - O) >= heel + c``,

    where the last two let the swing leg cross the stance foot's sagittal line (a
    crossover step). The lateral side beside the stance foot is not a candidate: the swing
    leg would have to pass through the stance leg to reach it.
    """
    sole_xy = limb.sole_local @ r2[:2].T
    if limb.swing_leg_clearance_m is None:
        G, H = stance_edges
        return [(g, float(h) + limb.clearance_m - float(np.min(sole_xy @ g)))
                for g, h in zip(G, H, strict=True)]
    c = float(limb.swing_leg_clearance_m)
    w, heel, toe = limb.leg_footprint_m
    foot_xy = np.array([[-w, -heel], [w, -heel], [w, toe], [-w, toe]]) @ r2[:2].T
    rot = ref.rotation_world
    t1, t2 = rot[:2, 0] / np.linalg.norm(rot[:2, 0]), rot[:2, 1] / np.linalg.norm(rot[:2, 1])
    origin = ref.origin_world[:2]
    side = float(np.asarray(limb.hip_offset_from_com_m)[:2] @ t1)
    medial = t1 if side > 0 else -t1
    out = []
    for g, reach in ((medial, w + c), (t2, toe + c), (-t2, heel + c)):
        out.append((g, float(g @ origin) + reach - float(np.min(foot_xy @ g))))
    return out


def _search(cands: list[dict], nom: np.ndarray, args: tuple, log: list[dict]):
    """Best-first over candidates by the lower bound of their cost; None if none feasible."""
    stance, mass, X, V, T, h, config, limb, hip, legs = args
    order = sorted(((point_polygon_distance(nom[:2], c["bound_xy"]), i)
                    for i, c in enumerate(cands)))
    best = None
    found: list[tuple[dict, np.ndarray, tuple]] = []
    for lb, i in order:
        if best is not None and lb**2 >= best[0] - 1e-12:
            break
        c = cands[i]
        patch = c["patch"]
        same = _same_solution(c, found)
        if same is not None:  # a KKT point of this candidate too: not solved again
            log.append({"surface": patch.name, "edge_normal": c["edge"].tolist(),
                        "nominal": nom.tolist(), "bound_m": lb, "ok": True,
                        "distance_m": math.sqrt(same[0]), "same_as_previous": True})
            continue
        contact = ContactSurface(limb.name, patch.origin_world, patch.rotation_world,
                                 limb.sole_local, patch.mu, limb.f_max_n, config.alpha,
                                 config.n_facets, config.contact_model)
        from pushrec_cosim.simple_model.support_change_nlp import solve_candidate  # CasADi

        out = solve_candidate(stance, contact, mass, X, V, T, h, config.final, patch,
                               c["pa"], c["pb"], c["gu"], c["hu"], c["ank"], hip,
                               limb.reach_m, nom, c["reg"], c["disk"], legs,
                               c["reach_reg"], _height_target(limb, hip, c["ank"]))
        log.append({"surface": patch.name, "edge_normal": c["edge"].tolist(),
                    "nominal": nom.tolist(), "bound_m": lb, "ok": out is not None,
                    "distance_m": None if out is None else math.sqrt(out[0])})
        if out is not None:
            found.append((c, out[4], out[:4]))
            if best is None or out[0] < best[0]:
                best = (out[0], patch, out[1], out[2], out[3])
    return best


def _same_solution(c: dict, found: list) -> tuple | None:
    """A solution already found on the same patch that is also one of candidate ``c``.

    Candidates of one patch differ only by their stance-edge half-plane ``gu . u >= hu``.
    A solution whose own edge constraint is inactive and which lies strictly inside ``c``'s
    half-plane satisfies every constraint of ``c`` with the same active set, so it is a
    KKT point of ``c`` as well: the local solver would stop there, and ``c`` is skipped.
    """
    for other, u, out in found:
        if other["patch"] is not c["patch"]:
            continue
        if (other["gu"] @ u - other["hu"] > _EDGE_SLACK_M
                and c["gu"] @ u - c["hu"] > _EDGE_SLACK_M):
            return out
    return None
