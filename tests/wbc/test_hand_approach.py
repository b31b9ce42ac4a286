"""The swinging palm's approach damper: its rows against finite differences of the palm's
corners, and the QP keeping the corners' approach speed within the bound."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.hand import palm_rectangle_local
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.wbc import ControllerParams, SupportChangeCommand, WholeBodyController
from pushrec_cosim.wbc.approach import ApproachParams, approach_rows
from pushrec_cosim.wbc.dynamics import DynamicsComputer

DT = 0.01
NORMAL = np.array([-1.0, 0.0, 0.0])       # a wall to the right, facing the VH
PARAMS = ApproachParams()          # the defaults: 0.3 m/s, 0.05 s, 1e3 J/(m/s^2)^2


@pytest.fixture(scope="module")
def vh_model():
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    return vh, model


def _state(vh, model, seed: int):
    rng = np.random.default_rng(seed)
    q = initial_configuration(vh, "standing", None)
    q[7 + vh.joint_index("right_shoulder_abduction")] = np.radians(45.0)
    q[7 + vh.joint_index("right_wrist_flexion")] = np.radians(50.0)
    q[7:] += rng.normal(scale=0.05, size=model.nv - 6)
    v = rng.normal(scale=1.0, size=model.nv)
    return q, v, rng


def _corners(model, q: np.ndarray) -> np.ndarray:
    """The palm's corners in the world (4, 3), m, by forward kinematics alone."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    oMf = data.oMf[model.getFrameId("right_palm")]
    local = np.c_[palm_rectangle_local(), np.zeros(4)]
    return oMf.translation + local @ oMf.rotation.T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rows_are_the_corners_normal_velocity_and_acceleration(vh_model, seed):
    vh, model = vh_model
    q, v, rng = _state(vh, model, seed)
    vdot = rng.normal(scale=5.0, size=model.nv)
    palm = DynamicsComputer(model, ["right_palm"]).compute(q, v).frames["right_palm"]
    target = palm.position_world - 0.2 * NORMAL          # the wall 0.2 m away
    rows = approach_rows(palm, target, NORMAL, DT, PARAMS)
    assert rows is not None and rows.J.shape == (4, model.nv)
    # the corners' normal rate and acceleration along q(t) = q + t v + t^2/2 vdot
    h = 1e-4

    def at(t: float) -> np.ndarray:
        return _corners(model, pin.integrate(model, q, t * v + 0.5 * t * t * vdot)) @ NORMAL

    rate = (at(h) - at(-h)) / (2 * h)
    acc = (at(h) - 2 * at(0.0) + at(-h)) / h**2
    assert np.all(rate != 0.0)
    d = (_corners(model, q) - target) @ NORMAL
    bound = -(np.maximum(d, 0.0) / PARAMS.time_s + PARAMS.touch_speed_m_s)
    # the row: n.J_c vdot >= (bound - rate) / dt - n.a0_c, so n.J_c vdot - a_min is
    # the corner's normal acceleration less (bound - rate) / dt
    predicted = rows.J @ vdot - rows.a_min + (bound - rate) / DT
    np.testing.assert_allclose(predicted, acc, atol=1e-3 * max(1.0, np.abs(acc).max()))


def _normal_speed_after(model, q, v, vdot, target) -> np.ndarray:
    """The corners' normal velocity after a step of ``vdot`` (m/s), by finite differences."""
    h = 1e-4

    def at(t: float) -> np.ndarray:
        return _corners(model, pin.integrate(model, q, t * v + 0.5 * t * t * vdot)) @ NORMAL

    return (at(h) - at(-h)) / (2 * h) + DT * (at(h) - 2 * at(0.0) + at(-h)) / h**2


@pytest.mark.parametrize("gap_m", [0.01, 0.2])
def test_the_controller_slows_a_palm_thrown_at_the_wall(vh_model, gap_m):
    # the joint acceleration cap (200 rad/s^2) bounds what one 10 ms step can take off the
    # speed: the damper acts from T = 0.05 s away; here one step, near the wall (the bound
    # active: slower) and far from it (inactive: the same step)
    vh, model = vh_model
    q = initial_configuration(vh, "standing", None)
    q[7 + vh.joint_index("right_shoulder_abduction")] = np.radians(45.0)
    q[7 + vh.joint_index("right_wrist_flexion")] = np.radians(60.0)
    corners = _corners(model, q)
    target = corners[np.argmax(corners @ -NORMAL)] - gap_m * NORMAL    # the wall
    # the arm abducting: the nearest corner at 2.5 m/s towards the wall
    k = 6 + vh.joint_index("right_shoulder_abduction")
    v = np.zeros(model.nv)
    v[k] = 1.0
    v[k] *= 2.5 / -_normal_speed_after(model, q, v, np.zeros(model.nv), target).min()
    d = (corners - target) @ NORMAL
    bound = -(d / PARAMS.time_s + PARAMS.touch_speed_m_s)
    speeds = {}
    for on in (False, True):
        params = ControllerParams(hand_approach=PARAMS if on else ApproachParams(0.0))
        wbc = WholeBodyController(model, dict(vh.sole_frames), params,
                                  palm_frames={"right_hand": "right_palm"})
        palm = tuple(float(x) for x in target)
        wbc.set_command(SupportChangeCommand("right_hand", palm, tuple(NORMAL), 0.0, 0.2,
                                             0.6))
        out = wbc.step(0.02, q, v, {"left_foot": True, "right_foot": True,
                                    "right_hand": False})
        assert out.tracking and "right_hand" not in out.contacts and not out.relaxed
        speeds[on] = _normal_speed_after(model, q, v, out.result.vdot, target)
    if gap_m < 0.05:
        assert np.any(speeds[False] < bound)                # beyond the bound without it
        assert np.all(speeds[True] > speeds[False] + 0.1)   # at least 0.1 m/s slower
    else:
        assert np.all(speeds[False] > bound)                # the bound is not active
        np.testing.assert_allclose(speeds[True], speeds[False], atol=1e-6)


def test_off_with_no_touch_speed(vh_model):
    vh, model = vh_model
    q, v, _ = _state(vh, model, 4)
    palm = DynamicsComputer(model, ["right_palm"]).compute(q, v).frames["right_palm"]
    off = ApproachParams(touch_speed_m_s=0.0)
    assert approach_rows(palm, palm.position_world, NORMAL, DT, off) is None
