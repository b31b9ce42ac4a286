r"""Recovery timeline of the simple model (paper Fig. 2) and its result, :class:`Plan`.

Times (s): ``t_I = t_B`` (instantaneous push of the simple model), ``t_BR = t_I + reflex``,
``t_E = t_BR + step_time``, ``t_F = t_E + post_step_time``. The input state is the one at
t_BR.

1. The fall indicator runs at t_BR with the initial contacts. No support change needed:
   the plan is its predicted trajectory (kinetic energy minimised to a full stop).
2. Else, a support change is triggered at t_BR with the chosen limb:
   ``contact_change`` (the limb's contact is removed at t_BR) or ``contact_addition``
   (all contacts remain). Between t_BR and t_E the remaining contacts minimise the kinetic
   energy step by step (:mod:`.kinetic`), predicting ``(X_E, Xd_E)``; the support change
   algorithm (:mod:`.support_change`) then finds P at t_E.
3. If no P exists, a successive support change is tried (Section II-B): the
   most-decelerating limb position is unknown in general, so the simple rule used here is to
   keep the remaining contacts for one more step time (the limb keeps moving) and retry
   from the new state at ``t_E + step_time``; after ``max_support_changes`` attempts
   :class:`PlannerInfeasible` is raised with the last reason.

The plan records what it computed with (:meth:`Plan.to_json`, lengths rounded to 1e-6 m):
the contacts at t_BR as given (origin, rotation, polygon, mu, f_max, contact model: a
friction fraction or a COP-margin-reduced sole shows there), the new contact at P, the
static regions before (contacts at t_BR) and after the step (stance contacts plus the new
one), X_bd, P, and the inputs of the support change that found P (COM state at t_E, limb,
patches as used, horizon), from which :func:`.landing_region.landing_region_from_record`
recomputes the feasible landing region: sampling it costs hundreds of NLP solves (seconds),
too much for the planner's time at t_BR, so the plan records its inputs, not its samples.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import PlannerInfeasible, PushRecError
from pushrec_cosim.model.environment import ContactPatch
from pushrec_cosim.simple_model.contact import ContactSurface
from pushrec_cosim.simple_model.fall_indicator import FallIndicatorConfig, solve_fall_indicator
from pushrec_cosim.simple_model.kinetic import solve_kinetic_steps
from pushrec_cosim.simple_model.static_region import StaticRegion, solve_static_region
from pushrec_cosim.simple_model.support_change import (
    LimbSpec,
    SupportChangeConfig,
    check_own_side,
    solve_support_change,
)


@dataclass(frozen=True)
class TimelineConfig:
    """Times of the recovery (paper Table II) and the reaction.

    Attributes:
        reflex_time_s: t_BR - t_I, s.
        step_time_s: t_E - t_BR, s.
        post_step_time_s: t_F - t_E, s (= h_pst T).
        h_pst: number of periods of the support change.
        reaction: ``"contact_change"`` or ``"contact_addition"``.
        step_period_s: period of the kinetic-energy QPs during the step, s.
        max_support_changes: successive attempts before giving up.
        fall_indicator: the fall indicator's parameters.
        record_static_regions: compute the static regions before and after the step for
            the plan's record (``timings["static_regions_s"]``).
    """

    reflex_time_s: float = D.REFLEX_TIME_S
    step_time_s: float = D.STEP_TIME_S
    post_step_time_s: float = D.POST_STEP_TIME_S
    h_pst: int = D.H_PST
    reaction: str = D.REACTION
    step_period_s: float = D.PLANNER_STEP_PERIOD_S
    max_support_changes: int = D.MAX_SUPPORT_CHANGES
    fall_indicator: FallIndicatorConfig = field(default_factory=FallIndicatorConfig)
    record_static_regions: bool = True

    @classmethod
    def from_run(cls, run: ResolvedRun, reaction: str | None = None) -> TimelineConfig:
        """The times of a resolved run and its reaction, or ``reaction``.

        The post-step time is the one on the controller clock,
        ``method.effective_post_step_time``.
        """
        m = run.method
        return cls(reflex_time_s=m.reflex_time, step_time_s=m.step_time,
                   post_step_time_s=m.effective_post_step_time, h_pst=m.h_pst,
                   reaction=reaction or m.reaction)


_DIGITS = 6


def _r(x) -> list | float | None:
    """Rounded to 1e-6 (m, m/s) for the JSON record."""
    return None if x is None else np.round(np.asarray(x, float), _DIGITS).tolist()


@dataclass(frozen=True)
class Plan:
    """Result of :func:`plan_recovery`.

    Attributes:
        status: ``"stable"`` (no support change) or ``"support_change"``.
        support_change: whether a support change is needed.
        limb: the limb that changes/adds contact (None without support change).
        P: (3,) new contact position, m (None without support change).
        surface: patch name of P (None without support change).
        t_BR, t_E: s (t_E None without support change); t_I = t_B = t_BR - reflex.
        times_s / com_world: predicted COM trajectory (times from t_I, s; positions, m).
        timings: ``fall_indicator_s``, ``support_change_s`` (incl. the step phase),
            ``static_regions_s``, ``total_s``, wall time of each operation, s.
        fall_indicator: the fall indicator's reason and X_bd.
        n_support_changes: support-change attempts used.
        mass_kg: the point mass, kg.
        contacts: the contacts at t_BR, as given.
        new_contact: the contact at P (None without support change).
        stance: names of the contacts kept during the step.
        region_before / region_after: static regions of ``contacts`` and of the stance
            contacts plus ``new_contact`` (None when not computed).
        landing_inputs: the support change's inputs (COM state at t_E, limb, patches,
            horizon) for :func:`.landing_region.landing_region_from_record`.
        limb_choice: with ``limb = "auto"``, the candidates, the chosen limb, the
            runner-up and the criterion (:mod:`.limb_choice`).
    """

    status: str
    support_change: bool
    limb: str | None
    P: np.ndarray | None
    surface: str | None
    t_I: float
    t_BR: float
    t_E: float | None
    times_s: np.ndarray
    com_world: np.ndarray
    timings: dict
    fall_indicator: dict
    n_support_changes: int = 0
    mass_kg: float | None = None
    contacts: tuple[ContactSurface, ...] = ()
    new_contact: ContactSurface | None = None
    stance: tuple[str, ...] = ()
    region_before: StaticRegion | None = None
    region_after: StaticRegion | None = None
    landing_inputs: dict | None = None
    limb_choice: dict | None = None

    def to_json(self) -> dict:
        """The plan as a JSON-compatible mapping (``pushrec plan --json``), P in full.

        With its records (module docstring), lengths rounded to 1e-6 m.
        """
        def region(r: StaticRegion | None) -> dict | None:
            return None if r is None else r.to_json(_DIGITS)

        return {"status": self.status, "support_change": self.support_change,
                "limb": self.limb, "P": None if self.P is None else self.P.tolist(),
                "surface": self.surface, "t_I": self.t_I, "t_BR": self.t_BR, "t_E": self.t_E,
                "timings": self.timings, "fall_indicator": self.fall_indicator,
                "n_support_changes": self.n_support_changes,
                "com_trajectory": {"t": _r(self.times_s), "com": _r(self.com_world)},
                "mass_kg": self.mass_kg,
                "contacts": [c.to_json(_DIGITS) for c in self.contacts],
                "new_contact": None if self.new_contact is None
                else self.new_contact.to_json(_DIGITS),
                "stance": list(self.stance),
                "static_regions": {"before": region(self.region_before),
                                   "after": region(self.region_after)},
                "landing_inputs": self.landing_inputs, "limb_choice": self.limb_choice}


def _region(contacts: Sequence[ContactSurface], mass_kg: float) -> StaticRegion | None:
    try:
        return solve_static_region(contacts, mass_kg)
    except PushRecError:  # no static equilibrium at all: recorded as None
        return None


def _landing_inputs(com: np.ndarray, vel: np.ndarray, limb: LimbSpec,
                    patches: Sequence[ContactPatch], cfg: SupportChangeConfig) -> dict:
    return {"com_world": _r(com), "com_vel_world": _r(vel),
            "limb": {"name": limb.name, "hip_offset_from_com_m": _r(limb.hip_offset_from_com_m),
                     "reach_m": round(limb.reach_m, _DIGITS),
                     "sole_local": _r(limb.sole_local),
                     "ankle_height_m": round(limb.ankle_height_m, _DIGITS),
                     "f_max_n": round(limb.f_max_n, 3), "min_normal_z": limb.min_normal_z,
                     "clearance_m": round(limb.clearance_m, _DIGITS), "source": limb.source,
                     **({"kind": "hand", "max_rise_m": limb.max_rise_m}
                        if limb.kind == "hand" else {})},
            "patches": [{"name": p.name, "origin": _r(p.origin_world),
                         "rotation": _r(p.rotation_world), "vertices": _r(p.vertices_local),
                         "mu": round(float(p.mu), _DIGITS)} for p in patches],
            "config": {"post_step_time_s": cfg.post_step_time_s, "h_pst": cfg.h_pst,
                       "final": cfg.final, "contact_model": cfg.contact_model,
                       "alpha": cfg.alpha, "n_facets": cfg.n_facets}}


def plan_recovery(contacts: Sequence[ContactSurface], mass_kg: float, com_world: np.ndarray,
                  com_vel_world: np.ndarray, patches: Sequence[ContactPatch], limb: LimbSpec,
                  config: TimelineConfig = TimelineConfig()) -> Plan:
    """Run the Fig. 2 timeline from the state at t_BR (see the module docstring)."""
    t0 = time.perf_counter()
    t_br = config.reflex_time_s
    fi = solve_fall_indicator(contacts, mass_kg, com_world, com_vel_world,
                              config.fall_indicator)
    t_r = time.perf_counter()
    before = _region(contacts, mass_kg) if config.record_static_regions else None
    regions_s = time.perf_counter() - t_r

    fi_info = {"reason": fi.reason,
               "X_bd": _r(fi.X_bd), "stop_point": _r(fi.stop_point),
               "solve_time_s": fi.solve_time}
    if not fi.support_change:
        total = time.perf_counter() - t0
        return Plan("stable", False, None, None, None, 0.0, t_br, None, t_br + fi.times_s,
                    fi.com_world, {"fall_indicator_s": fi.solve_time, "support_change_s": 0.0,
                                   "static_regions_s": regions_s, "total_s": total}, fi_info,
                    mass_kg=mass_kg, contacts=tuple(contacts),
                    stance=tuple(c.name for c in contacts), region_before=before)
    if config.reaction == "contact_change":
        remaining = [c for c in contacts if c.name != limb.name]
        if len(remaining) == len(contacts):
            names = ", ".join(c.name for c in contacts)
            raise PlannerInfeasible(f"contact change of {limb.name!r}, but no contact has "
                                    f"that name (contacts: {names})", reason="bad_limb")
    elif config.reaction == "contact_addition":
        remaining = list(contacts)
    else:
        raise PlannerInfeasible(f"unknown reaction {config.reaction!r} (use contact_change "
                                "or contact_addition)", reason="bad_reaction")
    t1 = time.perf_counter()
    # the new contact has the contact model of the limb's contact (else of the first one)
    like = next((c for c in contacts if c.name == limb.name), contacts[0])
    sc_cfg = SupportChangeConfig(post_step_time_s=config.post_step_time_s, h_pst=config.h_pst,
                                 contact_model=like.model, alpha=like.alpha,
                                 n_facets=like.n_facets)
    x, v, t_e = np.asarray(com_world, float), np.asarray(com_vel_world, float), t_br
    ts, xs = [np.array([t_br])], [x[None]]
    last: PlannerInfeasible | None = None
    tried: list[str] = []
    for attempt in range(1, config.max_support_changes + 1):
        step = solve_kinetic_steps(remaining, mass_kg, x, v, config.step_time_s,
                                   config.step_period_s)
        x, v = step.com_world[-1], step.com_vel_world[-1]
        ts.append(t_e + step.times_s[1:])
        xs.append(step.com_world[1:])
        t_e = t_e + config.step_time_s
        try:
            sc = solve_support_change(remaining, mass_kg, x, v, patches, limb, sc_cfg)
            check_own_side(limb, sc.P, x)
        except PlannerInfeasible as exc:
            last = exc
            n_regions = getattr(exc, "n_regions", None)
            tried.append(f"touch-down at t_E = {t_e:.3f} s"
                         + ("" if n_regions is None else f" ({n_regions} candidate regions)"))
            continue
        h_t = config.post_step_time_s / config.h_pst
        ts.append(t_e + h_t * np.arange(1, len(sc.com_world)))
        xs.append(sc.com_world[1:])
        t_sc = time.perf_counter() - t1
        t_r = time.perf_counter()
        after = _region([*remaining, sc.contact], mass_kg) if config.record_static_regions \
            else None
        regions_s += time.perf_counter() - t_r
        now = time.perf_counter()
        return Plan("support_change", True, limb.name, sc.P, sc.surface, 0.0, t_br, t_e,
                    np.concatenate(ts), np.vstack(xs),
                    {"fall_indicator_s": fi.solve_time, "support_change_s": t_sc,
                     "static_regions_s": regions_s, "total_s": now - t0}, fi_info, attempt,
                    new_contact=sc.contact, stance=tuple(c.name for c in remaining),
                    region_after=after,
                    landing_inputs=_landing_inputs(x, v, limb, patches, sc_cfg),
                    mass_kg=mass_kg, contacts=tuple(contacts), region_before=before)
    assert last is not None
    raise PlannerInfeasible(
        f"no stabilising support change of the {limb.name} in "
        f"{config.max_support_changes} successive attempts ({'; '.join(tried)}), each "
        f"{config.step_time_s:g} s of step time after the previous one; last reason: "
        f"{last}", reason=last.reason)
