"""The offline operations at t_BR (paper Fig. 5): the whole-body state -> the simple model.

At t_BR the whole-body model and its control are suspended; the simple model is
initialised with the plant's COM state and its contact configuration (the soles that are
in contact, where they are, on which environment patch), the fall indicator decides, and
the support change algorithm gives P. The result becomes a
:class:`~pushrec_cosim.wbc.SupportChangeCommand` for the controller.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import ContactPatch, Environment
from pushrec_cosim.simple_model.contact import ContactSurface, sole_contact
from pushrec_cosim.simple_model.support_change import default_limb
from pushrec_cosim.simple_model.timeline import Plan, TimelineConfig, plan_recovery
from pushrec_cosim.wbc import SupportChangeCommand

_G = 9.81


@dataclass(frozen=True)
class OfflineResult:
    """What the planner decided at ``t_br_s`` (absolute simulation time, s)."""

    plan: Plan | None
    command: SupportChangeCommand | None
    target_patch: ContactPatch | None
    wall_time_s: float
    infeasible_reason: str | None = None


def patch_under(point_world: np.ndarray, patches: list[ContactPatch],
                tol_m: float = 0.01) -> ContactPatch | None:
    """The environment patch a sole origin rests on (nearest plane within ``tol_m``)."""
    best, best_d = None, tol_m
    for p in patches:
        d = abs(p.signed_distance(point_world))
        if d <= best_d and p.contains(point_world, tol_m=tol_m):
            best, best_d = p, d
    return best


def current_contacts(sole_poses: dict[str, tuple[np.ndarray, np.ndarray]],
                     in_contact: dict[str, bool], patches: list[ContactPatch],
                     mass_kg: float) -> list[ContactSurface]:
    """Simple-model contacts from the plant: each sole in contact, at its measured pose.

    ``sole_poses`` maps a limb to (position, rotation) of its sole frame, world. The friction
    coefficient is the one of the patch under the sole; f_max = m g (feet).
    """
    out = []
    for limb, (pos, rot) in sole_poses.items():
        if not in_contact.get(limb, False):
            continue
        patch = patch_under(pos, patches)
        mu = patch.mu if patch is not None else 0.8
        out.append(sole_contact(limb, pos, rot, bg.sole_rectangle_local(), mu, mass_kg * _G))
    return out


def plan_at_t_br(t_br_s: float, com_world: np.ndarray, com_vel_world: np.ndarray,
                 contacts: list[ContactSurface], environment: Environment, limb: str,
                 config: TimelineConfig, mass_kg: float) -> OfflineResult:
    """Run the simple-model timeline from the state at t_BR; never raises on infeasibility."""
    t0 = time.perf_counter()
    patches = environment.contact_patches()
    try:
        plan = plan_recovery(contacts, mass_kg, com_world, com_vel_world, patches,
                             default_limb(limb, mass_kg), config)
    except PlannerInfeasible as exc:
        return OfflineResult(None, None, None, time.perf_counter() - t0,
                             f"planner infeasible ({exc.reason}): {exc}")
    command, target = None, None
    if plan.support_change:
        target = environment.patch(plan.surface)
        # The plan's t_E - t_BR is the step time of every attempt made (successive support
        # changes add one step time each): the swing lasts until the plan's t_E.
        command = SupportChangeCommand(
            limb=plan.limb, target_position_world=tuple(float(x) for x in plan.P),
            target_normal_world=tuple(float(x) for x in target.normal_world),
            lift_off_s=t_br_s, step_time_s=float(plan.t_E - plan.t_BR), mu=target.mu)
    return OfflineResult(plan, command, target, time.perf_counter() - t0)
