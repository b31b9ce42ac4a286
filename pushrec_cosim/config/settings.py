"""The tunable settings of a run as study-file tables, with their defaults from :mod:`.defaults`.

``[method.gains]`` (:class:`Gains`), ``[method.controller]`` (:class:`ControllerSettings`)
and ``[plant]`` (:class:`PlantSettings`) are validated strictly at load and carried whole
into the resolved run, so each setting is a design factor (``method.controller.cop_margin_m``)
and enters the run's key.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from pushrec_cosim.config import defaults as D

#: The limbs that make contact, feet first (the FMU interface numbers them in this order).
FEET = ("left_foot", "right_foot")
LIMBS = (*FEET, "left_hand", "right_hand")
#: ``method.limb`` value for the automatic choice among the feet in contact.
AUTO_LIMB = "auto"


class StrictSpec(BaseModel):
    """Base of the study file's tables.

    Unknown keys refused, frozen, finite numbers, strict types (a string is not a number,
    ``true`` is not 1).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


class Gains(StrictSpec):
    """Swing-tracking PD gains of eq. (6) (``[method.gains]``)."""

    kp_lin: float = Field(default=D.KP_LIN_1_S2, ge=0.0, description="1/s^2")
    kd_lin: float = Field(default=D.KD_LIN_1_S, ge=0.0, description="1/s")
    kp_rot: float = Field(default=D.KP_ROT_1_S2, ge=0.0, description="1/s^2")
    kd_rot: float = Field(default=D.KD_ROT_1_S, ge=0.0, description="1/s")


class ControllerSettings(StrictSpec):
    """Every setting of the whole-body controller (``[method.controller]``).

    The paper's weights and period stay in ``[method]``. Why each departs from the paper's
    QP is in ``docs/deviations.md``.
    """

    friction_fraction: float = Field(default=D.FRICTION_FRACTION, gt=0.0, le=1.0,
                                     description="of each surface's mu, in the QP and the "
                                                 "closed loop's planner")
    cop_margin_m: float = Field(default=D.COP_MARGIN_M, ge=0.0, le=0.04,
                                description="m, COP inside the sole edges")
    min_normal_force_N: float = Field(default=D.MIN_NORMAL_FORCE_N, ge=0.0,
                                      description="N, per established contact")
    contact_release_gap_m: float = Field(default=D.CONTACT_RELEASE_GAP_M, ge=0.0, le=0.05,
                                         description="m, an established foot stays so "
                                                     "while risen less (0: the plant's "
                                                     "contact alone)")
    contact_velocity_gain: float = Field(default=D.CONTACT_VELOCITY_GAIN_1_S, ge=0.0,
                                         description="1/s, k_c")
    energy_horizon_s: float = Field(default=D.ENERGY_HORIZON_S, gt=0.0,
                                    description="s, h_E: energies at v + h_E vdot")
    rotation_weight: float = Field(default=D.ROTATION_WEIGHT_M2, ge=0.0, description="m^2")
    swing_leg_clearance_m: float = Field(default=D.SWING_LEG_CLEARANCE_M, ge=0.0,
                                         description="m, swing leg to stance leg, in the "
                                                     "swing path and the planner's rule")
    clearance_m: float = Field(default=D.SWING_CLEARANCE_M, ge=0.0,
                               description="m, mid-swing raise")
    touchdown_min_phase: float = Field(default=D.TOUCHDOWN_MIN_PHASE, ge=0.0, le=1.0)
    touchdown_depth_m: float = Field(default=D.TOUCHDOWN_DEPTH_M, ge=0.0, description="m")
    midpoint_tracking: bool = D.MIDPOINT_TRACKING
    com_centring_weight: float = Field(default=D.COM_CENTRING_WEIGHT, ge=0.0,
                                       description="J/(m/s^2)^2, the post-step "
                                                   "COM-centring task (0: off)")
    com_centring_kp: float = Field(default=D.COM_CENTRING_KP_1_S2, ge=0.0,
                                   description="1/s^2, its stiffness")
    com_centring_kd: float = Field(default=D.COM_CENTRING_KD_1_S, ge=0.0,
                                   description="1/s, its damping")
    com_vertical_weight: float = Field(default=D.COM_VERTICAL_WEIGHT, ge=0.0,
                                       description="J/(m/s^2)^2, the COM's vertical damper "
                                                   "on the feet (0: off)")
    com_vertical_kd: float = Field(default=D.COM_VERTICAL_KD_1_S, ge=0.0,
                                   description="1/s, its damping rate")
    posture_weight: float = Field(default=D.POSTURE_WEIGHT, ge=0.0,
                                  description="the upper body's rest-posture task, "
                                              "relative to E_KINT (0: off)")
    posture_rate: float = Field(default=D.POSTURE_RATE_1_S, ge=0.0,
                                description="1/s, its reference speed per rad from rest")
    solver: Literal["daqp", "proxsuite", "clarabel"] = D.QP_SOLVER
    reg_vdot: float = Field(default=D.REG_VDOT, ge=0.0, description="fraction of dt^2")
    reg_force: float = Field(default=D.REG_FORCE_J_N2, ge=0.0, description="J/N^2")
    accel_cap: float = Field(default=D.JOINT_ACCEL_CAP_RAD_S2, gt=0.0, description="rad/s^2")
    joint_limit_horizon_steps: int = Field(default=D.JOINT_LIMIT_HORIZON_STEPS, ge=1, le=100)
    soft_accel_threshold: float = Field(default=D.JOINT_SOFT_ACCEL_THRESHOLD_RAD_S2, ge=0.0,
                                        description="rad/s^2")
    joint_slack_weight: float = Field(default=D.JOINT_SLACK_WEIGHT, ge=0.0,
                                      description="J per (rad/s^2)^2")
    braking_accel: float = Field(default=D.JOINT_BRAKING_ACCEL_RAD_S2, ge=0.0,
                                 description="rad/s^2; 0: no barrier")
    joint_speed_max: float = Field(default=D.JOINT_SPEED_MAX_RAD_S, gt=0.0,
                                   description="rad/s, the velocity damper's bound")
    joint_speed_horizon_s: float = Field(default=D.JOINT_SPEED_HORIZON_S, gt=0.0,
                                         description="s, the damper's time constant")
    arm_clearance_m: float = Field(default=D.ARM_CLEARANCE_INFLUENCE_M, ge=0.0,
                                   description="m, arm-body pairs closer than this get a "
                                               "clearance row in the QP (0: off)")
    arm_clearance_safety_m: float = Field(default=D.ARM_CLEARANCE_SAFETY_M, ge=0.0,
                                          description="m, the distance its damper keeps")
    arm_clearance_time_s: float = Field(default=D.ARM_CLEARANCE_TIME_S, gt=0.0,
                                        description="s, the damper's time constant")
    arm_clearance_lookahead_s: float = Field(
        default=D.ARM_CLEARANCE_LOOKAHEAD_S, ge=0.0,
        description="s, a farther pair gets a row when its distance at the current rate "
                    "would be inside arm_clearance_m this long from now (0: off)")
    arm_clearance_weight: float = Field(default=D.ARM_CLEARANCE_WEIGHT, ge=0.0,
                                        description="J per (m/s^2)^2 of its slack")
    hand_touch_speed: float = Field(default=D.HAND_TOUCH_SPEED_M_S, ge=0.0,
                                    description="m/s, a swinging palm's corners approach the "
                                                "target plane no faster than d / "
                                                "hand_approach_time_s + this (0: off)")
    hand_approach_time_s: float = Field(default=D.HAND_APPROACH_TIME_S, gt=0.0,
                                        description="s, the approach damper's time constant")
    hand_approach_weight: float = Field(default=D.HAND_APPROACH_WEIGHT, ge=0.0,
                                        description="J per (m/s^2)^2 of its slack")
    brace_clearance_m: float = Field(default=D.BRACE_CLEARANCE_INFLUENCE_M, ge=0.0,
                                     description="m, while a hand's command targets a "
                                                 "surface, the head nearer its plane than "
                                                 "this gets a clearance row (0: off)")
    brace_clearance_safety_m: float = Field(default=D.BRACE_CLEARANCE_SAFETY_M, ge=0.0,
                                            description="m, the distance its damper keeps")
    brace_clearance_time_s: float = Field(default=D.BRACE_CLEARANCE_TIME_S, gt=0.0,
                                          description="s, the damper's time constant")
    brace_clearance_weight: float = Field(default=D.BRACE_CLEARANCE_WEIGHT, ge=0.0,
                                          description="J per (m/s^2)^2 of its slack")
    relax_joint_limit_weight: float = Field(default=D.RELAX_JOINT_LIMIT_WEIGHT, ge=0.0)
    relax_cop_weight: float = Field(default=D.RELAX_COP_WEIGHT, ge=0.0)
    relax_min_force_weight: float = Field(default=D.RELAX_MIN_FORCE_WEIGHT, ge=0.0)
    relax_accel_weight: float = Field(default=D.RELAX_ACCEL_WEIGHT, ge=0.0)
    relax_rotation_length_m: float = Field(default=D.RELAX_ROTATION_LENGTH_M, gt=0.0)
    relax_quad_weight: float = Field(default=D.RELAX_QUAD_WEIGHT, gt=0.0)


class PlantSettings(StrictSpec):
    """The plant (``[plant]``)."""

    time_step: float = Field(default=D.PLANT_TIME_STEP_S, gt=0.0, le=0.1, description="s")
    solver_iterations: int = Field(default=D.PLANT_SOLVER_ITERATIONS, ge=1, le=1000,
                                   description="contact solver iterations per physics step")
    self_collision: bool = Field(default=D.PLANT_SELF_COLLISION,
                                 description="collisions between the VH's non-adjacent links; "
                                             "an interpenetration beyond 5 mm is a fall")
    tissue_stiffness: float = Field(default=D.PLANT_TISSUE_STIFFNESS_N_M, ge=0.0,
                                    description="N/m, soft-tissue contact of the links but the "
                                                "soles, hands and forearms (0: rigid)")
    tissue_damping: float = Field(default=D.PLANT_TISSUE_DAMPING_N_S_M, ge=0.0,
                                  description="N s/m, with tissue_stiffness > 0")
    muscle_max_speed: float = Field(default=D.PLANT_MUSCLE_MAX_SPEED_RAD_S, ge=0.0,
                                    description="rad/s, Hill's force-velocity relation: a "
                                                "joint's concentric torque is 0 from this "
                                                "rate on (0: off)")
    muscle_curvature: float = Field(default=D.PLANT_MUSCLE_CURVATURE, gt=0.0,
                                    description="Hill's a/F0 (dimensionless; larger: "
                                                "a straighter curve)")
