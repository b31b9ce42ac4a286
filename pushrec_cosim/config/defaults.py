"""Every default of a run, defined once (the study file's keys in brackets).

The method's defaults are the paper's Table II; the controller's and the plant's are this
implementation's choices, each explained in ``docs/deviations.md``. The study schema, the
resolved run and the numerics' own parameter classes all take their defaults from here.
"""

from __future__ import annotations

from typing import Final

# The string choices are Final so that the schema's Literal fields accept them as defaults.

# --- [scenario] ---------------------------------------------------------------------------
ENVIRONMENT = "env1"
INITIAL_POSTURE = "standing"
SIMULATED_DURATION_S = 3.0

# --- [scenario.push] ----------------------------------------------------------------------
PUSH_LINK = "pelvis"
PUSH_ONSET_S = 0.0  # t_I
PUSH_DURATION_S = 0.1  # t_B - t_I

# --- [method]: the paper's Table II -------------------------------------------------------
REFLEX_TIME_S = 0.1  # t_BR - t_I
STEP_TIME_S = 0.2  # t_E - t_BR
POST_STEP_TIME_S = 0.55  # t_F - t_E
H_PST = 4  # planner horizon steps of the post-step time
W_V = 1.0  # weight of E_KCOM
W_OMEGA = 1.0  # weight of E_KINT
W_T = 1.0  # swing tracking weight, J/(m/s^2)^2 (Table II gives none)
CONTROLLER_PERIOD_S = 0.01
REACTION: Final = "contact_change"
LIMB = "left_foot"
HORIZON_ROUNDING: Final = "nearest"

# --- [method.gains]: swing tracking PD of eq. (6) -----------------------------------------
KP_LIN_1_S2 = 2500.0
KD_LIN_1_S = 100.0
KP_ROT_1_S2 = 2500.0
KD_ROT_1_S = 100.0

# --- [method.controller]: the whole-body controller ---------------------------------------
FRICTION_FRACTION = 0.55  # of each surface's mu in the QP's pyramids (and the planner's)
COP_MARGIN_M = 0.02  # the COP of an established sole stays this far inside its edges
MIN_NORMAL_FORCE_N = 50.0  # per established contact
CONTACT_RELEASE_GAP_M = 0.005  # an established foot risen less than this stays established
CONTACT_VELOCITY_GAIN_1_S = 10.0  # J_c vdot + Jdot_c v = -k_c J_c v
ENERGY_HORIZON_S = 0.02  # energies minimised at v + h_E vdot
ROTATION_WEIGHT_M2 = 1.0  # rotation vs translation tracking errors
SWING_CLEARANCE_M = 0.05  # mid-swing raise of the swing sole
TOUCHDOWN_MIN_PHASE = 0.8  # a contact before this fraction of the step is not a touch-down
TOUCHDOWN_DEPTH_M = 0.005  # the swing target is this far below P along the normal
COM_CENTRING_WEIGHT = 1.0  # J/(m/s^2)^2: the post-step COM-centring task (0: off, the paper's cost)
COM_CENTRING_KP_1_S2 = 9.0  # 1/s^2: its stiffness towards the centre of the soles
COM_CENTRING_KD_1_S = 6.0  # 1/s: its damping (critical with KP 9)
#: J/(m/s^2)^2: the COM's vertical damper on the feet, |a_com,z + kd v_com,z|^2 (0: off, the
#: paper's cost): the planner's point mass keeps its height, the energies alone let it drop
COM_VERTICAL_WEIGHT = 0.0
COM_VERTICAL_KD_1_S = 10.0  # 1/s: its damping rate
POSTURE_WEIGHT = 0.0  # x E_KINT: the upper body's rest-posture task (0: off)
POSTURE_RATE_1_S = 2.0  # 1/s: its reference speed per rad away from the initial posture
MIDPOINT_TRACKING = True  # PD law evaluated at the middle of the control period
QP_SOLVER: Final = "daqp"
REG_VDOT = 1e-6  # fraction of dt^2
REG_FORCE_J_N2 = 1e-8
QP_SOLVER_EPS_ABS = 1e-7
# joint limits
JOINT_ACCEL_CAP_RAD_S2 = 200.0
JOINT_LIMIT_HORIZON_STEPS = 4
JOINT_SOFT_ACCEL_THRESHOLD_RAD_S2 = 25.0
JOINT_SLACK_WEIGHT = 100.0  # J per (rad/s^2)^2
JOINT_BRAKING_ACCEL_RAD_S2 = 0.0  # 0: no velocity barrier near the limits
JOINT_SPEED_MAX_RAD_S = 15.0  # the velocity damper's bound (also the URDF's velocity limit)
JOINT_SPEED_HORIZON_S = 0.05  # the damper's time constant
ARM_CLEARANCE_INFLUENCE_M = 0.05  # arm-body pairs closer than this get a QP row (0: off)
ARM_CLEARANCE_SAFETY_M = 0.01  # the distance the damper keeps, m
ARM_CLEARANCE_TIME_S = 0.05  # the damper's time constant, s
#: s: a farther pair gets a clearance row when its distance at the current rate would be
#: inside the influence distance this long from now (0: the distance alone)
ARM_CLEARANCE_LOOKAHEAD_S = 0.05
ARM_CLEARANCE_WEIGHT = 100.0  # J per (m/s^2)^2 of slack
# hand approach (wbc/approach.py): a swinging palm's corners approach the target plane no
# faster than d / T + v_touch (m/s; 0: off), a soft row at this weight
HAND_TOUCH_SPEED_M_S = 0.3
HAND_APPROACH_TIME_S = 0.05
HAND_APPROACH_WEIGHT = 1.0e3  # J per (m/s^2)^2 of slack (1e4: DAQP hits its iteration limit)
# brace clearance (wbc/brace_clearance.py): while a hand's command targets a surface, these
# links' collision shapes keep clear of its plane (a velocity damper, soft rows; () : off)
BRACE_CLEARANCE_LINKS: Final = ("head",)
BRACE_CLEARANCE_INFLUENCE_M = 0.15  # a link nearer the plane than this gets a row, m
BRACE_CLEARANCE_SAFETY_M = 0.02  # the distance the damper keeps, m
BRACE_CLEARANCE_TIME_S = 0.05  # the damper's time constant, s
BRACE_CLEARANCE_WEIGHT = 1.0e3  # J per (m/s^2)^2 of slack
# relaxed QP (solved when the QP is infeasible)
RELAX_JOINT_LIMIT_WEIGHT = 0.01
RELAX_COP_WEIGHT = 1.0
RELAX_MIN_FORCE_WEIGHT = 100.0
RELAX_ACCEL_WEIGHT = 1e5
RELAX_ROTATION_LENGTH_M = 0.1
RELAX_QUAD_WEIGHT = 1e-3

# --- [design] ----------------------------------------------------------------------------
MAX_RUNS = 10_000  # a design of more runs is refused unless `--max-runs` raises the cap

# --- [plant] ------------------------------------------------------------------------------
PLANT_TIME_STEP_S = 0.001
PLANT_SOLVER_ITERATIONS = 20
PLANT_SELF_COLLISION = True  # collisions between the VH's non-adjacent links
#: Soft-tissue contact of the VH's links but the soles, hands and forearms (PyBullet's
#: per-link contact stiffness, N/m, and damping, N s/m; two such links in contact: the
#: stiffnesses in series, the dampings summed). 0: rigid contacts (PyBullet's default, and
#: the shipped one: 1e5 N/m and 500 N s/m did not remove the diverged runs,
#: docs/robustness.md).
PLANT_TISSUE_STIFFNESS_N_M = 0.0
PLANT_TISSUE_DAMPING_N_S_M = 500.0
#: Hill's force-velocity relation of the joints' muscles (model/muscle.py): the concentric
#: torque falls from the joint's effort at rest to 0 at this rate, rad/s (0: off), with
#: Hill's curvature a/F0 (dimensionless).
PLANT_MUSCLE_MAX_SPEED_RAD_S = 50.0
PLANT_MUSCLE_CURVATURE = 0.25

# --- the planner (simple model) -----------------------------------------------------------
SWING_LEG_CLEARANCE_M = 0.02  # swing leg footprint to the stance leg's, m (support_change)
PLANNER_STEP_PERIOD_S = 0.05  # kinetic-energy QPs during the step
MAX_SUPPORT_CHANGES = 2  # successive touch-down attempts within one plan (timeline)
MAX_STEPS = 3  # support changes commanded in one run at most (re-planning included)
REPLAN_PERIOD_S = 0.05  # the fall indicator watches the measured state this often, s
MAX_FAILED_PLANS = 3  # successive plans without a P in one run at most (then no more re-planning)
OBSTACLE_CLEARANCE_M = 0.03  # a patch ends this far from a solid standing on it (>= COP_MARGIN_M)
SWING_OBSTACLE_MARGIN_M = 0.03  # the swing sole passes this far above an obstacle's edge
WALL_THICKNESS_M = 0.2  # environment file: a wall's depth behind its face, m
RAIL_WIDTH_M = 0.1  # environment file: a rail's horizontal section (holds the palm), m
RAIL_THICKNESS_M = 0.05  # environment file: a rail's vertical section, m
MAX_STEP_OVER_M = 0.5  # a taller box blocks the patches behind it from a limb, m (model/blocked.py)
