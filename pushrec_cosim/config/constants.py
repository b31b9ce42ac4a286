"""Physical constants and the paper's VH figures: each defined here once.

Units are SI and named in each constant: the gravity magnitude in m/s^2, the world frame's
gravity vector (the paper's frame, z up), and the virtual human's mass and stature from the
paper's Section IV.
"""

from __future__ import annotations

#: Standard gravity, m/s^2 (the paper's g).
GRAVITY_MPS2 = 9.81
#: Gravity in the paper's world frame (x right, y forward, z up), m/s^2.
GRAVITY_WORLD_MPS2 = (0.0, 0.0, -GRAVITY_MPS2)

#: The VH's body mass, kg (paper Section IV).
VH_MASS_KG = 79.0
#: The VH's stature, m (paper Section IV).
VH_STATURE_M = 1.46

#: Friction coefficient of the paper's Env1 and Env2 surfaces (the environments' files
#: carry their own; this is the default of a contact built without an environment).
PAPER_MU = 0.8

#: A fall (the run monitor's, issue contract): the pelvis below this height, m, world z.
#: The planner keeps its COM above the height that puts the pelvis here.
FALL_PELVIS_HEIGHT_M = 0.6
