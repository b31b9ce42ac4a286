"""A test helper, not the product controller: joint PD around a posture plus gravity torques.

Feed-forward only: the sole wrenches that hold the VH statically at ``q_ref`` (minimum norm
solution of the 6 floating-base rows of g(q_ref) = J^T F) are computed once, and the joint
torques are g_a(q_ref) - J_a^T F plus a PD shaped by the joint-space inertia M_aa(q_ref):
tau = M_eff (omega^2 e - 2 zeta omega de) with M_eff = ((M^-1)_aa)^-1, the inertia the
joint torques see with a free base. Scalar gains per joint, or M_aa, are unstable at 1 kHz:
coupled modes (clavicle-shoulder, free base) are up to ~90x lighter than M_aa suggests.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class GravityCompensatingPD:
    def __init__(self, model: pin.Model, q_ref: np.ndarray, omega: float = 30.0,
                 zeta: float = 1.0, soles: tuple[str, ...] = ("left_sole", "right_sole")):
        """``omega``: closed-loop bandwidth per joint, rad/s (critically damped for zeta=1),
        so light wrists stay stable at 1 kHz."""
        data = model.createData()
        self.q_ref = q_ref[7:].copy()
        m = pin.crba(model, data, q_ref)
        m = np.triu(m) + np.triu(m, 1).T
        m_eff = np.linalg.inv(np.linalg.inv(m)[6:, 6:])
        self.kp, self.kd = omega**2 * m_eff, 2 * zeta * omega * m_eff
        g = pin.computeGeneralizedGravity(model, data, q_ref)
        pin.computeJointJacobians(model, data, q_ref)
        pin.updateFramePlacements(model, data)
        jac = np.vstack([pin.getFrameJacobian(model, data, model.getFrameId(f),
                                              pin.LOCAL_WORLD_ALIGNED) for f in soles])
        wrench = np.linalg.lstsq(jac[:, :6].T, g[:6], rcond=None)[0]
        self.tau_ff = (g - jac.T @ wrench)[6:]

    def __call__(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.tau_ff + self.kp @ (self.q_ref - q[7:]) - self.kd @ v[6:]
