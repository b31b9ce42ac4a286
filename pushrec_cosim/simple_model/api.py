"""``plan()``: the simple-model planner as one call (the API behind ``pushrec plan``).

Defaults are the paper's: Table I contacts (both soles on level ground, f_max = m g),
contact change of the left foot, Table II times (:class:`TimelineConfig`'s defaults, from
:mod:`pushrec_cosim.config.defaults`), the VH's mass. ``pushrec plan --study FILE`` takes
the times, reaction, limb and environment of the study's resolved run instead
(:meth:`TimelineConfig.from_run`, the same as the closed loop).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import numpy.typing as npt

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.constants import VH_MASS_KG
from pushrec_cosim.config.settings import AUTO_LIMB
from pushrec_cosim.errors import PlannerInfeasible, StudySpecError
from pushrec_cosim.model.blocked import unblocked_patches
from pushrec_cosim.model.environment import Environment, load_environment
from pushrec_cosim.model.hand import HANDS
from pushrec_cosim.simple_model.contact import table1_contacts
from pushrec_cosim.simple_model.limb_choice import (
    LimbCandidate,
    choose_limb,
    hands_in_reach,
)
from pushrec_cosim.simple_model.support_change import LimbSpec, default_limb
from pushrec_cosim.simple_model.timeline import Plan, TimelineConfig, plan_recovery

_MIN_COM_HEIGHT_M = 0.2


def _vec3(x: npt.ArrayLike, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        got = [float(a) for a in np.ravel(x)]
        raise StudySpecError(f"{name} must be 3 finite numbers, got {got}",
                             key=name, fix=f"give {name} as X,Y,Z in m (m/s), no NaN")
    return v


def plan(env: str | Path | Environment | None, com: npt.ArrayLike, com_vel: npt.ArrayLike,
         config: TimelineConfig | None = None, limb: str | LimbSpec = D.LIMB,
         mass_kg: float = VH_MASS_KG) -> Plan:
    """Plan the recovery from the COM state at t_BR (m, m/s, world frame).

    ``limb`` is a limb name (its hip offset and reach from the VH, else the brief's
    defaults: :func:`.support_change.default_limb`; a hand's support change is a contact
    addition), ``"auto"`` (a contact change of either foot, or an addition of a hand with
    a surface in reach, chosen by :mod:`.limb_choice`; the plan's ``limb_choice`` says
    why) or a :class:`LimbSpec`.
    Raises :class:`StudySpecError` for bad input and :class:`PlannerInfeasible` when no
    stabilising support change exists.
    """
    com, com_vel = _vec3(com, "com"), _vec3(com_vel, "com_vel")
    cfg = config or TimelineConfig()
    if env is None:
        raise StudySpecError("no environment given", key="env", fix="use --env env1|env2|PATH")
    if cfg.h_pst < 1:
        raise StudySpecError(f"h_pst must be an integer >= 1, got {cfg.h_pst}", key="h_pst",
                             fix="e.g. 4")
    environment = env if isinstance(env, Environment) else load_environment(env)
    patches = environment.contact_patches()
    contacts = table1_contacts(mass_kg)
    floor = max(c.origin_world[2] for c in contacts)
    if com[2] - floor < _MIN_COM_HEIGHT_M:
        raise StudySpecError(f"the COM is {com[2] - floor:.3f} m above the soles (below "
                             "or on a surface)", key="com",
                             fix=f"give a COM height > {_MIN_COM_HEIGHT_M} m, e.g. 0.86")
    for p in patches:
        if p.normal_world[2] > 0.5 and p.signed_distance(com) < 0:
            t = (p.origin_world - com) @ p.normal_world / p.normal_world[2]
            if p.contains(com + np.array([0.0, 0.0, t]), tol_m=1e-6):
                raise StudySpecError(f"the COM {com.tolist()} is below surface {p.name!r}",
                                     key="com", fix="move the COM above the environment")
    # no limb reaches a patch through a wall (model/blocked.py; the same list without one)
    patches = unblocked_patches(environment, patches, com)
    # a hand is never in contact at t_BR here: its support change is a contact addition
    add = dataclasses.replace(cfg, reaction="contact_addition")
    if isinstance(limb, LimbSpec):
        return plan_recovery(contacts, mass_kg, com, com_vel, patches, limb,
                             add if limb.kind == "hand" else cfg)
    if limb != AUTO_LIMB:
        return plan_recovery(contacts, mass_kg, com, com_vel, patches,
                             default_limb(limb, mass_kg), add if limb in HANDS else cfg)

    def plan_for(name: str) -> LimbCandidate:
        try:
            return LimbCandidate(name, plan_recovery(contacts, mass_kg, com, com_vel, patches,
                                                     default_limb(name, mass_kg),
                                                     add if name in HANDS else cfg))
        except PlannerInfeasible as exc:
            return LimbCandidate(name, None, str(exc))

    hands = hands_in_reach(contacts, patches, com, com_vel, cfg.step_time_s, mass_kg)
    chosen, record = choose_limb([*(c.name for c in contacts), *hands], plan_for)
    if hands:
        record["hands_in_reach"] = hands
    if chosen.plan is None:
        raise PlannerInfeasible(str(chosen.reason), reason="no_limb")
    return dataclasses.replace(chosen.plan, limb_choice=record)


def warm_up() -> None:
    """Import what the first plan needs and a process may not have yet.

    CasADi, the NLP module, Clarabel, DAQP, scipy.sparse: 0.1-0.3 s on this project's
    machine that the first plan of a process would otherwise count in a run's
    ``offline_time_s``. Called when the planner is set up, before the simulation starts.
    """
    import clarabel  # noqa: F401
    import daqp  # noqa: F401
    import scipy.sparse  # noqa: F401

    from pushrec_cosim.simple_model import support_change_nlp  # noqa: F401  (CasADi)
