"""The hand as a contact limb: palm patch, reach set from the shoulder (issue 18).

From the VH's anthropometry (:mod:`.anthropometry`, de Leva 1996, scaled to 1.46 m) and
its collision geometry (:mod:`.body_geometry`), world frame of the paper, m:
:func:`palm_rectangle_local` (the palm without the fingers, 0.080 x 0.0723 m),
:func:`arm_reach_m` (shoulder joint centre to the palm centre's axis point, straight arm,
0.498 m: no configuration reaches farther), :func:`shoulder_offset_from_com_m` (held
during the step as the hip's is for a foot), :func:`palm_frame_in_hand_link` (the
``left_palm`` / ``right_palm`` Pinocchio frames: z out of the surface into the hand, as a
sole frame's) and :data:`HAND_F_MAX_BODY_WEIGHT_FRACTION` (half the body weight, an
engineering bound, the planner's only). Why each, and which face of the hand box is the
palm: docs/model.md (the hand as a contact limb) and docs/deviations.md rows 34-40.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import body_geometry as bg

#: The hands that can make a contact, and the side of the body each is on.
HANDS = {"left_hand": "left", "right_hand": "right"}
#: Palm centre from the wrist joint centre along the hand's axis, m (half WJC-MET3).
PALM_CENTRE_FROM_WRIST_M = 0.5 * anth.segment_length_m("hand")
#: Palm centre's axis point above the palm surface, m (half the hand's thickness).
PALM_OFFSET_M = 0.5 * bg.HAND_THICKNESS_M
#: Maximal normal force of a hand contact, fraction of m g (module docstring).
HAND_F_MAX_BODY_WEIGHT_FRACTION = 0.5
#: While a hand holds a contact its wrist flexion is kept at least this far bent (deg; the
#: joint's range is -70 to 80). A flat palm with a straighter wrist puts
#: the forearm's collision cylinder (radius 0.035 m, against the hand box's 0.015 m
#: half-thickness) on the surface first: the rim clears the palm's plane only with the
#: hand at about 58 deg or more to the forearm.
WRIST_FLEXION_MIN_DEG = 60.0
#: ... and tracked to this during the swing, deg, with a minimum-jerk law over this first
#: fraction of the step time (the wrist is bent before the palm nears the surface).
WRIST_FLEXION_TARGET_DEG = 70.0
WRIST_BEND_PHASE = 0.35
#: The swinging hand's wrist may turn this fast (rad/s; every joint's damper is at 15).
WRIST_SWING_SPEED_MAX_RAD_S = 30.0
#: The palm's mid-swing raise off the target surface, along its normal, m (a foot's is up):
#: none. With 0.10 m the palm, pulled back against the body's motion towards the wall, ran
#: ahead of its reference and the forearm met the wall (docs/deviations.md).
SWING_CLEARANCE_M = 0.0
#: A hand is offered the patches whose normal has a z component at least this: walls
#: (0), tops (1), sides of rails; not ceilings or undersides.
HAND_MIN_NORMAL_Z = -0.1


def max_rise_m() -> float:
    """Height cap of the palm centre above the shoulder, m (negative: below it).

    The straight arm abducted to the shoulder abduction's upper limit (60 deg,
    :data:`~pushrec_cosim.model.joint_limits.ARM`, also the plant's stop): the palm no
    higher than ``-reach cos(60 deg)`` = -0.249 m, so that the side of a wall is reached
    with an arm the shoulder can hold (without it the support change, whose cost is
    horizontal, leaves the height free and put the palm above the head).
    """
    from pushrec_cosim.model.joint_limits import ARM

    upper = next(j.upper_deg for j in ARM if j.name == "shoulder_abduction")
    return -arm_reach_m() * math.cos(math.radians(upper))


def palm_frame_name(hand: str) -> str:
    """The Pinocchio frame of the hand's palm (module docstring)."""
    return f"{_side(hand)}_palm"


def contact_frames(sole_frames: dict[str, str]) -> dict[str, str]:
    """Every limb's contact frame: the soles' (``sole_frames``) and the palms'."""
    return {**sole_frames, **{h: palm_frame_name(h) for h in HANDS}}


def hand_link(hand: str) -> str:
    """The URDF link carrying the hand's collision box."""
    return f"{_side(hand)}_hand"


def palm_frame_in_hand_link(hand: str) -> tuple[np.ndarray, np.ndarray]:
    """(rotation (3, 3), origin (3,) m) of the palm frame in the hand link's frame.

    The hand link frame sits at the wrist joint centre, the box along its -z, the thickness
    along its x (:data:`~pushrec_cosim.model.body_geometry.HAND_THICKNESS_M`). The palm is
    the face on the lateral side (link +x for the right hand, -x for the left); its frame's
    z points into the hand, x along the link's y (the width).
    """
    s = 1.0 if _side(hand) == "right" else -1.0
    z = np.array([-s, 0.0, 0.0])
    x = np.array([0.0, 1.0, 0.0])
    rot = np.column_stack([x, np.cross(z, x), z])
    origin = np.array([s * 0.5 * bg.HAND_THICKNESS_M, 0.0, -PALM_CENTRE_FROM_WRIST_M])
    return rot, origin


def wrist_flexion_joint(hand: str) -> str:
    """The joint :data:`WRIST_FLEXION_MIN_DEG` bounds."""
    return f"{_side(hand)}_wrist_flexion"


def palm_rectangle_local() -> np.ndarray:
    """(4, 2) palm corners about the palm centre in the contact frame, counter-clockwise, m."""
    w = 0.5 * bg.HAND_WIDTH_M
    half = 0.5 * anth.segment_length_m("hand")
    return np.array([[-w, -half], [w, -half], [w, half], [-w, half]])


def arm_reach_m() -> float:
    """Largest shoulder-joint-centre to palm-centre (axis point) distance, m (module doc)."""
    return (anth.segment_length_m("upper_arm") + anth.segment_length_m("forearm")
            + PALM_CENTRE_FROM_WRIST_M)


def shoulder_joint_link(hand: str) -> str:
    """The URDF link whose origin is the hand's shoulder joint centre."""
    return f"{_side(hand)}_shoulder_flexion_link"


@functools.cache
def _shoulder_offsets() -> dict[str, tuple[float, float, float]]:
    from pushrec_cosim.model.urdf_builder import build_tree
    from pushrec_cosim.model.vh import build_vh

    tree, com = build_tree(), build_vh().com_position_world_m
    out = {}
    for hand in HANDS:
        x, y, z = (float(v) for v in tree.link(shoulder_joint_link(hand)).origin_world - com)
        out[hand] = (x, y, z)
    return out


def shoulder_offset_from_com_m(hand: str) -> tuple[float, float, float]:
    """Shoulder joint centre minus the whole-body COM, standing, world axes, m."""
    _side(hand)
    return _shoulder_offsets()[hand]


def _side(hand: str) -> str:
    if hand not in HANDS:
        raise ValueError(f"unknown hand {hand!r}: use one of {', '.join(HANDS)}")
    return HANDS[hand]
