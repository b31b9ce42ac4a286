"""The initial posture of a run: quiet stance, the COM above the middle of the feet.

``scenario.initial_posture = "standing"`` (the default) is the quiet stance below;
``"upright"`` is the zero-angle posture the VH stood in before (session 1's results),
except for the arms (below).

Arms at rest: both postures abduct the shoulders by :data:`REST_SHOULDER_ABDUCTION_RAD`
(8 deg). At zero angles the hanging arms' collision shapes overlap the thighs (forearm
2.7 cm, hand 6 mm), the abdomen and the pelvis (6 mm): with the plant's self-collision
on, the contact solver would throw the arms out at the first step. 8 deg is the smallest
whole-degree abduction that leaves every non-adjacent arm pair at least 9 mm apart
(``docs/model.md``); obese people's arms hang abducted too.

Zero joint angles put the whole body upright above the ankles, with the COM 1 mm in
front of the ankle axis, only 5 cm ahead of the heels (:mod:`.body_geometry`). People do
not stand like that: in quiet stance the line of gravity falls some 4-6 cm in front of
the ankle joints, about the middle of the foot (Winter 1995, "Human balance and posture
control during standing and walking", Gait & Posture 3(4):193-214). The paper's own
numbers agree: its COM positions and velocities after the push (Tables III-V) put its
VH's COM 4-7 cm in front of the ankles when the push starts.

The quiet stance used here leans the upright body forward as one rigid piece about the
ankle axis (dorsiflexing both ankles by the same angle, soles flat at the paper's
ankle positions) until the COM is above the centre of the sole rectangles, 6 cm in front
of the ankles: the initial static state with the most margin both ways along the feet.
The lean is about 4.2 deg and the COM height 0.858 m (the feet, which do not
rotate, leave the COM 0.06 mm further forward than the closed form assumes).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from pushrec_cosim.model.body_geometry import ANKLE_HEIGHT_M, SOLE_HEEL_M, SOLE_TOE_M
from pushrec_cosim.model.vh import VirtualHuman

#: Initial postures of a run (study key ``scenario.initial_posture``): ``standing``, the
#: quiet stance (default); ``upright``, zero joint angles but the arms' rest abduction
#: (the COM above the ankles).
POSTURES = ("standing", "upright")

#: COM ahead of the ankle axis in quiet stance, m: the middle of the sole rectangle.
QUIET_STANCE_COM_AHEAD_M = round(0.5 * (SOLE_TOE_M - SOLE_HEEL_M), 12)

ANKLE_JOINTS = ("left_ankle_flexion", "right_ankle_flexion")

#: Shoulder abduction of the arms at rest in every initial posture, rad (module docstring).
REST_SHOULDER_ABDUCTION_RAD = math.radians(8.0)
REST_JOINTS = ("left_shoulder_abduction", "right_shoulder_abduction")


def rest_joint_angles(vh: VirtualHuman) -> np.ndarray:
    """Joint angles (39,) of the upright rest pose: zero but the arms' rest abduction."""
    j = np.zeros(vh.n_joints)
    for name in REST_JOINTS:
        j[vh.joint_index(name)] = REST_SHOULDER_ABDUCTION_RAD
    return j


@functools.cache
def _rest_com_world(vh: VirtualHuman) -> tuple[float, float, float]:
    import pinocchio as pin

    from pushrec_cosim.model.pinocchio_model import load_pinocchio

    model, data = load_pinocchio(vh)
    q = np.concatenate([vh.standing_base_position_m, vh.standing_base_quaternion_xyzw,
                        rest_joint_angles(vh)])
    x, y, z = (float(v) for v in pin.centerOfMass(model, data, q))
    return x, y, z


def rest_com_world(vh: VirtualHuman) -> np.ndarray:
    """Whole-body COM of the upright rest pose (:func:`rest_joint_angles`), world, m."""
    return np.array(_rest_com_world(vh))


def quiet_stance_lean_rad(vh: VirtualHuman, com_ahead_m: float = QUIET_STANCE_COM_AHEAD_M
                          ) -> float:
    """Forward lean about the ankle axis that puts the COM ``com_ahead_m`` in front of it.

    Closed form: the upright rest-pose COM at ``(a, b)`` (forward, up) from the ankle axis
    moves to
    ``a cos(th) + b sin(th) = R sin(th + phi)`` with ``R = hypot(a, b)``,
    ``phi = atan2(a, b)``.
    """
    com = rest_com_world(vh)
    a = float(com[1])
    b = float(com[2]) - ANKLE_HEIGHT_M
    r = math.hypot(a, b)
    if abs(com_ahead_m) >= r:
        raise ValueError(f"com_ahead_m = {com_ahead_m} m is beyond the COM's reach ({r:.3f} m)")
    return math.asin(com_ahead_m / r) - math.atan2(a, b)


def quiet_stance_configuration(vh: VirtualHuman,
                               com_ahead_m: float = QUIET_STANCE_COM_AHEAD_M) -> np.ndarray:
    """Pinocchio ``q`` (nq,) of the quiet stance (module docstring).

    Soles flat at the paper's ankle positions, the body leaning forward by
    :func:`quiet_stance_lean_rad`.
    """
    th = quiet_stance_lean_rad(vh, com_ahead_m)
    c, s = math.cos(th), math.sin(th)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])    # R_x(-th): top forward
    axis = np.array([0.0, 0.0, ANKLE_HEIGHT_M])
    q = np.zeros(7 + vh.n_joints)
    q[:3] = axis + rot @ (vh.standing_base_position_m - axis)
    upright = vh.standing_base_quaternion_xyzw
    if not np.allclose(upright, [0.0, 0.0, 0.0, 1.0]):
        raise ValueError("the upright base orientation is expected to be the identity")
    q[3:7] = [-math.sin(0.5 * th), 0.0, 0.0, math.cos(0.5 * th)]
    q[7:] = rest_joint_angles(vh)
    for name in ANKLE_JOINTS:
        q[7 + vh.joint_index(name)] = th                             # dorsiflexion > 0
    return q


def initial_configuration(vh: VirtualHuman, posture: str = "standing",
                          com_ahead_m: float | None = None) -> np.ndarray:
    """Pinocchio ``q`` of a named initial posture (:data:`POSTURES`).

    ``com_ahead_m`` (m, default :data:`QUIET_STANCE_COM_AHEAD_M`) sets the standing
    posture's lean.
    """
    if posture == "standing":
        return quiet_stance_configuration(
            vh, QUIET_STANCE_COM_AHEAD_M if com_ahead_m is None else com_ahead_m)
    if posture == "upright":
        q = np.zeros(7 + vh.n_joints)
        q[:3] = vh.standing_base_position_m
        q[3:7] = vh.standing_base_quaternion_xyzw
        q[7:] = rest_joint_angles(vh)
        return q
    raise ValueError(f"unknown initial posture {posture!r}; use one of {', '.join(POSTURES)}")
