"""The whole-body controller: (q, v, contact state, support-change command) -> tau.

One call of :meth:`WholeBodyController.step` per control period: dynamics from Pinocchio,
the QP of :mod:`pushrec_cosim.wbc.qp` built and solved, the joint torques returned (to be
zero-order held by the plant over the period).

Contact switch. An established contact is a sole reported in contact by the plant, with
the surface it lies on (the ground by default, the command's target surface after a
touch-down). For the limb of a :class:`SupportChangeCommand`:

* at lift-off (``time >= lift_off_s``) its contact is released (no force, no
  zero-acceleration constraint) and the swing tracking task is on (``s = 1``), from the
  sole pose at that instant to the target, for ``step_time_s``;
* once the sole has been seen out of contact (or the step time is over), the first
  contact reported by the plant after ``touchdown_min_phase`` of the step time is the
  touch-down: the new contact is added on the target
  surface and tracking stops (``s = 0``). If the step time ends before touch-down the task
  keeps tracking the target pose until the plant reports the contact.

There is no COM or posture reference: minimising the kinetic energy alone brings the VH
to a stop (the paper's point).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.errors import ControllerInputError
from pushrec_cosim.wbc.contacts import ContactSurface
from pushrec_cosim.wbc.dynamics import DynamicsComputer, DynamicsTerms
from pushrec_cosim.wbc.qp import (
    DEFAULT_SOLVER,
    JointLimits,
    QPResult,
    QPSolver,
    QPWeights,
    SwingTask,
    build_qp,
)
from pushrec_cosim.wbc.swing import PDGains, SwingTrajectory, desired_acceleration, target_rotation

__all__ = ["ControllerInputError", "ControllerParams", "ControlOutput", "SupportChangeCommand",
           "WholeBodyController"]


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of the whole-body controller (study ``[method]`` keys in brackets).

    Attributes:
        period_s: control period, s [controller_period].
        w_v, w_omega: weights of E_KCOM and E_KINT [w_v, w_omega].
        w_t: swing tracking weight, J/(m/s^2)^2.
        rotation_weight: weight of rotation vs translation tracking errors, m^2.
        gains: PD gains of eq. (6).
        clearance_m: mid-swing raise of the swing sole, m.
        mu: friction coefficient of the initial contacts.
        solver: ``"daqp"`` (the default where installed, else ``"proxsuite"``),
            ``"proxsuite"`` or ``"clarabel"``.
        reg_vdot, reg_force: QP regularisation (see :class:`QPWeights`).
        accel_cap: cap of joint-limit acceleration bounds, rad/s^2.
        touchdown_min_phase: a contact of the swing sole reported before this fraction of
            the step time (a toe or heel strike while swinging) is not a touch-down yet.
        midpoint_tracking: evaluate the PD law (6) at the middle of the control period
            (desired state at t + period/2, current state extrapolated), which compensates
            half of the zero-order-hold delay.
        touchdown_depth_m: the swing target is this far below P along the surface normal,
            so that the sole presses on the surface at the end of the step time (a target
            exactly on the surface leaves the sole hovering a fraction of a millimetre).
    """

    period_s: float = 0.01
    w_v: float = 1.0
    w_omega: float = 1.0
    w_t: float = 1.0
    rotation_weight: float = 1.0
    gains: PDGains = PDGains()
    clearance_m: float = 0.05
    mu: float = 0.8
    solver: str = DEFAULT_SOLVER
    reg_vdot: float = 1e-6
    reg_force: float = 1e-10
    accel_cap: float = 200.0
    touchdown_min_phase: float = 0.8
    midpoint_tracking: bool = True
    touchdown_depth_m: float = 0.005

    def weights(self) -> QPWeights:
        return QPWeights(w_v=self.w_v, w_omega=self.w_omega, w_t=self.w_t,
                         rotation_weight=self.rotation_weight, reg_vdot=self.reg_vdot,
                         reg_force=self.reg_force)


@dataclass(frozen=True)
class SupportChangeCommand:
    """A contact change decided by the planner.

    Attributes:
        limb: the limb changing contact (``"left_foot"``...).
        target_position_world: P, the sole origin at touch-down, m, world.
        target_normal_world: unit normal of the target surface.
        lift_off_s: t_BR, s; step_time_s: t_E - t_BR, s.
        mu: friction coefficient of the target surface.
    """

    limb: str
    target_position_world: tuple[float, float, float]
    target_normal_world: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lift_off_s: float = 0.1
    step_time_s: float = 0.2
    mu: float = 0.8


@dataclass(frozen=True)
class ControlOutput:
    """Output of one control step: torques (nv - 6,) N m, the QP result, the dynamics,
    the established contacts and whether the swing task was active, timing (s)."""

    tau: np.ndarray
    result: QPResult
    terms: DynamicsTerms
    contacts: tuple[str, ...]
    tracking: bool
    step_time_s: float


class WholeBodyController:
    """Kinetic-energy whole-body controller.

    Args:
        model: Pinocchio model with a free-flyer root (Pinocchio q/v conventions).
        sole_frames: limb -> sole frame name, e.g. ``{"left_foot": "left_sole", ...}``.
        params: controller parameters.
        limits: joint and torque limits; by default from the model (``lowerPositionLimit``,
            ``upperPositionLimit``, ``effortLimit``).
    """

    def __init__(self, model: pin.Model, sole_frames: Mapping[str, str],
                 params: ControllerParams | None = None, limits: JointLimits | None = None
                 ) -> None:
        self.model = model
        self.params = params or ControllerParams()
        self.sole_frames = dict(sorted(sole_frames.items()))
        if model.nq - 7 != model.nv - 6:
            raise ControllerInputError("the controller supports a free flyer plus 1-dof "
                                       "joints only (nq - 7 == nv - 6)")
        self.dynamics = DynamicsComputer(model, list(self.sole_frames.values()))
        if limits is None:
            limits = JointLimits(q_min=np.array(model.lowerPositionLimit[7:]),
                                 q_max=np.array(model.upperPositionLimit[7:]),
                                 tau_max=np.array(model.effortLimit[6:]),
                                 accel_cap=self.params.accel_cap)
        self.limits = limits
        self.solver = QPSolver(self.params.solver)
        self.reset()

    def reset(self) -> None:
        """Forget the command, the swing and the contact surfaces."""
        surf = ContactSurface(mu=self.params.mu)
        self.surfaces: dict[str, ContactSurface] = {k: surf for k in self.sole_frames}
        self.command: SupportChangeCommand | None = None
        self.trajectory: SwingTrajectory | None = None
        self._airborne_seen = False
        self._landed = False
        self.solver.reset()

    def set_command(self, command: SupportChangeCommand | None) -> None:
        """Set (or clear) the support-change command."""
        if command is not None and command.limb not in self.sole_frames:
            raise ControllerInputError(
                f"support change limb {command.limb!r} has no sole frame; use one of "
                f"{sorted(self.sole_frames)}")
        self.command = command
        self.trajectory = None
        self._airborne_seen = False
        self._landed = False

    def _contact_set(self, time_s: float, in_contact: Mapping[str, bool],
                     terms: DynamicsTerms) -> tuple[dict, SwingTask | None]:
        unknown = sorted(set(in_contact) - set(self.sole_frames))
        if unknown:
            raise ControllerInputError(
                f"contact state names limbs {unknown} that the model has no sole frame for; "
                f"the model's limbs are {sorted(self.sole_frames)}")
        established = {k for k, c in in_contact.items() if bool(c)}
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
            contact_now = limb in established
            if not contact_now:
                self._airborne_seen = True
            tr = self.trajectory
            phase = (time_s - tr.lift_off_s) / tr.duration_s
            if contact_now and (phase >= self.params.touchdown_min_phase - 1e-9) and (
                    self._airborne_seen or phase >= 1.0 - 1e-9):
                self._landed = True
                self.surfaces[limb] = ContactSurface(tuple(cmd.target_normal_world), cmd.mu)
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
        contacts = {k: (self.sole_frames[k], self.surfaces[k])
                    for k in self.sole_frames if k in established}
        return contacts, swing

    def step(self, time_s: float, q: np.ndarray, v: np.ndarray,
             in_contact: Mapping[str, bool]) -> ControlOutput:
        """One control step; returns the torques to hold over ``params.period_s``.

        Raises:
            ControllerInputError: NaN/inf or wrongly sized ``q``/``v``, unknown limbs.
            ControllerQPFailed: the QP is infeasible or the solver failed.
        """
        t0 = time.perf_counter()
        try:
            terms = self.dynamics.compute(q, v)
        except ValueError as exc:
            raise ControllerInputError(f"t={time_s:.3f} s: {exc}") from exc
        contacts, swing = self._contact_set(time_s, in_contact, terms)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        problem = build_qp(terms, v, q[7:], time_s=time_s, dt=self.params.period_s,
                           contacts=contacts, limits=self.limits,
                           weights=self.params.weights(), swing=swing)
        t1 = time.perf_counter()
        result = self.solver.solve(problem, build_time_s=t1 - t0)
        return ControlOutput(tau=result.tau, result=result, terms=terms,
                             contacts=tuple(contacts), tracking=swing is not None,
                             step_time_s=time.perf_counter() - t0)
