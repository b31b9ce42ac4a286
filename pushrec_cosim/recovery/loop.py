"""Push recovery of the whole-body VH in closed loop on the plant (paper Section III-B, Fig. 5).

One run, in process: plant (PyBullet) <-> controller (kinetic-energy QP) every control
period, the planner (simple model) at t_BR:

* t_I .. t_BR: the controller minimises E_KCOM and E_KINT (it never knows the push);
* t_BR = t_I + reflex time: the simulation is suspended, the simple model is initialised
  from the plant's COM state and soles in contact, the fall indicator decides and, if a
  support change is needed, the support change algorithm gives P on an environment patch;
  the swing (lift-off at t_BR, touch-down at t_E, sole flat on the patch) goes to the
  controller, which releases the limb's contact at lift-off and adds it at touch-down;
* control goes on until a full stop or the end of the simulated duration; when the VH is
  not stopped one post-step time after touch-down, a successive support change is planned
  from the new state (at most :data:`MAX_SUPPORT_CHANGES` in all): a foot that is off the
  ground is added (contact addition), else the foot with the smaller normal force changes
  its contact (the paper's "body applying minimum contact force").

Definitions (issue contract): a fall is the pelvis below 0.6 m or a body other than the
soles touching the environment; a full stop is a COM speed below 0.05 m/s held for
0.5 s, counted from the end of the push (and from touch-down when a step was commanded).
A failed QP, an infeasible plan or a diverged plant ends the run as its result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.errors import ControllerQPFailed, PlantDiverged
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant import PushSpec, PyBulletPlant, steps_per_period
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.offline import OfflineResult, current_contacts, plan_at_t_br
from pushrec_cosim.simple_model.timeline import TimelineConfig
from pushrec_cosim.study.resolved import ResolvedRun
from pushrec_cosim.wbc import (
    ControllerParams,
    JointLimits,
    PDGains,
    WholeBodyController,
    kinetic_energies,
)

STOP_SPEED_M_S = 0.05
STOP_HOLD_S = 0.5
MAX_SUPPORT_CHANGES = 2
OTHER_FOOT = {"left_foot": "right_foot", "right_foot": "left_foot"}


@dataclass
class RecoveryResult:
    """A run's summary (DESIGN.md ``run`` fields), time series and planner decisions."""

    summary: dict
    timeseries: object  # pandas.DataFrame
    plans: list[dict] = field(default_factory=list)


@dataclass
class _StopWatch:
    """COM speed below the threshold, held: returns the start of the held window."""

    since_s: float | None = None

    def update(self, t: float, speed: float, armed: bool) -> float | None:
        if not armed or speed >= STOP_SPEED_M_S:
            self.since_s = None
            return None
        if self.since_s is None:
            self.since_s = t
        return self.since_s if t - self.since_s >= STOP_HOLD_S - 1e-9 else None


def controller_params(run: ResolvedRun) -> ControllerParams:
    m = run.method
    return ControllerParams(period_s=m.controller_period, w_v=m.w_v, w_omega=m.w_omega,
                            w_t=m.w_t, gains=PDGains(**m.gains.model_dump()))


def timeline_config(run: ResolvedRun, reaction: str | None = None) -> TimelineConfig:
    m = run.method
    return TimelineConfig(reflex_time_s=m.reflex_time, step_time_s=m.step_time,
                          post_step_time_s=m.effective_post_step_time, h_pst=m.h_pst,
                          reaction=reaction or m.reaction)


def successive_limb(obs) -> tuple[str, str]:
    """(limb, reaction) of a successive support change (see the module docstring)."""
    feet = [lb for lb in obs.sole_in_contact if lb in OTHER_FOOT]
    lifted = [lb for lb in feet if not obs.sole_in_contact[lb]]
    if lifted:
        return lifted[0], "contact_addition"
    return min(feet, key=lambda lb: obs.sole_wrench_world[lb][2]), "contact_change"


def run_recovery(run: ResolvedRun, *, stop_early: bool = False) -> RecoveryResult:
    """Simulate one run (see the module docstring). ``stop_early`` ends at the full stop."""
    wall0 = time.perf_counter()
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    env = run.environment()
    push = run.scenario.push
    t_i, t_b = push.onset, push.onset + push.duration
    t_br = t_i + run.method.reflex_time
    period = run.method.controller_period
    n_sub = steps_per_period(period, run.plant.time_step)
    ctrl = WholeBodyController(model, vh.sole_frames, controller_params(run),
                               JointLimits(vh.lower_rad, vh.upper_rad, vh.effort_Nm))
    log = RunLog(tuple(vh.sole_frames))
    s = {"recovered": False, "fall_reason": None, "support_change": False, "limb": None,
         "P": None, "touchdown_position": None, "com_after_push": None,
         "com_vel_after_push": None, "t_BR": t_br, "t_E": None, "final_com": None,
         "time_to_stop_s": None, "offline_time_s": 0.0}
    plans: list[dict] = []
    watch = _StopWatch()
    limb, reaction = run.method.limb, run.method.reaction
    next_plan_s: float | None = t_br
    swing_limb: str | None = None
    landed_at: float | None = None
    n_changes = 0
    with PyBulletPlant(env, vh, time_step_s=run.plant.time_step) as plant:
        plant.set_push(PushSpec(push.link, tuple(push.force), push.onset, push.duration))
        obs = plant.observe()
        try:
            while True:
                t = obs.time_s
                if obs.fallen:
                    s["fall_reason"] = f"fall at t={t:.2f} s: {obs.fall_reason}"
                    break
                if s["com_after_push"] is None and t >= t_b - 1e-9:
                    s["com_after_push"] = obs.com_world.tolist()
                    s["com_vel_after_push"] = obs.com_velocity_world.tolist()
                if next_plan_s is not None and t >= next_plan_s - 1e-9:
                    next_plan_s = None
                    if n_changes > 0:
                        limb, reaction = successive_limb(obs)
                    off = _offline(t, obs, ctrl, env, limb, timeline_config(run, reaction),
                                   vh.mass_kg)
                    s["offline_time_s"] += off.wall_time_s
                    plans.append(_plan_record(t, limb, off))
                    if off.infeasible_reason is not None:
                        s["fall_reason"] = off.infeasible_reason
                        break
                    if off.command is not None:
                        n_changes += 1
                        ctrl.set_command(off.command)
                        swing_limb, landed_at = off.command.limb, None
                        if n_changes == 1:
                            s.update(support_change=True, limb=swing_limb,
                                     P=list(off.command.target_position_world),
                                     t_E=t + off.command.step_time_s)
                out = ctrl.step(t, obs.q, obs.v, obs.sole_in_contact)
                if swing_limb is not None and landed_at is None and t > t_br + 1e-9 \
                        and swing_limb in out.contacts:
                    landed_at = t
                    pos = out.terms.frames[vh.sole_frames[swing_limb]].position_world
                    if n_changes == 1:
                        s["touchdown_position"] = pos.tolist()
                    if n_changes < MAX_SUPPORT_CHANGES:
                        next_plan_s = t + run.method.effective_post_step_time
                _, e_kcom, e_kint = kinetic_energies(out.terms, obs.v)
                log.append(obs, e_kcom, e_kint, out.tau)
                armed = t >= t_b - 1e-9 and (swing_limb is None or landed_at is not None)
                since = watch.update(t, float(np.linalg.norm(obs.com_velocity_world)), armed)
                if since is not None and s["time_to_stop_s"] is None:
                    s["time_to_stop_s"] = since - t_i
                    next_plan_s = None  # stopped: no successive support change needed
                    if stop_early:
                        break
                if t >= run.scenario.duration - 1e-9:
                    break
                plant.step(out.tau, n_sub)
                obs = plant.observe()
        except ControllerQPFailed as exc:
            s["fall_reason"] = f"controller QP failed: {exc}"
        except PlantDiverged as exc:
            s["fall_reason"] = f"plant diverged: {exc}"
    s["final_com"] = obs.com_world.tolist()
    s["recovered"] = s["fall_reason"] is None and s["time_to_stop_s"] is not None
    if s["fall_reason"] is None and not s["recovered"]:
        s["fall_reason"] = (f"no full stop within {run.scenario.duration} s "
                            f"(COM speed {np.linalg.norm(obs.com_velocity_world):.3f} m/s)")
    wall = time.perf_counter() - wall0
    s["wall_time_s"] = wall
    s["real_time_factor"] = obs.time_s / wall if wall > 0 else None
    return RecoveryResult(s, log.frame(), plans)


def _offline(t: float, obs, ctrl: WholeBodyController, env, limb: str,
             config: TimelineConfig, mass_kg: float) -> OfflineResult:
    terms = ctrl.dynamics.compute(obs.q, obs.v)
    poses = {lb: (terms.frames[f].position_world, terms.frames[f].rotation_world)
             for lb, f in ctrl.sole_frames.items()}
    contacts = current_contacts(poses, obs.sole_in_contact, env.contact_patches(), mass_kg)
    return plan_at_t_br(t, obs.com_world, obs.com_velocity_world, contacts, env, limb,
                        config, mass_kg)


def _plan_record(t: float, limb: str, off: OfflineResult) -> dict:
    rec = {"t_s": t, "limb": limb, "wall_time_s": off.wall_time_s,
           "infeasible_reason": off.infeasible_reason}
    if off.plan is not None:
        rec.update(off.plan.to_json())
        rec["t_offset_s"] = t - off.plan.t_BR  # plan times are relative to its own t_I
    return rec
