"""The whole-body controller: (q, v, contact state, support-change command) -> tau.

One call of :meth:`WholeBodyController.step` per control period: dynamics from Pinocchio,
the QP of :mod:`pushrec_cosim.wbc.qp` built and solved, the joint torques returned (to be
zero-order held by the plant over the period). The paper's cost minimises the kinetic
energy; a COM reference only on the stance after a step (the low-weight COM-centring task,
:func:`.com_task.com_centring`), a posture reference only when asked for
(:meth:`WholeBodyController._posture`, off by default).

Contact switch. An established contact is a sole reported in contact by the plant, on its
surface (the ground, or the command's target surface after a touch-down), or a foot
established at the previous step that has risen less than ``contact_release_gap_m``
(:mod:`pushrec_cosim.wbc.contact_hold`). For the limb of
a :class:`SupportChangeCommand`: at lift-off (``time >= lift_off_s``) its contact is
released and the swing tracking task is on (``s = 1``) for ``step_time_s``, from the sole
pose at that instant to the target; the first contact reported after
``touchdown_min_phase`` of the step time (once the sole has been seen out of contact) is
the touch-down: the new contact is added and tracking stops (``s = 0``). If the step time
ends first, the task keeps tracking the target until the plant reports the contact.

Hands (``palm_frames``): a limb like a foot (palm corner pyramids), established only after
its own command's touch-down; its wrist is tracked in the swing, bounded while it holds
(:mod:`pushrec_cosim.wbc.wrist`).

Departures from the paper's QP (Section III-A), all in :class:`ControllerParams`: COP,
friction and minimum-force margins, a contact velocity gain, an energy horizon of two
periods, soft joint limits with a joint-speed damper, a relaxed QP when the QP is
infeasible, the post-step COM centring, the contact hold, the arm-body clearance
(:mod:`pushrec_cosim.wbc.clearance`), a swinging hand's approach damper
(:mod:`pushrec_cosim.wbc.approach`); why each, and what the closed loop does without it:
``docs/deviations.md`` and ``docs/controller.md``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.constants import PAPER_MU
from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import ControllerInputError, ControllerQPFailed
from pushrec_cosim.model.hand import HANDS
from pushrec_cosim.wbc.approach import ApproachParams, approach_rows
from pushrec_cosim.wbc.brace_clearance import BraceClearance, BraceClearanceParams
from pushrec_cosim.wbc.clearance import ArmClearance, ClearanceParams, ClearanceRows
from pushrec_cosim.wbc.com_task import com_centring, com_vertical
from pushrec_cosim.wbc.contact_hold import ContactHold
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.dynamics import DynamicsComputer, DynamicsTerms
from pushrec_cosim.wbc.qp import (
    JointLimits,
    PostureTask,
    QPRelaxation,
    QPResult,
    QPSolver,
    QPWeights,
    SwingTask,
    build_qp,
    build_relaxed_qp,
)
from pushrec_cosim.wbc.swing import (
    NO_OBSTACLE,
    PDGains,
    StanceKeepOut,
    SwingTrajectory,
    around_stance,
    desired_acceleration,
    over_obstacle,
    stance_keep_out,
    target_rotation,
)
from pushrec_cosim.wbc.wrist import HandWrists

__all__ = ["ControllerInputError", "ControllerParams", "ControlOutput", "SupportChangeCommand",
           "WholeBodyController"]


@dataclass(frozen=True)
class ControllerParams:
    """Whole-body controller parameters (why each departs from the paper: docs/controller.md).

    The study's ``[method]`` period, weights and gains, and every ``[method.controller]``
    setting under the same name (units and meaning:
    :class:`pushrec_cosim.config.settings.ControllerSettings`; :meth:`from_run` maps a
    resolved run), plus:

    Attributes:
        period_s: control period, s [controller_period].
        gains: PD gains of eq. (6) [method.gains].
        mu: friction coefficient of the initial contacts (the environment's, in a run).
        swing_leg_clearance_m: None: straight swing paths only.
        energy_horizon_s: None: the control period.
        relaxation: penalties of the relaxed QP solved when the QP is infeasible.
        hand_approach: the swinging palm's approach damper (:mod:`.approach`).
        brace_clearance: the body's damper against a braced surface (:mod:`.brace_clearance`).
    """

    period_s: float = D.CONTROLLER_PERIOD_S
    w_v: float = D.W_V
    w_omega: float = D.W_OMEGA
    w_t: float = D.W_T
    rotation_weight: float = D.ROTATION_WEIGHT_M2
    gains: PDGains = PDGains()
    clearance_m: float = D.SWING_CLEARANCE_M
    swing_leg_clearance_m: float | None = D.SWING_LEG_CLEARANCE_M
    mu: float = PAPER_MU
    friction_fraction: float = D.FRICTION_FRACTION
    solver: str = D.QP_SOLVER
    reg_vdot: float = D.REG_VDOT
    reg_force: float = D.REG_FORCE_J_N2
    accel_cap: float = D.JOINT_ACCEL_CAP_RAD_S2
    joint_limit_horizon_steps: int = D.JOINT_LIMIT_HORIZON_STEPS
    soft_accel_threshold: float = D.JOINT_SOFT_ACCEL_THRESHOLD_RAD_S2
    joint_slack_weight: float = D.JOINT_SLACK_WEIGHT
    braking_accel: float = D.JOINT_BRAKING_ACCEL_RAD_S2
    joint_speed_max: float = D.JOINT_SPEED_MAX_RAD_S
    joint_speed_horizon_s: float = D.JOINT_SPEED_HORIZON_S
    touchdown_min_phase: float = D.TOUCHDOWN_MIN_PHASE
    midpoint_tracking: bool = D.MIDPOINT_TRACKING
    com_centring_weight: float = D.COM_CENTRING_WEIGHT
    com_centring_kp: float = D.COM_CENTRING_KP_1_S2
    com_centring_kd: float = D.COM_CENTRING_KD_1_S
    com_vertical_weight: float = D.COM_VERTICAL_WEIGHT
    com_vertical_kd: float = D.COM_VERTICAL_KD_1_S
    posture_weight: float = D.POSTURE_WEIGHT
    posture_rate: float = D.POSTURE_RATE_1_S
    touchdown_depth_m: float = D.TOUCHDOWN_DEPTH_M
    cop_margin_m: float = D.COP_MARGIN_M
    contact_velocity_gain: float = D.CONTACT_VELOCITY_GAIN_1_S
    energy_horizon_s: float | None = D.ENERGY_HORIZON_S
    min_normal_force_N: float = D.MIN_NORMAL_FORCE_N
    contact_release_gap_m: float = D.CONTACT_RELEASE_GAP_M
    arm_clearance_m: float = D.ARM_CLEARANCE_INFLUENCE_M
    arm_clearance_safety_m: float = D.ARM_CLEARANCE_SAFETY_M
    arm_clearance_time_s: float = D.ARM_CLEARANCE_TIME_S
    arm_clearance_lookahead_s: float = D.ARM_CLEARANCE_LOOKAHEAD_S
    arm_clearance_weight: float = D.ARM_CLEARANCE_WEIGHT
    relaxation: QPRelaxation = QPRelaxation()
    hand_approach: ApproachParams = ApproachParams()
    brace_clearance: BraceClearanceParams = BraceClearanceParams()

    @classmethod
    def from_run(cls, run: ResolvedRun) -> ControllerParams:
        """The parameters of a resolved run.

        ``[method]`` weights, period and gains, and every ``[method.controller]`` setting.
        """
        m, c = run.method, run.method.controller
        return cls(
            mu=run.environment().start_surface_mu(), period_s=m.controller_period,
            w_v=m.w_v, w_omega=m.w_omega, w_t=m.w_t,
            gains=PDGains(**m.gains.model_dump()), rotation_weight=c.rotation_weight,
            clearance_m=c.clearance_m, friction_fraction=c.friction_fraction,
            swing_leg_clearance_m=c.swing_leg_clearance_m,
            solver=c.solver, reg_vdot=c.reg_vdot, reg_force=c.reg_force,
            accel_cap=c.accel_cap, joint_limit_horizon_steps=c.joint_limit_horizon_steps,
            soft_accel_threshold=c.soft_accel_threshold,
            joint_slack_weight=c.joint_slack_weight, braking_accel=c.braking_accel,
            joint_speed_max=c.joint_speed_max, joint_speed_horizon_s=c.joint_speed_horizon_s,
            touchdown_min_phase=c.touchdown_min_phase,
            midpoint_tracking=c.midpoint_tracking, touchdown_depth_m=c.touchdown_depth_m,
            com_centring_weight=c.com_centring_weight, com_centring_kp=c.com_centring_kp,
            com_centring_kd=c.com_centring_kd, com_vertical_weight=c.com_vertical_weight,
            com_vertical_kd=c.com_vertical_kd, posture_weight=c.posture_weight,
            posture_rate=c.posture_rate,
            cop_margin_m=c.cop_margin_m, contact_velocity_gain=c.contact_velocity_gain,
            energy_horizon_s=c.energy_horizon_s, min_normal_force_N=c.min_normal_force_N,
            contact_release_gap_m=c.contact_release_gap_m,
            arm_clearance_m=c.arm_clearance_m,
            arm_clearance_safety_m=c.arm_clearance_safety_m,
            arm_clearance_time_s=c.arm_clearance_time_s,
            arm_clearance_lookahead_s=c.arm_clearance_lookahead_s,
            arm_clearance_weight=c.arm_clearance_weight,
            hand_approach=ApproachParams(touch_speed_m_s=c.hand_touch_speed,
                                         time_s=c.hand_approach_time_s,
                                         weight=c.hand_approach_weight),
            brace_clearance=BraceClearanceParams(influence_m=c.brace_clearance_m,
                                                 safety_m=c.brace_clearance_safety_m,
                                                 time_s=c.brace_clearance_time_s,
                                                 weight=c.brace_clearance_weight),
            relaxation=QPRelaxation(
                joint_limit_weight=c.relax_joint_limit_weight, cop_weight=c.relax_cop_weight,
                min_force_weight=c.relax_min_force_weight,
                accel_weight=c.relax_accel_weight,
                rotation_length_m=c.relax_rotation_length_m,
                quad_weight=c.relax_quad_weight))

    def joint_limits(self, q_min: np.ndarray, q_max: np.ndarray, tau_max: np.ndarray
                     ) -> JointLimits:
        """The QP's joint limits: position and torque bounds (rad, N m).

        With these parameters' acceleration cap, horizon, slacks, barrier and velocity
        damper.
        """
        return JointLimits(q_min=np.asarray(q_min, dtype=float),
                           q_max=np.asarray(q_max, dtype=float),
                           tau_max=np.asarray(tau_max, dtype=float), accel_cap=self.accel_cap,
                           horizon_steps=self.joint_limit_horizon_steps,
                           soft_accel_threshold=self.soft_accel_threshold,
                           slack_weight=self.joint_slack_weight,
                           braking_accel=self.braking_accel,
                           velocity_max=self.joint_speed_max,
                           velocity_horizon_s=self.joint_speed_horizon_s)

    def weights(self) -> QPWeights:
        """The QP's cost weights of these parameters."""
        return QPWeights(w_v=self.w_v, w_omega=self.w_omega, w_t=self.w_t,
                         rotation_weight=self.rotation_weight, reg_vdot=self.reg_vdot,
                         reg_force=self.reg_force, energy_horizon_s=self.energy_horizon_s)


def _subtree_joints(model: pin.Model, joint: str) -> np.ndarray:
    """Actuated indices (``idx_v - 6``) of ``joint`` and every joint after it in the tree."""
    if not model.existJointName(joint):
        return np.zeros(0, dtype=int)
    sub = model.subtrees[model.getJointId(joint)]
    return np.array([model.joints[j].idx_v - 6 for j in sub], dtype=int)



@dataclass(frozen=True)
class SupportChangeCommand:
    """A contact change decided by the planner.

    Attributes:
        limb: the limb changing contact (``"left_foot"``...).
        target_position_world: P, the sole origin at touch-down, m, world.
        target_normal_world: unit normal of the target surface.
        lift_off_s: t_BR, s; step_time_s: t_E - t_BR, s.
        mu: friction coefficient of the target surface.
        over_z_m: the swing sole must stay above this height (m, world) over the part
            ``[over_from, over_to]`` of its horizontal travel (obstacles on the way, from
            the planner; :data:`NO_OBSTACLE` when there is none).
    """

    limb: str
    target_position_world: tuple[float, float, float]
    target_normal_world: tuple[float, float, float]
    lift_off_s: float
    step_time_s: float
    mu: float
    over_z_m: float = NO_OBSTACLE
    over_from: float = 0.0
    over_to: float = 1.0


@dataclass(frozen=True)
class ControlOutput:
    """Output of one control step.

    Torques (nv - 6,) N m, the QP result, the dynamics, the established contacts and
    whether the swing task was active, timing (s).
    """

    tau: np.ndarray
    result: QPResult
    terms: DynamicsTerms
    contacts: tuple[str, ...]
    tracking: bool
    step_time_s: float
    relaxed: bool = False  # the hard QP was infeasible: this is the relaxed problem's answer


class WholeBodyController:
    """Kinetic-energy whole-body controller.

    Args:
        model: Pinocchio model with a free-flyer root (Pinocchio q/v conventions).
        sole_frames: limb -> sole frame name, e.g. ``{"left_foot": "left_sole", ...}``.
        params: controller parameters.
        palm_frames: hand -> palm frame name (``{"right_hand": "right_palm"}``): the hands
            that may make a contact (none by default).
        limits: joint and torque limits; by default from the model (``lowerPositionLimit``,
            ``upperPositionLimit``, ``effortLimit``).
    """

    def __init__(self, model: pin.Model, sole_frames: Mapping[str, str],
                 params: ControllerParams | None = None, limits: JointLimits | None = None,
                 palm_frames: Mapping[str, str] | None = None,
                 geometry: pin.GeometryModel | None = None) -> None:
        self.model = model
        self.params = params or ControllerParams()
        self.feet = tuple(sorted(sole_frames))
        #: limb -> contact frame, the soles' and the palms'
        self.sole_frames = dict(sorted({**sole_frames, **(palm_frames or {})}.items()))
        if model.nq - 7 != model.nv - 6:
            raise ControllerInputError("the controller supports a free flyer plus 1-dof "
                                       "joints only (nq - 7 == nv - 6)")
        self.dynamics = DynamicsComputer(model, list(self.sole_frames.values()))
        if limits is None:
            limits = self.params.joint_limits(model.lowerPositionLimit[7:],
                                              model.upperPositionLimit[7:],
                                              model.effortLimit[6:])
        self.limits = limits
        self.wrists = HandWrists(model, limits, sorted(palm_frames or {}))
        self.hold = ContactHold(self.params.contact_release_gap_m,
                                {k: self.sole_frames[k] for k in self.feet})
        #: actuated joints of the rest-posture task (all but the legs) and each hand's arm
        legs = np.zeros(model.nv - 6, dtype=bool)
        for side in ("left", "right"):
            legs[_subtree_joints(model, f"{side}_hip_flexion")] = True
        self._upper_body = ~legs
        self._arm_joints = {h: _subtree_joints(model, f"{side}_clavicle_elevation")
                            for h, side in HANDS.items()}
        self.solver = QPSolver(self.params.solver)
        #: the arm-body clearance rows (None without a collision geometry or when off)
        p = self.params
        self.clearance = (ArmClearance(model, geometry, ClearanceParams(
            influence_m=p.arm_clearance_m, safety_m=p.arm_clearance_safety_m,
            time_s=p.arm_clearance_time_s, weight=p.arm_clearance_weight,
            lookahead_s=p.arm_clearance_lookahead_s))
            if geometry is not None and self.params.arm_clearance_m > 0.0 else None)
        #: the brace clearance (None without a collision geometry, palms or links)
        self.brace = (BraceClearance(model, geometry, p.brace_clearance)
                      if geometry is not None and palm_frames and p.brace_clearance.links
                      else None)
        self._weights_of: tuple[ControllerParams, QPWeights] | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the command, the swing and the contact surfaces."""
        surf = SupportSurface(mu=self.params.friction_fraction * self.params.mu,
                              cop_margin_m=self.params.cop_margin_m)
        self.surfaces: dict[str, SupportSurface] = dict.fromkeys(self.feet, surf)
        self.command: SupportChangeCommand | None = None
        self.trajectory: SwingTrajectory | None = None
        self._airborne_seen = False
        self._landed = False
        self._q_rest: np.ndarray | None = None  # the rest posture: the first step's joints
        self.hold.reset()
        self.wrists.reset()
        self.solver.reset()
        #: steps solved, steps whose joint-limit bounds used slack, largest slack
        #: (rad/s^2), steps solved in the relaxed form (the normal QP infeasible), and of
        #: those the steps that gave up the COP margin, the minimum normal force, the
        #: contact acceleration (keys of QPResult.relaxation)
        self.stats = {"steps": 0, "steps_with_slack": 0, "max_slack": 0.0,
                      "relaxed_steps": 0, "relaxed_cop_margin_N": 0,
                      "relaxed_min_normal_force_N": 0, "relaxed_contact_acceleration": 0}

    def set_command(self, command: SupportChangeCommand | None) -> None:
        """Set (or clear) the support-change command."""
        if command is not None and command.limb not in self.sole_frames:
            raise ControllerInputError(
                f"support change limb {command.limb!r} has no sole frame; use one of "
                f"{sorted(self.sole_frames)}")
        self.command = command
        self.trajectory = None
        self.wrists.reset()
        self._airborne_seen = False
        self._landed = False

    def _contact_set(self, time_s: float, in_contact: Mapping[str, bool],
                     terms: DynamicsTerms, q: np.ndarray, v: np.ndarray
                     ) -> tuple[dict, SwingTask | None]:
        unknown = sorted(set(in_contact) - set(self.sole_frames))
        if unknown:
            raise ControllerInputError(
                f"contact state names limbs {unknown} that the model has no sole frame for; "
                f"the model's limbs are {sorted(self.sole_frames)}")
        # a limb counts once its surface is known: the feet from the start, a hand from
        # the touch-down of its command
        established = {k for k, c in in_contact.items() if bool(c) and k in self.surfaces}
        self.hold.hold(established, terms, self.surfaces)
        swing = None
        cmd = self.command
        if cmd is not None and time_s >= cmd.lift_off_s - 1e-9 and not self._landed:
            limb, frame = cmd.limb, self.sole_frames[cmd.limb]
            fs = terms.frames[frame]
            if self.trajectory is None:
                self.trajectory = SwingTrajectory(
                    start_position=fs.position_world.copy(),
                    start_rotation=fs.rotation_world.copy(),
                    target_position=np.asarray(cmd.target_position_world, dtype=float)
                    - self.params.touchdown_depth_m * np.asarray(cmd.target_normal_world),
                    target_rotation=target_rotation(np.asarray(cmd.target_normal_world),
                                                    fs.rotation_world),
                    lift_off_s=cmd.lift_off_s, duration_s=cmd.step_time_s,
                    clearance_m=self.params.clearance_m)
                if limb not in self.feet:   # a hand: raised off the surface, not up
                    from pushrec_cosim.model.hand import SWING_CLEARANCE_M

                    self.trajectory = replace(
                        self.trajectory, clearance_m=SWING_CLEARANCE_M,
                        raise_direction=np.asarray(cmd.target_normal_world, dtype=float))
                if cmd.over_z_m > NO_OBSTACLE:
                    self.trajectory = over_obstacle(self.trajectory, cmd.over_z_m,
                                                    cmd.over_from, cmd.over_to)
                elif limb in self.feet:
                    self.trajectory = around_stance(self.trajectory,
                                                    self._keep_out(limb, established, terms))
            contact_now = bool(in_contact.get(limb, False))
            if not contact_now:
                self._airborne_seen = True
            tr = self.trajectory
            phase = (time_s - tr.lift_off_s) / tr.duration_s
            # a foot touches down after touchdown_min_phase of the step (not while it scuffs
            # off), a hand at its first touch once it has left where it was
            min_phase = self.params.touchdown_min_phase if limb in self.feet else 0.0
            if contact_now and (phase >= min_phase - 1e-9) and (
                    self._airborne_seen or phase >= 1.0 - 1e-9):
                self._landed = True
                nx, ny, nz = cmd.target_normal_world
                self.surfaces[limb] = SupportSurface(
                    (nx, ny, nz), self.params.friction_fraction * cmd.mu,
                    self.params.cop_margin_m, "sole" if limb in self.feet else "palm")
                established.add(limb)
            else:
                established.discard(limb)
                # The torques are held over the period: aim at the middle of it (desired
                # state at t + dt/2 against the current state extrapolated to t + dt/2).
                h = 0.5 * self.params.period_s if self.params.midpoint_tracking else 0.0
                sample = self.trajectory.sample(time_s + h)
                p_pred = fs.position_world + h * fs.twist_world[:3]
                R_pred = pin.exp3(h * fs.twist_world[3:]) @ fs.rotation_world
                a_des = desired_acceleration(sample, p_pred, R_pred, fs.twist_world,
                                             self.params.gains)
                swing = SwingTask(frame=frame, a_des=a_des)
                if limb in self.wrists.index:
                    swing = self.wrists.task(swing, limb, self.trajectory, self.params.gains,
                                             time_s + h, q, v)
        self.hold.remember(established)
        contacts = {k: (self.sole_frames[k], self.surfaces[k])
                    for k in self.sole_frames if k in established}
        return contacts, swing

    def _frames_now(self, in_contact: Mapping[str, bool]) -> list[str]:
        """The contact frames this step reads.

        The soles, and a hand's palm while it is the command's limb or holds (its surface
        known and in contact).
        """
        cmd = self.command
        return [frame for limb, frame in self.sole_frames.items()
                if limb in self.feet or (cmd is not None and cmd.limb == limb)
                or (limb in self.surfaces and bool(in_contact.get(limb, False)))]

    def _posture(self, terms: DynamicsTerms, contacts: Mapping[str, object],
                 swing: SwingTask | None, q: np.ndarray, v: np.ndarray) -> PostureTask | None:
        """The upper body's rest-posture task (None: off).

        Trunk, neck and arms towards the joints of the first control step: the kinetic
        energy of each joint alone, ``posture_weight / 2 M_jj (v_j + h_E vdot_j - r_j)^2``,
        measured against a slow return ``r = posture_rate (q_rest - q)`` instead of rest.
        Its damping is E_KINT's (the same horizon), so it does not soften the paper's
        braking; it only shifts the speed the minimiser aims at, by a fraction, towards the
        rest posture. The legs are the contacts' and the swing's; an arm whose hand holds
        or swings is the hand's.
        """
        p = self.params
        if p.posture_weight <= 0.0:
            return None
        if self._q_rest is None:
            self._q_rest = q[7:].copy()
        mask = self._upper_body.copy()
        for hand, joints in self._arm_joints.items():
            if hand in contacts or (swing is not None and self.command is not None
                                    and self.command.limb == hand):
                mask[joints] = False
        he = self._weights().energy_horizon(p.period_s)
        w = np.where(mask, 0.5 * p.posture_weight * he * he * np.diag(terms.M)[6:], 0.0)
        a_des = (p.posture_rate * (self._q_rest - q[7:]) - v[6:]) / he
        return PostureTask(a_des=a_des, weight=w)

    def _hand_approach(self, rows: ClearanceRows | None, swing: SwingTask | None,
                       terms: DynamicsTerms) -> ClearanceRows | None:
        """``rows`` and, while a hand swings, its palm's approach damper (:mod:`.approach`)."""
        cmd = self.command
        if swing is None or cmd is None or cmd.limb in self.feet:
            return rows
        extra = approach_rows(terms.frames[self.sole_frames[cmd.limb]],
                              np.asarray(cmd.target_position_world, dtype=float),
                              np.asarray(cmd.target_normal_world, dtype=float),
                              self.params.period_s, self.params.hand_approach)
        return extra if rows is None else rows.joined(extra)

    def _brace_clearance(self, rows: ClearanceRows | None, q: np.ndarray, v: np.ndarray
                         ) -> ClearanceRows | None:
        """``rows`` and, while a hand's command holds, the brace clearance's rows.

        The body's damper against the plane of the hand's target (:mod:`.brace_clearance`).
        """
        cmd = self.command
        if self.brace is None or cmd is None or cmd.limb in self.feet:
            return rows
        extra = self.brace.rows(q, v, self.params.period_s, cmd.target_position_world,
                                cmd.target_normal_world)
        if extra is None:
            return rows
        return extra if rows is None else rows.joined(extra)

    def _keep_out(self, limb: str, established: set[str], terms: DynamicsTerms
                  ) -> StanceKeepOut | None:
        """The keep-out box of the stance sole nearest the swing sole (None: no rule)."""
        c = self.params.swing_leg_clearance_m
        others = [k for k in sorted(established) if k != limb and k in self.feet]
        if c is None or not others:
            return None
        start = terms.frames[self.sole_frames[limb]].position_world
        k = min(others, key=lambda k: float(np.linalg.norm(
            terms.frames[self.sole_frames[k]].position_world[:2] - start[:2])))
        fs = terms.frames[self.sole_frames[k]]
        return stance_keep_out(fs.position_world, fs.rotation_world, c)

    def _weights(self) -> QPWeights:
        """The QP weights of ``self.params``, made once per parameter object."""
        cached = self._weights_of
        if cached is None or cached[0] is not self.params:
            cached = (self.params, self.params.weights())
            self._weights_of = cached
        return cached[1]

    def step(self, time_s: float, q: np.ndarray, v: np.ndarray,
             in_contact: Mapping[str, bool]) -> ControlOutput:
        """One control step; returns the torques to hold over ``params.period_s``.

        Raises:
            ControllerInputError: NaN/inf or wrongly sized ``q``/``v``, unknown limbs.
            ControllerQPFailed: the QP is infeasible or the solver failed.
        """
        t0 = time.perf_counter()
        try:
            terms = self.dynamics.compute(q, v, self._frames_now(in_contact))
        except ValueError as exc:
            raise ControllerInputError(f"t={time_s:.3f} s: {exc}") from exc
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        contacts, swing = self._contact_set(time_s, in_contact, terms, q, v)

        weights = self._weights()
        com_task = com_vertical(self.params, terms, contacts,
                                None if swing is not None
                                else com_centring(self.params, terms, contacts, self._landed))
        posture_task = self._posture(terms, contacts, swing, q, v)
        limits = self.wrists.limits_now(self.limits, contacts, swing,
                                        None if self.command is None else self.command.limb)
        clearance = (None if self.clearance is None else
                     self.clearance.rows(q, v, self.params.period_s))
        clearance = self._hand_approach(clearance, swing, terms)
        clearance = self._brace_clearance(clearance, q, v)
        problem = build_qp(terms, v, q[7:], time_s=time_s, dt=self.params.period_s,
                           contacts=contacts, limits=limits, weights=weights,
                           swing=swing, contact_velocity_gain=self.params.contact_velocity_gain,
                           min_normal_force_N=self.params.min_normal_force_N,
                           com_task=com_task, posture_task=posture_task,
                           clearance=clearance)
        t1 = time.perf_counter()
        self.stats["steps"] += 1
        relaxed_now = False
        try:
            result = self.solver.solve(problem, build_time_s=t1 - t0)
        except ControllerQPFailed as exc:
            # The relaxed problem (pushrec_cosim.wbc.qp.relax): dynamics, torque bounds and
            # friction cones hard; joint limits, COP margin, minimum normal force and the
            # contact accelerations soft, in that order. It always has a solution: a
            # failure here is a solver failure or a broken state.
            relaxed = build_relaxed_qp(
                terms, v, q[7:], time_s=time_s, dt=self.params.period_s, contacts=contacts,
                limits=limits, weights=weights, swing=swing,
                contact_velocity_gain=self.params.contact_velocity_gain,
                min_normal_force_N=self.params.min_normal_force_N,
                relaxation=self.params.relaxation, posture_task=posture_task,
                clearance=clearance)
            self.stats["relaxed_steps"] += 1
            relaxed_now = True
            try:
                result = self.solver.solve(relaxed, build_time_s=time.perf_counter() - t0)
            except ControllerQPFailed as exc2:
                raise ControllerQPFailed(
                    f"the whole-body QP was infeasible ({exc.reason}) and its relaxed form "
                    f"failed too: {exc2.args[0]}", time_s=None, reason=exc2.reason) from exc2
            for key in result.relaxation:
                self.stats[f"relaxed_{key}"] += 1
        if result.joint_limit_slack:
            self.stats["steps_with_slack"] += 1
            self.stats["max_slack"] = max(self.stats["max_slack"],
                                          max(result.joint_limit_slack.values()))
        return ControlOutput(tau=result.tau, result=result, terms=terms,
                             contacts=tuple(contacts), tracking=swing is not None,
                             step_time_s=time.perf_counter() - t0, relaxed=relaxed_now)
