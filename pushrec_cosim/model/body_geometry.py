"""Contact geometry of the virtual human shared by the plant, the controller and the planner.

World frame of the paper (Section IV-A): x left-right (right positive), y forward, z up.
At the initial upright posture the ankle contact frames are at O_1 = (-0.1, 0, 0) (left)
and O_2 = (0.1, 0, 0) (right) (Table I): a sole frame has its origin on the sole plane,
straight below the ankle joint centre, axes parallel to the world's when standing.

The VH generator (:mod:`pushrec_cosim.model.vh`) builds the feet from these numbers, so
the simple model's sole rectangles and the plant's collision boxes are the same.
"""

from __future__ import annotations

import numpy as np

#: Sole rectangle in the sole frame, m: x from -SOLE_HALF_WIDTH to +SOLE_HALF_WIDTH,
#: y from -SOLE_HEEL to +SOLE_TOE (heel behind the ankle, toes ahead).
SOLE_HALF_WIDTH_M = 0.045
SOLE_HEEL_M = 0.05
SOLE_TOE_M = 0.17

#: Ankle joint centre height above the sole plane, m.
ANKLE_HEIGHT_M = 0.06

#: Collision radii of the leg segments (cylinders about the segment axes), m.
THIGH_RADIUS_M = 0.07
SHANK_RADIUS_M = 0.05

#: The hand's collision box (hand link frame at the wrist joint centre, the box along -z
#: from it): thickness (palm to back, link x), width (link y) and length with the fingers
#: (link z), m. The length is not a de Leva landmark length (de Leva's hand ends at MET3).
HAND_THICKNESS_M = 0.03
HAND_WIDTH_M = 0.08
HAND_LENGTH_M = 0.15

#: Ankle (sole frame) positions at the initial posture, world frame, m (paper Table I).
ANKLE_LEFT_WORLD_M = np.array([-0.1, 0.0, 0.0])
ANKLE_RIGHT_WORLD_M = np.array([0.1, 0.0, 0.0])


def sole_rectangle_local() -> np.ndarray:
    """(4, 2) sole corners in the sole frame, counter-clockwise seen from above, m."""
    w, h, t = SOLE_HALF_WIDTH_M, SOLE_HEEL_M, SOLE_TOE_M
    return np.array([[-w, -h], [w, -h], [w, t], [-w, t]])


def leg_footprint_local() -> tuple[float, float, float]:
    """Horizontal footprint of a foot and its shank about the ankle, sole frame, m.

    Returns ``(half_width, heel, toe)``: the sole rectangle widened to the shank's
    cylinder (``SHANK_RADIUS_M`` about the ankle), x in ``[-half_width, half_width]``,
    y in ``[-heel, toe]``. The planner's swing-leg rule and the swing trajectory's
    keep-out box are both built from it.
    """
    return (max(SOLE_HALF_WIDTH_M, SHANK_RADIUS_M), max(SOLE_HEEL_M, SHANK_RADIUS_M),
            max(SOLE_TOE_M, SHANK_RADIUS_M))


def stance_keep_out_local(clearance_m: float) -> tuple[float, float, float]:
    """Where the swing ankle must not be, about the stance ankle, stance sole frame, m.

    The swing leg's footprint (:func:`leg_footprint_local`) at a horizontal offset
    ``d`` from the stance ankle overlaps the stance leg's footprint grown by
    ``clearance_m`` exactly when ``d`` is inside the open box
    ``|d_x| < lateral, -back < d_y < front``. Returns ``(lateral, front, back)``.
    """
    w, heel, toe = leg_footprint_local()
    return (2.0 * w + clearance_m, toe + heel + clearance_m, heel + toe + clearance_m)
