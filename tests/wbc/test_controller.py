"""Controller object: input validation, contact switch logic, swing trajectory."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.wbc import (
    ControllerInputError,
    ControllerParams,
    SupportChangeCommand,
    SwingTrajectory,
    WholeBodyController,
)
from pushrec_cosim.wbc.swing import target_rotation


@pytest.fixture()
def controller(test_model):
    return WholeBodyController(test_model.model, test_model.sole_frames, ControllerParams())


def _both(test_model):
    return dict.fromkeys(test_model.sole_frames, True)


@pytest.mark.parametrize("where", ["q", "v"])
def test_nan_state_raises_clear_error(controller, test_model, where):
    q, v = test_model.q_standing.copy(), np.zeros(test_model.model.nv)
    (q if where == "q" else v)[8] = np.nan
    with pytest.raises(ControllerInputError, match=rf"t=0.250 s: {where} has non-finite"):
        controller.step(0.25, q, v, _both(test_model))


def test_wrong_size_state_raises(controller, test_model):
    with pytest.raises(ControllerInputError, match="nq="):
        controller.step(0.0, test_model.q_standing[:-2], np.zeros(test_model.model.nv),
                        _both(test_model))


def test_unknown_contact_limb_raises(controller, test_model):
    contacts = _both(test_model) | {"left_hand": True}
    with pytest.raises(ControllerInputError, match="left_hand"):
        controller.step(0.0, test_model.q_standing, np.zeros(test_model.model.nv), contacts)


def test_unknown_command_limb_raises(controller):
    with pytest.raises(ControllerInputError, match="no sole frame"):
        controller.set_command(SupportChangeCommand("tail", (0.0, 0.3, 0.0), (0.0, 0.0, 1.0),
                                                    lift_off_s=0.1, step_time_s=0.2, mu=0.8))


def test_contact_switch(controller, test_model):
    q, v = test_model.q_standing, np.zeros(test_model.model.nv)
    limbs = sorted(test_model.sole_frames)
    swing_limb = limbs[0]
    controller.set_command(SupportChangeCommand(swing_limb, (-0.1, 0.3, 0.0), (0.0, 0.0, 1.0),
                                                lift_off_s=0.1, step_time_s=0.2, mu=0.8))
    out = controller.step(0.05, q, v, _both(test_model))
    assert set(out.contacts) == set(limbs) and not out.tracking
    # lift-off: released although the plant still reports the contact
    out = controller.step(0.1, q, v, _both(test_model))
    assert swing_limb not in out.contacts and out.tracking
    out = controller.step(0.15, q, v, {swing_limb: False, limbs[1]: True})
    assert swing_limb not in out.contacts and out.tracking
    # an early strike (before touchdown_min_phase) is not a touch-down
    out = controller.step(0.2, q, v, _both(test_model))
    assert swing_limb not in out.contacts and out.tracking
    # touch-down near the end of the step time adds the new contact and ends tracking
    out = controller.step(0.29, q, v, _both(test_model))
    assert swing_limb in out.contacts and not out.tracking
    out = controller.step(0.4, q, v, _both(test_model))
    assert swing_limb in out.contacts and not out.tracking


def test_swing_trajectory_boundary_conditions():
    R0 = np.eye(3)
    n = np.array([0.0, -0.5, np.sqrt(0.75)])
    R1 = target_rotation(n, R0)
    np.testing.assert_allclose(R1[:, 2], n, atol=1e-12)
    tr = SwingTrajectory(np.array([-0.1, 0.0, 0.0]), R0, np.array([-0.1, 0.6, 0.05]), R1,
                         lift_off_s=0.1, duration_s=0.2, clearance_m=0.05)
    s0, s1 = tr.sample(0.1), tr.sample(0.3)
    np.testing.assert_allclose(s0.position, tr.start_position, atol=1e-12)
    np.testing.assert_allclose(s1.position, tr.target_position, atol=1e-12)
    np.testing.assert_allclose(s1.rotation, R1, atol=1e-12)
    for s in (s0, s1):
        np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)
        np.testing.assert_allclose(s.acceleration, 0.0, atol=1e-9)
    mid = tr.sample(0.2)
    assert mid.position[2] == pytest.approx(0.025 + 0.05)
    # velocities and accelerations are the derivatives of the samples
    h = 1e-6
    for t in (0.15, 0.2, 0.27):
        a, b = tr.sample(t - h), tr.sample(t + h)
        np.testing.assert_allclose(tr.sample(t).velocity[:3], (b.position - a.position) / 2 / h,
                                   atol=1e-6)
        np.testing.assert_allclose(tr.sample(t).velocity[3:],
                                   pin.log3(b.rotation @ a.rotation.T) / 2 / h, atol=1e-6)
        np.testing.assert_allclose(tr.sample(t).acceleration, (b.velocity - a.velocity) / 2 / h,
                                   atol=1e-4)
