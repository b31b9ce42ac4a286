"""``plan()``: the simple-model planner as one call (the API behind ``pushrec plan``).

Defaults are the paper's: Table I contacts (both soles on level ground, mu 0.8,
f_max = m g), contact change of the left foot, Table II times (reflex 0.1 s, step 0.2 s,
post-step 0.55 s, h_Pst = 4), mass 79 kg. A study TOML may override them through its
``[method]`` table (``reflex_time``, ``step_time``, ``post_step_time``, ``h_pst``, ``limb``,
``reaction``) and ``[scenario] environment``; only these keys are read here (the study
layer validates the whole file).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.environment import Environment, load_environment
from pushrec_cosim.simple_model.contact import table1_contacts
from pushrec_cosim.simple_model.support_change import LimbSpec, default_limb
from pushrec_cosim.simple_model.timeline import Plan, TimelineConfig, plan_recovery

MASS_KG = 79.0
LIMBS = ("left_foot", "right_foot")
REACTIONS = ("contact_change", "contact_addition")
_MIN_COM_HEIGHT_M = 0.2


def read_study_method(path: str | Path) -> tuple[TimelineConfig, str, str | None]:
    """(timeline config, limb, environment or None) from a study file's [method]/[scenario]."""
    p = str(path)
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise StudySpecError("study file not found", file=p, fix="give an existing TOML path"
                             ) from None
    except tomllib.TOMLDecodeError as exc:
        raise StudySpecError(f"not valid TOML: {exc}", file=p) from None
    method = data.get("method", {})
    cfg = TimelineConfig()
    vals = {}
    for key, attr in (("reflex_time", "reflex_time_s"), ("step_time", "step_time_s"),
                      ("post_step_time", "post_step_time_s")):
        if key in method:
            x = method[key]
            if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) \
                    or x <= 0:
                raise StudySpecError(f"must be a number > 0 (s), got {x!r}", file=p,
                                     key=f"method.{key}", fix="e.g. 0.2")
            vals[attr] = float(x)
    if "h_pst" in method:
        x = method["h_pst"]
        if isinstance(x, bool) or not isinstance(x, int) or x < 1:
            raise StudySpecError(f"must be an integer >= 1, got {x!r}", file=p,
                                 key="method.h_pst", fix="e.g. 4 (the paper's value)")
        vals["h_pst"] = x
    reaction = method.get("reaction", cfg.reaction)
    if reaction not in REACTIONS:
        raise StudySpecError(f"unknown reaction {reaction!r}", file=p, key="method.reaction",
                             fix=f"use one of: {', '.join(REACTIONS)}")
    vals["reaction"] = reaction
    limb = method.get("limb", "left_foot")
    if limb not in LIMBS:
        raise StudySpecError(f"unknown limb {limb!r}", file=p, key="method.limb",
                             fix=f"use one of: {', '.join(LIMBS)}")
    env = data.get("scenario", {}).get("environment")
    if env is not None and not isinstance(env, str):
        raise StudySpecError(f"must be a name or a path, got {env!r}", file=p,
                             key="scenario.environment", fix='e.g. "env2"')
    return replace(cfg, **vals), limb, env


def _vec3(x, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        got = [float(a) for a in np.ravel(x)]
        raise StudySpecError(f"{name} must be 3 finite numbers, got {got}",
                             key=name, fix=f"give {name} as X,Y,Z in m (m/s), no NaN")
    return v


def plan(env: str | Path | Environment, com: np.ndarray, com_vel: np.ndarray,
         study: str | Path | None = None, config: TimelineConfig | None = None,
         limb: str | LimbSpec = "left_foot", mass_kg: float = MASS_KG) -> Plan:
    """Plan the recovery from the COM state at t_BR (m, m/s, world frame).

    ``limb`` is a limb name (its hip offset and reach from the VH, else the brief's
    defaults: :func:`.support_change.default_limb`) or a :class:`LimbSpec`.
    Raises :class:`StudySpecError` for bad input and :class:`PlannerInfeasible` when no
    stabilising support change exists.
    """
    com, com_vel = _vec3(com, "com"), _vec3(com_vel, "com_vel")
    cfg = config or TimelineConfig()
    if study is not None:
        cfg, limb, env_study = read_study_method(study)
        if env is None:
            env = env_study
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
    return plan_recovery(contacts, mass_kg, com, com_vel, patches,
                         limb if isinstance(limb, LimbSpec) else default_limb(limb, mass_kg),
                         cfg)
