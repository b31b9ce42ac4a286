"""The planner and controller units of a run (paper Fig. 5), as the FMUs expose them.

At every communication point t (one controller period apart):

1. :class:`PlannerUnit` reads the plant's outputs at t and the controller's outputs of the
   previous step, and decides (at t_BR, and later for successive support changes) the
   support-change command;
2. :class:`ControllerUnit` reads the plant's outputs at t and the planner's command, and
   returns the joint torques to hold until t + period;
3. the plant integrates to t + period.

The sequence and its decisions are the step protocol's (:mod:`.protocol`), run in process
on these units or through the Planner and Controller FMUs, which wrap them. Nothing here
imports pybullet or FMI code.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import pinocchio as pin

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.config.settings import AUTO_LIMB, FEET
from pushrec_cosim.model.hand import HANDS, contact_frames, palm_frame_name
from pushrec_cosim.model.pinocchio_model import collision_geometry, load_pinocchio
from pushrec_cosim.model.vh import VirtualHuman
from pushrec_cosim.recovery.offline import (
    OfflineResult,
    current_contacts,
    effective_sole_local,
    plan_at_t_br,
)
from pushrec_cosim.simple_model.fall_indicator import solve_fall_indicator
from pushrec_cosim.simple_model.timeline import TimelineConfig
from pushrec_cosim.wbc import (
    ControllerParams,
    SupportChangeCommand,
    WholeBodyController,
    kinetic_energies,
)


@dataclass(frozen=True)
class ControllerOutput:
    """What the controller gives back each step (also the Controller FMU's outputs)."""

    tau: np.ndarray  # (39,) N m, held until the next step
    established: frozenset[str]  # limbs whose contact the QP treats as established
    e_kcom_J: float
    e_kint_J: float
    sole_positions_world: dict[str, np.ndarray]
    #: what the QP of this step gave up (:data:`QP_FLAGS` bits; 0: the hard problem held)
    qp_flags: int = 0


#: Bits of :attr:`ControllerOutput.qp_flags`: the joint-limit bounds used slack; the hard QP
#: was infeasible and its relaxed form (:mod:`pushrec_cosim.wbc.qp.relax`) gave up the
#: COP margin, the minimum normal force or the contact acceleration.
QP_FLAGS = {"joint_limit_slack": 1, "relaxed": 2, "cop_margin_N": 4,
            "min_normal_force_N": 8, "contact_acceleration": 16}


def qp_flags(joint_limit_slack: dict, relaxed: bool, relaxation: dict) -> int:
    """The :data:`QP_FLAGS` bits of one step's QP result."""
    bits = QP_FLAGS["joint_limit_slack"] if joint_limit_slack else 0
    if relaxed:
        bits |= QP_FLAGS["relaxed"]
    for key in relaxation:
        bits |= QP_FLAGS.get(key, 0)
    return bits


def qp_flag_names(bits: int) -> list[str]:
    """The names of the :data:`QP_FLAGS` set in ``bits``."""
    return [name for name, bit in QP_FLAGS.items() if bits & bit]


class ControllerUnit:
    """The whole-body controller behind the unit interface (command changes by id)."""

    def __init__(self, run: ResolvedRun, vh: VirtualHuman) -> None:
        model, _ = load_pinocchio(vh)
        self.sole_frames = dict(vh.sole_frames)
        params = ControllerParams.from_run(run)
        self.controller = WholeBodyController(
            model, vh.sole_frames, params,
            replace(params.joint_limits(vh.lower_rad, vh.upper_rad, vh.effort_Nm),
                    muscle_max_speed=run.plant.muscle_max_speed,   # the plant's muscles
                    muscle_curvature=run.plant.muscle_curvature),
            palm_frames={h: palm_frame_name(h) for h in HANDS},
            geometry=collision_geometry(model, vh))
        self._command_id = 0

    def step(self, t: float, q: np.ndarray, v: np.ndarray, in_contact: dict[str, bool],
             command: SupportChangeCommand | None, command_id: int) -> ControllerOutput:
        """The torques for [t, t + period) from the state at ``t`` (s).

        ``q``, ``v``: Pinocchio order; ``in_contact``: the plant's sole contacts; ``command``
        is handed to the controller only when ``command_id`` differs from the last one.
        """
        if command_id != self._command_id:
            self._command_id = command_id
            self.controller.set_command(command)
        out = self.controller.step(t, q, v, in_contact)
        _, e_kcom, e_kint = kinetic_energies(out.terms, np.asarray(v, dtype=float),
                                             total=False)
        soles = {lb: out.terms.frames[f].position_world.copy()
                 for lb, f in self.sole_frames.items()}
        r = out.result
        flags = qp_flags(r.joint_limit_slack, out.relaxed, r.relaxation)
        return ControllerOutput(out.tau, frozenset(out.contacts), e_kcom, e_kint, soles, flags)


@dataclass
class PlannerOutput:
    """The planner's state after a step (also the Planner FMU's outputs)."""

    command: SupportChangeCommand | None = None
    command_id: int = 0  # increases with every new command
    infeasible_reason: str | None = None
    touchdown_position: np.ndarray | None = None  # of the first support change
    touchdown_time_s: float | None = None
    swing_limb: str | None = None
    landed: bool = False
    offline_time_s: float = 0.0


class PlannerUnit:
    """The recovery timeline on the whole-body model (Section III-B).

    At t_BR the simple model is initialised from the plant (COM state; soles in contact at
    their poses from forward kinematics of q; each sole reduced by the controller's COP
    margin, :func:`~pushrec_cosim.recovery.offline.effective_sole_local`, and every
    friction coefficient by its friction margin, for the current and the new contacts
    alike); a support change becomes a command. When
    the VH is not stopped one post-step time after touch-down, a successive support change
    is planned: a foot off the ground is added (contact addition), else the foot with the
    smaller normal force changes contact (the paper's "body applying minimum contact
    force"; with ``limb = "auto"`` each foot's change is planned and the limb choice picks
    one). Only the plan at t_BR ends a run as infeasible: a successive plan without P is
    recorded and the watch goes on, up to ``method.max_failed_plans``. ``stopped`` (from
    the run monitor) cancels pending successive changes.

    Hands (issue 18): with ``method.limb = "auto"`` a hand with a surface in reach is a
    candidate too; a hand the controller has established is a contact of the simple model
    (the palm at its frame's pose, :func:`~pushrec_cosim.recovery.offline.current_contacts`).

    Re-planning from the measured state: while no step is under way (the plan at t_BR or
    after a touch-down said "no step", or a step has touched down), the fall indicator
    runs on the measured state every ``method.replan_period``; when it says "fall" a
    support change is planned from that state (the paper's successive support change,
    Section II-B), up to ``method.max_steps`` commanded steps in all; a foot then off the
    ground is added, as after a step.
    """

    def __init__(self, run: ResolvedRun, vh: VirtualHuman) -> None:
        self.run = run
        self.env = run.environment()
        self.mass_kg = vh.mass_kg
        # the contact frames: the soles', and the palms' (a hand counts once the controller
        # has established it)
        self.sole_frames = contact_frames(vh.sole_frames)
        self.model, self.data = load_pinocchio(vh)
        self.frame_ids = {lb: self.model.getFrameId(f) for lb, f in self.sole_frames.items()}
        # the simple model plans with the soles and friction the controller can use (its
        # COP and friction margins)
        settings = run.method.controller
        self.sole_local = effective_sole_local(settings.cop_margin_m)
        self.friction_fraction = settings.friction_fraction
        self.t_br = run.scenario.push.onset + run.method.reflex_time
        self.next_plan_s: float | None = self.t_br
        self.next_watch_s: float | None = None  # the fall indicator on the measured state
        self.n_changes = 0
        self.n_failed = 0  # successive plans that found no P
        self.out = PlannerOutput()
        self.plans: list[dict] = []
        self._released = False  # the swing limb was seen not established since its command
        self._landed_at = -np.inf  # s, the last touch-down
        from pushrec_cosim.simple_model.api import warm_up

        warm_up()  # the solvers' imports, before the run rather than in its first plan

    def sole_poses(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """(position m, rotation matrix) of each limb's sole frame, world, at ``q``."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return {lb: (self.data.oMf[i].translation.copy(), self.data.oMf[i].rotation.copy())
                for lb, i in self.frame_ids.items()}

    def step(self, t: float, q: np.ndarray, com: np.ndarray, com_vel: np.ndarray,
             in_contact: dict[str, bool], sole_fz: dict[str, float],
             established: frozenset[str], stopped: bool) -> PlannerOutput:
        """The planner's state after ``t`` (s): plans at t_BR and for successive changes.

        ``q``: Pinocchio order; ``com`` (m), ``com_vel`` (m/s): world; ``in_contact`` and
        ``sole_fz`` (N): the plant's soles; ``established``: the contacts the controller
        treated as established at the previous step (a touch-down is the swing limb
        established again after its release); ``stopped``: the run monitor's full stop.
        The returned object is the unit's own, updated in place.
        """
        o = self.out
        if stopped:
            self.next_plan_s = self.next_watch_s = None
        if o.swing_limb is not None and not o.landed and o.swing_limb not in established:
            self._released = True  # the controller has let the swing limb go
        # the hands the controller has established are contacts of the simple model too;
        # a foot it held as established one period ago still supports (a light sole at the
        # controller's minimum normal force flickers in and out of the plant's contact:
        # the plan at t_BR must not depend on which side of the flicker t_BR falls)
        in_contact = {lb: bool(c) or (lb in FEET and lb in established)
                      for lb, c in in_contact.items() if lb in FEET or lb in established}
        if o.swing_limb is not None and not o.landed and self._released \
                and o.swing_limb in established:
            o.landed = True
            self._landed_at = t
            if self.n_changes == 1:
                o.touchdown_position = self.sole_poses(q)[o.swing_limb][0]
                o.touchdown_time_s = t
            if self.n_changes < self.run.method.max_steps and not stopped:
                self.next_plan_s = t + self.run.method.effective_post_step_time
                if self.run.method.replan_period > 0:  # and watch the landing meanwhile
                    self.next_watch_s = t + self.run.method.replan_period
        if self.next_plan_s is None or t < self.next_plan_s - 1e-9:
            if self.next_watch_s is None or t < self.next_watch_s - 1e-9 \
                    or self._bouncing(t, in_contact) \
                    or not self._falling(t, q, com, com_vel, in_contact):
                return o
        self.next_plan_s = self.next_watch_s = None
        lifted = [lb for lb in FEET if lb in in_contact and not in_contact[lb]]
        if self.n_changes == 0 and not (lifted and self.plans):
            limb, reaction = self.run.method.limb, self.run.method.reaction
        else:  # after a step, or re-planning with a foot off the ground: add that foot
            limb, reaction = self._successive_limb(in_contact, sole_fz,
                                                   self.run.method.limb)
        contacts = self._contacts(q, in_contact)
        off = plan_at_t_br(t, np.asarray(com, dtype=float), np.asarray(com_vel, dtype=float),
                           contacts, self.env, limb, TimelineConfig.from_run(self.run, reaction),
                           self.mass_kg, self.sole_local, self.friction_fraction,
                           self.run.method.controller.swing_leg_clearance_m, hands=True)
        o.offline_time_s += off.wall_time_s
        first = not self.plans
        self.plans.append(_plan_record(t, limb, off))
        if off.infeasible_reason is not None and first:
            o.infeasible_reason = off.infeasible_reason  # no plan at t_BR: the run ends
        elif off.infeasible_reason is not None:
            # a successive change found no P: the body goes on braking on its contacts
            # (the plant, not the simple model, says whether it stops) and the measured
            # state is watched again for a later change, up to max_failed_plans of them
            self.n_failed += 1
            if self.run.method.replan_period > 0 \
                    and self.n_failed < self.run.method.max_failed_plans:
                self.next_watch_s = t + self.run.method.replan_period
        elif off.command is not None:
            self.n_changes += 1
            o.command, o.command_id = off.command, o.command_id + 1
            o.swing_limb, o.landed = off.command.limb, False
            self._released = False
        elif self.n_changes < self.run.method.max_steps and self.run.method.replan_period > 0:
            self.next_watch_s = t + self.run.method.replan_period  # "no step": keep watching
        return o

    def _contacts(self, q: np.ndarray, in_contact: dict[str, bool]) -> list:
        """The simple model's contacts: the soles in contact at their poses at ``q``."""
        return current_contacts(self.sole_poses(q), in_contact, self.env.contact_patches(),
                                self.mass_kg, self.sole_local, self.friction_fraction,
                                self.run.method.controller.cop_margin_m)

    def _bouncing(self, t: float, in_contact: dict[str, bool]) -> bool:
        """Whether the limb that landed last is off its surface again (an impact bounce).

        Within a post-step time of its touch-down the watch then waits for it to come back
        rather than plan a change for a support the body is about to regain.
        """
        o = self.out
        return (o.landed and o.swing_limb is not None
                and not in_contact.get(o.swing_limb, False)
                and t < self._landed_at + self.run.method.effective_post_step_time - 1e-9)

    def _falling(self, t: float, q: np.ndarray, com: np.ndarray, com_vel: np.ndarray,
                 in_contact: dict[str, bool]) -> bool:
        """The fall indicator on the measured state at ``t`` says "fall" (else: watch on)."""
        self.next_watch_s = t + self.run.method.replan_period
        contacts = self._contacts(q, in_contact)
        if not contacts:
            return True  # airborne: the plan says why it cannot recover
        t0 = time.perf_counter()
        fi = solve_fall_indicator(contacts, self.mass_kg, np.asarray(com, dtype=float),
                                  np.asarray(com_vel, dtype=float),
                                  TimelineConfig.from_run(self.run).fall_indicator)
        self.out.offline_time_s += time.perf_counter() - t0
        return bool(fi.support_change)

    @staticmethod
    def _successive_limb(in_contact: dict[str, bool], sole_fz: dict[str, float],
                         first_limb: str
                         ) -> tuple[str, Literal["contact_change", "contact_addition"]]:
        """The limb and reaction of a successive support change.

        A foot off the ground is added. Else, when the run chose its first limb
        automatically, each foot's change is planned and the limb choice picks one; with a
        stated first limb, the foot with the smaller normal force changes contact (the
        paper's "body applying minimum contact force").
        """
        feet = [lb for lb in FEET if lb in in_contact]
        lifted = [lb for lb in feet if not in_contact[lb]]
        if lifted:
            return lifted[0], "contact_addition"
        if first_limb == AUTO_LIMB:
            return AUTO_LIMB, "contact_change"
        return min(feet, key=lambda lb: sole_fz[lb]), "contact_change"


def _plan_record(t: float, limb: str, off: OfflineResult) -> dict:
    """What the planner decided at t, deterministic, so that it can live in the run's summary.

    Wall times are left out: they are in the run's measured ``offline_time_s``.
    """
    rec = {"t_s": t, "limb": limb, "infeasible_reason": off.infeasible_reason,
           "limb_choice": off.limb_choice}
    if off.plan is not None:
        plan = off.plan.to_json()
        plan.pop("timings", None)
        plan.get("fall_indicator", {}).pop("solve_time_s", None)
        rec.update(plan, limb_choice=off.limb_choice)
        rec["t_offset_s"] = t - off.plan.t_BR  # plan times are relative to its own t_I
    return rec
