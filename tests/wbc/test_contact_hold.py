"""A foot the plant reports off its surface by less than the release gap stays established
(the contact flicker of a lightly loaded sole); beyond it, or with the gap 0, it does not."""

import numpy as np
import pytest

from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController


def _controller(test_model, gap_m):
    return WholeBodyController(test_model.model, test_model.sole_frames,
                               ControllerParams(contact_release_gap_m=gap_m))


def _established(ctrl, test_model, in_contact):
    q = test_model.q_standing.copy()
    v = np.zeros(test_model.model.nv)
    terms = ctrl.dynamics.compute(q, v)
    contacts, _ = ctrl._contact_set(0.0, in_contact, terms, q, v)
    return set(contacts)


@pytest.mark.parametrize(("rise_m", "held"), [(0.002, True), (0.0049, True), (0.006, False)])
def test_a_risen_foot_is_held_within_the_gap(test_model, rise_m, held):
    ctrl = _controller(test_model, 0.005)
    feet = sorted(test_model.sole_frames)
    both = dict.fromkeys(feet, True)
    assert _established(ctrl, test_model, both) == set(feet)
    # the same pose now counts as risen by rise_m: its anchor was that much lower
    ctrl.hold.anchor[feet[1]] = ctrl.hold.anchor[feet[1]] - np.array([0.0, 0.0, rise_m])
    now = _established(ctrl, test_model, {**both, feet[1]: False})
    assert (feet[1] in now) is held
    assert feet[0] in now


def test_a_released_foot_is_not_held_again_until_it_touches(test_model):
    ctrl = _controller(test_model, 0.005)
    feet = sorted(test_model.sole_frames)
    both = dict.fromkeys(feet, True)
    _established(ctrl, test_model, both)
    ctrl.hold.anchor[feet[1]] = ctrl.hold.anchor[feet[1]] - np.array([0.0, 0.0, 0.01])
    lifted = {**both, feet[1]: False}
    assert feet[1] not in _established(ctrl, test_model, lifted)
    ctrl.hold.anchor[feet[1]] = ctrl.hold.anchor[feet[1]] + np.array([0.0, 0.0, 0.01])
    assert feet[1] not in _established(ctrl, test_model, lifted)  # released stays released
    assert feet[1] in _established(ctrl, test_model, both)


def test_without_a_gap_the_plant_decides(test_model):
    ctrl = _controller(test_model, 0.0)
    feet = sorted(test_model.sole_frames)
    _established(ctrl, test_model, dict.fromkeys(feet, True))
    assert feet[1] not in _established(ctrl, test_model, {feet[0]: True, feet[1]: False})
