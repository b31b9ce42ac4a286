"""Hand approach: a velocity damper on a swinging palm's distance to its target surface.

The paper's swing ends on the surface at t_E with zero speed. A hand's swing does not
follow it when the body is thrown at the wall: on env3 at 50 N s the wrist's bend and the
palm's rotation pulled the arm ahead of its reference, the palm met the wall at 5 m/s and
bounced off it for one 10 ms sample (docs/planner.md, session 9). The damper bounds the
speed at which each palm corner may approach the target plane: with ``d`` its distance to
the plane (along the surface normal ``n``) and ``d' = n.v`` its rate, the row

    n.J_c vdot + n.a0_c >= (-(d / T + v_touch) - d') / dt

says that after the step the corner approaches no faster than ``d / T + v_touch``: fast far
from the wall, ``v_touch`` at it (Faverjon and Tournassoud's velocity damper, as the
arm-body clearance's, :mod:`pushrec_cosim.wbc.clearance`). Soft rows (a slack at
``weight / 2 s^2``), in the clearance's slot of the QP.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D
from pushrec_cosim.wbc.clearance import ClearanceRows
from pushrec_cosim.wbc.dynamics import FrameState


@dataclass(frozen=True)
class ApproachParams:
    """The damper's speed, time constant and weight.

    ``touch_speed_m_s``: ``v_touch`` (0: off); ``time_s``: ``T``; ``weight``: the slack
    penalty, J per (m/s^2)^2.
    """

    touch_speed_m_s: float = D.HAND_TOUCH_SPEED_M_S
    time_s: float = D.HAND_APPROACH_TIME_S
    weight: float = D.HAND_APPROACH_WEIGHT


@cache
def _palm_corners_local() -> np.ndarray:
    """The palm rectangle's corners in the palm frame (m, read-only; built once)."""
    from pushrec_cosim.model.hand import palm_rectangle_local

    corners = np.c_[palm_rectangle_local(), np.zeros(4)]
    corners.flags.writeable = False
    return corners


def approach_rows(palm: FrameState, target_world: np.ndarray, normal_world: np.ndarray,
                  dt: float, params: ApproachParams) -> ClearanceRows | None:
    """The damper's rows for the palm's four corners (None: off).

    ``palm``: the palm frame's state (LOCAL_WORLD_ALIGNED Jacobian and drift at its
    origin); ``target_world``: a point of the target plane (P), m; ``normal_world``: its
    unit normal, out of the surface.
    """
    if params.touch_speed_m_s <= 0.0:
        return None
    n = np.asarray(normal_world, dtype=float)
    n = n / np.linalg.norm(n)
    J, drift = palm.jacobian, palm.drift
    w = palm.twist_world[3:]
    rows, a_min = [], []
    for r_local in _palm_corners_local():
        r = palm.rotation_world @ r_local
        c = palm.position_world + r
        # point c on the body: v = v_o + w x r, a0 = a0_o + alpha0 x r + w x (w x r)
        Jc = J[:3] - pin.skew(r) @ J[3:]
        a0 = drift[:3] + np.cross(drift[3:], r) + np.cross(w, np.cross(w, r))
        d = float(n @ (c - target_world))
        rate = float(n @ (palm.twist_world[:3] + np.cross(w, r)))
        rows.append(n @ Jc)
        a_min.append((-(max(d, 0.0) / params.time_s + params.touch_speed_m_s) - rate) / dt
                     - float(n @ a0))
    return ClearanceRows(J=np.array(rows), a_min=np.array(a_min), weight=params.weight)
