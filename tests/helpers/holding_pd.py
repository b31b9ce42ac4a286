"""A test helper, not the product controller: joint PD around a posture plus gravity torques.

The gravity torques are Pinocchio's generalized gravity with the measured sole wrenches
removed (J^T F), so the legs carry the weight the soles actually feel.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class GravityCompensatingPD:
    def __init__(self, model: pin.Model, q_ref: np.ndarray, kp: float = 600.0, kd: float = 40.0):
        self.model, self.data = model, model.createData()
        self.q_ref = q_ref[7:].copy()
        self.kp, self.kd = kp, kd
        self.frames = {"left_foot": model.getFrameId("left_sole"),
                       "right_foot": model.getFrameId("right_sole")}

    def __call__(self, q: np.ndarray, v: np.ndarray, sole_wrench_world: dict) -> np.ndarray:
        m, d = self.model, self.data
        g = pin.computeGeneralizedGravity(m, d, q)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        for limb, fid in self.frames.items():
            j = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            g = g - j.T @ sole_wrench_world[limb]
        return g[6:] + self.kp * (self.q_ref - q[7:]) - self.kd * v[6:]
