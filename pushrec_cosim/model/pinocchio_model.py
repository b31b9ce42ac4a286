"""The VH as a Pinocchio model with a free-flyer root.

Conventions (Pinocchio): ``q = (p_base_world (3), quat_base_xyzw (4), joints (39))``,
``v = (v_base_local (3), omega_base_local (3), joint rates (39))``: the root twist is
expressed in the base (``pelvis``) frame, linear part first. The ``pelvis`` frame is at
the pelvis COM with world-parallel axes when standing. Fixed links (the soles) are
merged into their parent body and appear as frames (``left_sole``, ``right_sole``). The
palm frames (``left_palm``, ``right_palm``,
:func:`pushrec_cosim.model.hand.palm_frame_in_hand_link`) are added here as operational
frames on the hand bodies (they have no URDF link).

PyBullet correspondence (checked in ``tests/model/test_vh_pinocchio_pybullet.py``):

* joint order: PyBullet's revolute joints, in joint-index order, are ``vh.joint_names``
  (its fixed ``*_sole_joint`` entries sit in between); map by name with
  :func:`pushrec_cosim.model.vh.joint_index_map` all the same;
* base: the pelvis inertial frame is the pelvis link frame, so PyBullet's base pose
  (reported at the base COM) *is* the free-flyer pose;
* velocities: ``getBaseVelocity`` is world-frame; Pinocchio's base twist is
  ``(R^T v_world, R^T omega_world)``;
* ``calculateMassMatrix(body, joint_angles)`` (flags=0) is 45 x 45 in the order
  ``(omega_base_local, v_base_local, joint rates)``: angular block *first*. It equals
  ``crba`` with the two base blocks swapped (``idx = [3, 4, 5, 0, 1, 2, 6, ..., 44]``).
  ``flags=1`` returns a 46 x 46 matrix in another convention: do not use it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pinocchio as pin

from pushrec_cosim.errors import ModelError
from pushrec_cosim.model.vh import VirtualHuman, build_vh


def load_pinocchio(vh: VirtualHuman | None = None) -> tuple[pin.Model, pin.Data]:
    """A fresh ``(model, data)`` of the VH (free-flyer root, 39 revolute joints).

    The URDF is parsed once per process and VH; each call returns a copy of that model
    (a caller may change its copy's limits).

    Raises:
        ModelError: Pinocchio's joint order differs from ``vh.joint_names``.
    """
    vh = vh or build_vh()
    model = pin.Model(_parsed(vh.urdf(), vh.joint_names, tuple(vh.sole_frames.values())))
    return model, model.createData()


@lru_cache(maxsize=4)
def _parsed(urdf: str, joint_names: tuple[str, ...], sole_frames: tuple[str, ...]
            ) -> pin.Model:
    """The model of a URDF text, checked against the VH's joints and soles (not to change)."""
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    names = tuple(model.names[2:])   # [0] universe, [1] root_joint
    if names != tuple(joint_names):
        raise ModelError("Pinocchio's joint order differs from VirtualHuman.joint_names; "
                         "regenerate both from the same pushrec_cosim version")
    for frame in sole_frames:
        if not model.existFrame(frame):
            raise ModelError(f"sole frame {frame!r} missing from the Pinocchio model")
    _add_palm_frames(model)
    return model


def _add_palm_frames(model: pin.Model) -> None:
    from pushrec_cosim.model.hand import HANDS, hand_link, palm_frame_in_hand_link, palm_frame_name

    for hand in HANDS:
        body = model.frames[model.getFrameId(hand_link(hand))]
        rot, origin = palm_frame_in_hand_link(hand)
        model.addFrame(pin.Frame(palm_frame_name(hand), body.parentJoint, model.getFrameId(
            hand_link(hand)), body.placement * pin.SE3(rot, origin), pin.FrameType.OP_FRAME))


def standing_configuration(model: pin.Model, vh: VirtualHuman | None = None) -> np.ndarray:
    """Standing ``q`` (nq,): pelvis at the standing pose, every joint angle zero."""
    vh = vh or build_vh()
    q = pin.neutral(model)
    q[:3] = vh.standing_base_position_m
    q[3:7] = vh.standing_base_quaternion_xyzw
    return q


def joint_slice(model: pin.Model) -> slice:
    """Slice of the 39 joint angles in ``q`` (and of the joint rates in ``v``: 6 + ...)."""
    return slice(7, model.nq)


def collision_geometry(model: pin.Model, vh: VirtualHuman | None = None) -> pin.GeometryModel:
    """The VH's collision shapes (the URDF's, as the plant's) on ``model``'s frames."""
    vh = vh or build_vh()
    return pin.buildGeomFromUrdfString(model, vh.urdf(), pin.GeometryType.COLLISION)
