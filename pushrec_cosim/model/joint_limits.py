"""Joint axes, human-like ranges of motion and torque limits of the virtual human.

Every joint is a revolute joint; a multi-dof anatomical joint is a chain of them whose
axes meet at the joint centre. Axes are unit vectors in the parent link frame, which
is parallel to the world frame in the standing posture (x right, y forward, z up). The
sign convention is anatomical: a positive angle is the motion named by the joint
(flexion, adduction, internal rotation, dorsiflexion, inversion, elevation,
protraction, pronation, radial deviation), the same on both sides. The axes below are
the left side's; the right side mirrors them through the sagittal plane x = 0, which
maps an axis (ax, ay, az) to (ax, -ay, -az). Trunk and neck: lateral bending positive to
the right, axial rotation positive to the left (about +z). Zero angles = the standing
posture: upright, legs vertical, arms hanging, forearms neutral (palms facing the thighs).

Ranges of motion (degrees): AAOS (1965), the thoracolumbar totals split after White &
Panjabi (1990); knee and elbow get 5 deg of hyperextension so that 0 deg is not on a
bound. Torque limits (N m, symmetric, the larger direction, rounded): lower limb after
Anderson, Madigan & Nussbaum (2007), upper limb of the order of Holzbaur, Murray & Delp
(2005); trunk, neck and shoulder girdle are engineering choices of the same order. Full
references: :data:`JOINT_LIMITS_SOURCES` and ``docs/model.md``. Shoulder abduction stops
at 60 deg, away from the shoulder chain's singularity at 90 deg (``docs/robustness.md``).
Passive joint damping (N m s/rad, the last column): human magnitude, 0.05 at the wrist to 1
at the hip and trunk; in the URDF, the plant and the controller's dynamics.

Joint speed bound (``VELOCITY_LIMIT_RAD_S``, 15 rad/s, every joint): written in the URDF
and enforced by the whole-body controller as a soft velocity damper (the simulator does
not), of the order of peak joint speeds of fast voluntary movements (about 10-25 rad/s).
Being soft, it does not cap the speed; what it changes: ``docs/deviations.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config.defaults import JOINT_SPEED_MAX_RAD_S

JOINT_LIMITS_SOURCES = (
    "AAOS (1965), Joint Motion: Method of Measuring and Recording (ranges of motion)",
    "White & Panjabi (1990), Clinical Biomechanics of the Spine (lumbar/thoracic split)",
    "Anderson, Madigan & Nussbaum (2007), J. Biomech. 40(14):3105-3113 (lower-limb torques)",
    "Holzbaur, Murray & Delp (2005), Ann. Biomed. Eng. 33(6):829-840 (upper-limb torques)",
)

#: Joint speed bound, rad/s: in the URDF and the controller's velocity damper (see above).
VELOCITY_LIMIT_RAD_S = JOINT_SPEED_MAX_RAD_S


@dataclass(frozen=True)
class JointLimit:
    """One revolute joint: axis (left side / central), range (deg), torque (N m), damping."""

    name: str
    axis: tuple[float, float, float]
    lower_deg: float
    upper_deg: float
    effort_Nm: float
    damping_Nms_rad: float = 0.0  # passive viscous damping of the joint, N m s/rad

    @property
    def lower_rad(self) -> float:
        """Lower bound of the range, rad."""
        return float(np.radians(self.lower_deg))

    @property
    def upper_rad(self) -> float:
        """Upper bound of the range, rad."""
        return float(np.radians(self.upper_deg))


X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
NX, NY, NZ = (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)

#: Leg joints, hip to ankle (prefix ``left_`` / ``right_``).
LEG: tuple[JointLimit, ...] = (
    JointLimit("hip_flexion", X, -30.0, 120.0, 250.0, 1.0),
    JointLimit("hip_adduction", NY, -45.0, 30.0, 150.0, 1.0),
    JointLimit("hip_rotation", NZ, -45.0, 45.0, 80.0, 0.5),
    JointLimit("knee", NX, -5.0, 135.0, 250.0, 0.5),
    JointLimit("ankle_flexion", X, -50.0, 20.0, 200.0, 0.5),     # dorsiflexion > 0
    JointLimit("ankle_inversion", NY, -15.0, 35.0, 60.0, 0.5),
)

#: Spine joints, pelvis to thorax (no prefix).
SPINE: tuple[JointLimit, ...] = (
    JointLimit("lumbar_flexion", NX, -15.0, 50.0, 250.0, 1.0),
    JointLimit("lumbar_lateral_bending", Y, -20.0, 20.0, 200.0, 1.0),
    JointLimit("lumbar_rotation", Z, -10.0, 10.0, 100.0, 1.0),
    JointLimit("thoracic_flexion", NX, -10.0, 30.0, 200.0, 1.0),
    JointLimit("thoracic_lateral_bending", Y, -15.0, 15.0, 150.0, 1.0),
    JointLimit("thoracic_rotation", Z, -35.0, 35.0, 80.0, 1.0),
)

#: Neck joints, thorax to head (no prefix).
NECK: tuple[JointLimit, ...] = (
    JointLimit("neck_flexion", NX, -45.0, 45.0, 40.0, 0.2),
    JointLimit("neck_lateral_bending", Y, -45.0, 45.0, 40.0, 0.2),
    JointLimit("neck_rotation", Z, -60.0, 60.0, 20.0, 0.2),
)

#: Arm joints, sternoclavicular to wrist (prefix ``left_`` / ``right_``).
ARM: tuple[JointLimit, ...] = (
    JointLimit("clavicle_elevation", Y, -10.0, 40.0, 80.0, 0.3),
    JointLimit("clavicle_protraction", NZ, -15.0, 25.0, 60.0, 0.3),
    JointLimit("shoulder_flexion", X, -60.0, 180.0, 100.0, 0.3),
    JointLimit("shoulder_abduction", Y, -30.0, 60.0, 100.0, 0.3),
    JointLimit("shoulder_rotation", NZ, -90.0, 70.0, 60.0, 0.2),
    JointLimit("elbow", X, -5.0, 150.0, 80.0, 0.2),
    JointLimit("forearm_pronation", NZ, -80.0, 80.0, 15.0, 0.05),
    JointLimit("wrist_flexion", NY, -70.0, 80.0, 20.0, 0.05),
    JointLimit("wrist_deviation", X, -30.0, 20.0, 20.0, 0.05),     # radial deviation > 0
)


def sided(limit: JointLimit, side: str) -> JointLimit:
    """The joint of one side: ``left_`` keeps the axis, ``right_`` mirrors it (x=0 plane)."""
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    ax, ay, az = limit.axis
    axis = limit.axis if side == "left" else (ax, -ay + 0.0, -az + 0.0)
    return JointLimit(f"{side}_{limit.name}", axis, limit.lower_deg, limit.upper_deg,
                      limit.effort_Nm, limit.damping_Nms_rad)
