"""The controller's COM acceleration tasks beside the paper's energies (:class:`.ComTask`).

The post-step COM centring (docs/robustness.md, "Post-step COM centring") and the COM's
vertical damper (off by default, docs/controller.md), built from the dynamics terms and
the established contacts (``limb -> (frame, surface)``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pushrec_cosim.config.settings import FEET
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.wbc.dynamics import DynamicsTerms
from pushrec_cosim.wbc.qp import ComTask

if TYPE_CHECKING:
    from pushrec_cosim.wbc.controller import ControllerParams

#: The sole rectangle's centre in the sole frame (m): halfway from heel to toe.
_SOLE_CENTRE_LOCAL = np.array([0.0, 0.5 * (bg.SOLE_TOE_M - bg.SOLE_HEEL_M), 0.0])


def com_centring(p: ControllerParams, terms: DynamicsTerms, contacts: dict,
                 landed: bool) -> ComTask | None:
    """The post-step COM-centring task (None: off, or no foot in contact).

    Towards the mean of the established soles' centres, horizontal, as a critically
    damped spring: ``a_des = kp (centre - com) - kd v_com``. Only on the stance after a
    step (``landed``: the command's limb has landed, no new swing) on the feet alone: the
    paper's cost alone decides the push response and the step, and a body braced on a
    hand leans on it (pulled over its feet it crept along the wall without a full stop).
    """
    if p.com_centring_weight <= 0.0 or not contacts or not landed \
            or any(limb not in FEET for limb in contacts):
        return None  # off, before a step, or a hand holds: the feet are not the support
    total: np.ndarray | None = None
    for frame, _ in contacts.values():
        fs = terms.frames[frame]
        centre = fs.position_world + fs.rotation_world @ _SOLE_CENTRE_LOCAL
        total = centre if total is None else total + centre
    assert total is not None   # contacts is not empty
    # their mean (np.mean's sum in order, then the division)
    err = total / len(contacts) - terms.com_world
    a_des = p.com_centring_kp * err - p.com_centring_kd * terms.com_velocity_world
    a_des[2] = 0.0
    return ComTask(a_des_world=a_des, weight=p.com_centring_weight)


def com_vertical(p: ControllerParams, terms: DynamicsTerms, contacts: dict,
                 centring: ComTask | None) -> ComTask | None:
    """``centring`` with the COM's vertical damper added (``centring`` alone: off).

    ``com_vertical_weight (a_com,z + com_vertical_kd v_com,z)^2`` while a foot is in
    contact, in the push response and the swing too: the planner's point mass keeps its
    height, while the energies, first order in the COM's vertical speed, let it drop at
    no cost from rest (a lateral stance foot's weight would spin the body).
    """
    if p.com_vertical_weight <= 0.0 or not any(limb in FEET for limb in contacts):
        return centring
    a_z = -p.com_vertical_kd * float(terms.com_velocity_world[2])
    if centring is None:
        return ComTask(a_des_world=np.array([0.0, 0.0, a_z]), weight=0.0,
                       weight_z=p.com_vertical_weight)
    a_des = np.asarray(centring.a_des_world, dtype=float).copy()
    a_des[2] = a_z
    return ComTask(a_des_world=a_des, weight=centring.weight,
                   weight_z=p.com_vertical_weight)
