"""Models for the whole-body controller tests: the VH when available, else a stand-in.

The stand-in is Pinocchio's sample humanoid with sole frames added below the leg
effectors, world-aligned at the neutral posture, standing with the soles on z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

SOLE_FRAMES = {"left_foot": "left_sole", "right_foot": "right_sole"}


@dataclass
class TestModel:
    model: pin.Model
    sole_frames: dict[str, str]
    q_standing: np.ndarray
    is_vh: bool

    __test__ = False


def sample_humanoid() -> TestModel:
    model = pin.buildSampleModelHumanoid()
    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    for frame, body in (("left_sole", "lleg_effector_body"), ("right_sole", "rleg_effector_body")):
        fid = model.getFrameId(body)
        oMb = data.oMf[fid]
        target = pin.SE3(np.eye(3), oMb.translation + np.array([0.0, 0.0, -0.05]))
        f = model.frames[fid]
        model.addFrame(pin.Frame(frame, f.parentJoint, fid,
                                 f.placement * oMb.inverse() * target, pin.FrameType.OP_FRAME))
    model.effortLimit[6:] = 300.0
    data = model.createData()
    pin.framesForwardKinematics(model, data, q0)
    z = data.oMf[model.getFrameId("left_sole")].translation[2]
    q0[2] -= z
    return TestModel(model, dict(SOLE_FRAMES), q0, False)


def vh_or_sample() -> TestModel:
    try:
        from pushrec_cosim.model.pinocchio_model import load_pinocchio, standing_configuration
        from pushrec_cosim.model.vh import build_vh
    except ImportError:
        return sample_humanoid()
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    q0 = standing_configuration(model, vh)
    model.lowerPositionLimit[7:] = vh.lower_rad
    model.upperPositionLimit[7:] = vh.upper_rad
    model.effortLimit[6:] = vh.effort_Nm
    return TestModel(model, dict(vh.sole_frames), np.asarray(q0, dtype=float), True)
