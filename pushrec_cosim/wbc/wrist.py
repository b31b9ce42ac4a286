"""The hands' wrists in the controller: tracked in a hand's swing, bent while a palm holds.

A palm lands flat only with the wrist flexed towards the surface: during the hand's swing
the wrist flexion follows a minimum-jerk path from its lift-off angle to
:data:`~pushrec_cosim.model.hand.WRIST_FLEXION_TARGET_DEG` (one more tracking row, weighed
like a rotation), with a faster joint-speed bound; while the palm holds, the joint limits
keep it bent at least :data:`~pushrec_cosim.model.hand.WRIST_FLEXION_MIN_DEG`, so that
the forearm's rim stays off the surface (why that angle: :mod:`pushrec_cosim.model.hand`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import replace

import numpy as np
import pinocchio as pin

from pushrec_cosim.model import hand as hand_model
from pushrec_cosim.wbc.qp import JointLimits, SwingTask
from pushrec_cosim.wbc.swing import PDGains, SwingTrajectory, staggered

__all__ = ["HandWrists"]


class HandWrists:
    """The wrist flexions of the hands that may make a contact.

    Args:
        model: Pinocchio model with a free-flyer root.
        limits: the controller's joint limits (the hands' variants derive from them).
        hands: the hands with a palm frame.
    """

    def __init__(self, model: pin.Model, limits: JointLimits, hands: Iterable[str]) -> None:
        #: hand -> its wrist flexion's actuated joint index (``idx_v - 6``)
        self.index = {h: model.joints[model.getJointId(hand_model.wrist_flexion_joint(h))]
                      .idx_v - 6 for h in hands}
        self._held = {h: _bent(limits, k) for h, k in self.index.items()}
        self._swing = {h: _fast(limits, k) for h, k in self.index.items()}
        self._start: float | None = None   # the swinging hand's wrist at lift-off, rad

    def reset(self) -> None:
        """A new swing: forget the lift-off angle."""
        self._start = None

    def limits_now(self, default: JointLimits, contacts: Mapping[str, object],
                   swing: SwingTask | None, swing_limb: str | None) -> JointLimits:
        """This step's joint limits: a swinging hand's wrist faster, a held one's bent."""
        if swing is not None and swing.joint is not None and swing_limb is not None:
            return self._swing[swing_limb]
        for hand, limits in self._held.items():
            if hand in contacts:
                return limits
        return default

    def task(self, swing: SwingTask, hand: str, trajectory: SwingTrajectory, gains: PDGains,
             t: float, q: np.ndarray, v: np.ndarray) -> SwingTask:
        """``swing`` with the hand's wrist flexion tracked to its target at time ``t``.

        Minimum jerk from the lift-off angle over the first
        :data:`~pushrec_cosim.model.hand.WRIST_BEND_PHASE` of the step, PD-corrected with
        the rotation gains.
        """
        k = self.index[hand]
        if self._start is None:
            self._start = float(q[7 + k])
        d = np.radians(hand_model.WRIST_FLEXION_TARGET_DEG) - self._start
        T = trajectory.duration_s
        sig, dsig, ddsig = staggered(min(max((t - trajectory.lift_off_s) / T, 0.0), 1.0),
                                     hand_model.WRIST_BEND_PHASE, lead=True)
        a = (ddsig * d / T**2 + gains.kp_rot * (self._start + sig * d - q[7 + k])
             + gains.kd_rot * (dsig * d / T - v[6 + k]))
        return replace(swing, joint=k, joint_a_des=float(a))


def _bent(limits: JointLimits, k: int) -> JointLimits:
    q_min = limits.q_min.copy()
    q_min[k] = min(max(q_min[k], np.radians(hand_model.WRIST_FLEXION_MIN_DEG)), limits.q_max[k])
    return replace(limits, q_min=q_min)


def _fast(limits: JointLimits, k: int) -> JointLimits:
    vmax = np.broadcast_to(np.asarray(limits.velocity_max, float), limits.q_min.shape).copy()
    vmax[k] = max(vmax[k], hand_model.WRIST_SWING_SPEED_MAX_RAD_S)
    return replace(limits, velocity_max=vmax)
