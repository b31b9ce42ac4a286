"""The offline operations at t_BR (paper Fig. 5): the whole-body state -> the simple model.

At t_BR the whole-body model and its control are suspended; the simple model is
initialised with the plant's COM state and its contact configuration (the soles that are
in contact, where they are, on which environment patch), the fall indicator decides, and
the support change algorithm gives P. The result becomes a
:class:`~pushrec_cosim.wbc.SupportChangeCommand` for the controller.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.config.settings import AUTO_LIMB, FEET
from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.geometry.polygon import inset_rectangle
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.blocked import unblocked_patches
from pushrec_cosim.model.environment import ContactPatch, Environment
from pushrec_cosim.model.swing_clearance import swing_obstacles
from pushrec_cosim.simple_model.contact import ContactSurface, sole_contact
from pushrec_cosim.simple_model.limb_choice import (
    LimbCandidate,
    choose_limb,
    hands_in_reach,
)
from pushrec_cosim.simple_model.support_change import default_limb
from pushrec_cosim.simple_model.timeline import Plan, TimelineConfig, plan_recovery
from pushrec_cosim.wbc import SupportChangeCommand
from pushrec_cosim.wbc.swing import target_rotation


@dataclass(frozen=True)
class OfflineResult:
    """What the planner decided at ``t_br_s`` (absolute simulation time, s)."""

    plan: Plan | None
    command: SupportChangeCommand | None
    wall_time_s: float
    infeasible_reason: str | None = None
    limb_choice: dict | None = None  # with method.limb = "auto": candidates, chosen, why


def patch_under(point_world: np.ndarray, patches: list[ContactPatch],
                tol_m: float = 0.01) -> ContactPatch | None:
    """The environment patch a sole origin rests on (nearest plane within ``tol_m``)."""
    best, best_d = None, tol_m
    for p in patches:
        d = abs(p.signed_distance(point_world))
        if d <= best_d and p.contains(point_world, tol_m=tol_m):
            best, best_d = p, d
    return best


def effective_sole_local(cop_margin_m: float = 0.0) -> np.ndarray:
    """(4, 2) sole rectangle (sole frame, m) shrunk by the controller's COP margin.

    The whole-body controller keeps each sole's centre of pressure ``cop_margin_m``
    inside the sole edges (:class:`pushrec_cosim.wbc.SupportSurface`); the simple model is
    given the same region, so that the static region it plans with is the one the
    controller can realise (with the full sole, a planned final COM near the edge of the
    support polygon is outside the controller's and the VH drifts off it).
    """
    return inset_rectangle(bg.sole_rectangle_local(), cop_margin_m)


def current_contacts(sole_poses: dict[str, tuple[np.ndarray, np.ndarray]],
                     in_contact: dict[str, bool], patches: list[ContactPatch],
                     mass_kg: float, sole_local: np.ndarray | None = None,
                     friction_fraction: float = 1.0,
                     cop_margin_m: float = 0.0) -> list[ContactSurface]:
    """Simple-model contacts from the plant: each sole in contact, at its measured pose.

    ``sole_poses`` maps a limb to (position, rotation) of its sole frame, world. The friction
    coefficient is ``friction_fraction`` times the one of the patch under the sole (the
    controller's friction margin); f_max = m g (feet). ``sole_local``: the sole polygon
    (default: the full sole, :func:`effective_sole_local` with margin 0).

    A hand in ``sole_poses`` (its palm frame's pose) is a palm contact: the palm
    rectangle shrunk by ``cop_margin_m`` and the hand's f_max
    (:func:`~pushrec_cosim.simple_model.support_change.hand_limb`).
    """
    from pushrec_cosim.model.hand import HANDS

    sole = effective_sole_local() if sole_local is None else np.asarray(sole_local, float)
    out = []
    for limb, (pos, rot) in sole_poses.items():
        if not in_contact.get(limb, False):
            continue
        patch = patch_under(pos, patches)
        if patch is None:  # e.g. a sole on a patch border: the nearest plane's friction
            patch = min(patches, key=lambda p: abs(p.signed_distance(pos)))
        polygon, f_max = sole, mass_kg * GRAVITY_MPS2
        if limb in HANDS:
            hand = default_limb(limb, mass_kg)
            polygon, f_max = inset_rectangle(hand.sole_local, cop_margin_m), hand.f_max_n
        out.append(sole_contact(limb, pos, rot, polygon, friction_fraction * patch.mu, f_max))
    return out


def plan_at_t_br(t_br_s: float, com_world: np.ndarray, com_vel_world: np.ndarray,
                 contacts: list[ContactSurface], environment: Environment, limb: str,
                 config: TimelineConfig, mass_kg: float, sole_local: np.ndarray | None = None,
                 friction_fraction: float = 1.0,
                 swing_leg_clearance_m: float | None = D.SWING_LEG_CLEARANCE_M,
                 hands: bool = False) -> OfflineResult:
    """Run the simple-model timeline from the state at t_BR; never raises on infeasibility.

    ``limb = "auto"`` plans a change of each foot in contact (an addition of each foot off
    the ground) and picks one
    (:mod:`pushrec_cosim.simple_model.limb_choice`; the record is ``limb_choice``).
    ``hands``: with ``auto``, also a contact addition of each hand with a surface in reach
    (:func:`~pushrec_cosim.simple_model.limb_choice.hands_in_reach`; the closed loop's
    planner unit offers them, where no surface is in a hand's reach the choice is the
    feet's as before).

    ``friction_fraction``: the new contact's patches get this fraction of their friction
    coefficient, as the current contacts of :func:`current_contacts` (the command keeps
    the patch's own coefficient: the controller applies its margin itself).

    ``sole_local``: the new contact's sole polygon (default: the full sole); when given
    (the reduced sole of :func:`effective_sole_local`), the stance-to-new-sole clearance is
    widened by twice the margin. The real sole may then overhang a patch border by up to
    the margin (the reduced one lies inside the patch).
    """
    t0 = time.perf_counter()
    # no limb reaches a patch through a wall (model/blocked.py; the same list without one)
    patches = unblocked_patches(environment, environment.contact_patches(), com_world)
    if friction_fraction != 1.0:
        patches = [dataclasses.replace(p, mu=friction_fraction * p.mu) for p in patches]

    in_contact = {c.name for c in contacts}

    def plan_for(name: str) -> LimbCandidate:
        cfg = config
        if limb == AUTO_LIMB and name not in in_contact:  # a foot off the ground: put it down
            cfg = dataclasses.replace(config, reaction="contact_addition")
        if cfg.reaction == "contact_change" and name not in in_contact:
            names = ", ".join(c.name for c in contacts) or "none"
            return LimbCandidate(name, None, f"planner infeasible (limb_not_in_contact): "
                                 f"{name} not in contact at t={t_br_s:.2f} s, so it cannot "
                                 f"change its contact (in contact: {names})")
        try:
            limb_spec = dataclasses.replace(default_limb(name, mass_kg),
                                            swing_leg_clearance_m=swing_leg_clearance_m)
            if sole_local is not None and limb_spec.kind == "foot":
                # the stance soles and the new sole are both reduced: widen the clearance
                # between them by the two margins, so that the real soles keep theirs
                sole = np.asarray(sole_local, float)
                margin = float(np.max(np.abs(limb_spec.sole_local - sole)))
                limb_spec = dataclasses.replace(limb_spec, sole_local=sole,
                                                clearance_m=limb_spec.clearance_m + 2 * margin)
            return LimbCandidate(name, plan_recovery(contacts, mass_kg, com_world,
                                                     com_vel_world, patches, limb_spec, cfg))
        except PlannerInfeasible as exc:
            return LimbCandidate(name, None, f"planner infeasible ({exc.reason}): {exc}")

    choice = None
    if limb == AUTO_LIMB:
        # a hand is added, never moved: one that already holds is not a candidate
        reach = {h: why for h, why in (hands_in_reach(contacts, patches, com_world,
                                                       com_vel_world, config.step_time_s,
                                                       mass_kg) if hands else {}).items()
                 if h not in in_contact}
        chosen, choice = choose_limb([*FEET, *reach], plan_for)
        if reach:
            choice["hands_in_reach"] = reach
    else:
        chosen = plan_for(limb)
    if chosen.plan is None:
        return OfflineResult(None, None, time.perf_counter() - t0, chosen.reason, choice)
    plan = chosen.plan
    command = None
    if plan.support_change:
        # a support-change plan has them all (Plan's attributes)
        assert plan.limb is not None and plan.P is not None and plan.surface is not None \
            and plan.t_E is not None
        target = environment.patch(plan.surface)
        # The plan's t_E - t_BR is the step time of every attempt made (successive support
        # changes add one step time each): the swing lasts until the plan's t_E.
        over = _over_obstacles(environment, contacts, plan.limb, plan.P,
                               np.asarray(target.normal_world, dtype=float))
        command = SupportChangeCommand(
            limb=plan.limb, target_position_world=_xyz(plan.P),
            target_normal_world=_xyz(target.normal_world),
            lift_off_s=t_br_s, step_time_s=float(plan.t_E - plan.t_BR), mu=target.mu,
            **over)
    return OfflineResult(plan, command, time.perf_counter() - t0, None, choice)


def _over_obstacles(environment: Environment, contacts: list[ContactSurface], limb: str,
                    P: np.ndarray, target_normal: np.ndarray) -> dict[str, float]:
    """The command's obstacle clearance (``over_z_m``, ``over_from``, ``over_to``).

    For a swing from the limb's current sole pose to P, from
    :func:`pushrec_cosim.model.swing_clearance.swing_obstacles`; empty without obstacles
    (or when the limb is not in contact: a contact addition starts in the air).
    """
    start = next((c for c in contacts if c.name == limb), None)
    if start is None:
        return {}
    R1 = target_rotation(target_normal, np.asarray(start.rotation_world, float))
    boxes = swing_obstacles(environment, np.asarray(start.origin_world, float), P,
                            start_rotation=np.asarray(start.rotation_world, float),
                            target_rotation=R1)
    if not boxes:
        return {}
    enter, leave = min(b.enter_fraction for b in boxes), max(b.exit_fraction for b in boxes)
    if leave >= 1.0 - 1e-9:
        # P is on the obstacle: the sole may come down to it once it is entirely over the
        # top, one sole length of travel after its toe reached the edge
        travel = float(np.linalg.norm(np.asarray(P, float)[:2] - start.origin_world[:2]))
        sole_length = bg.SOLE_HEEL_M + bg.SOLE_TOE_M
        leave = min(1.0, enter + sole_length / max(travel, 1e-9))
    return {"over_z_m": max(b.top_z_m for b in boxes) + D.SWING_OBSTACLE_MARGIN_M,
            "over_from": enter, "over_to": leave}


def _xyz(v: np.ndarray) -> tuple[float, float, float]:
    """A 3-vector as a tuple of Python floats."""
    x, y, z = (float(c) for c in v)
    return x, y, z
