"""The arm-body clearance rows of the whole-body QP (pushrec_cosim.wbc.clearance)."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.pinocchio_model import collision_geometry, load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.wbc import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.clearance import ArmClearance, ClearanceParams


@pytest.fixture(scope="module")
def vh_model():
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    return vh, model, collision_geometry(model, vh)


def _standing(vh, **angles):
    q = initial_configuration(vh, "standing", None).copy()
    for joint, angle in angles.items():
        q[7 + vh.joint_names.index(joint)] = angle
    return q


def _distances(clear, model, q):
    g, gd = clear.geometry, clear.geometry_data
    pin.forwardKinematics(model, clear.data, q)
    pin.updateGeometryPlacements(model, clear.data, g, gd)
    return {(model.frames[g.geometryObjects[p.second].parentFrame].name,
             model.frames[g.geometryObjects[p.first].parentFrame].name):
            pin.computeDistance(g, gd, k).min_distance for k, p in enumerate(g.collisionPairs)}


def test_the_pairs_near_the_hanging_arms_and_none_adjacent(vh_model):
    vh, model, geom = vh_model
    clear = ArmClearance(model, geom)
    rows = clear.rows(_standing(vh), np.zeros(model.nv), 0.01)
    near = {(a, b): d for a, b, d in rows.pairs}
    # the rest pose leaves the upper arm 1 cm from the abdomen (model/posture.py: 9 mm)
    assert near[("left_upper_arm", "abdomen")] == pytest.approx(0.0095, abs=0.002)
    assert ("left_forearm", "pelvis") in near and ("right_forearm", "right_thigh") in near
    assert not any(b == "thorax" and a.endswith("upper_arm") for a, b in near)
    assert all(d < ClearanceParams().influence_m for d in near.values())
    # at rest the rows only ask to approach no faster than (d - d_s) / T
    p = ClearanceParams()
    expected = [-(d - p.safety_m) / p.time_s / 0.01 for d in near.values()]
    assert np.allclose(rows.a_min, expected, atol=1e-6)


def test_the_row_is_the_distance_rate_by_finite_differences(vh_model):
    vh, model, geom = vh_model
    clear = ArmClearance(model, geom)
    # the left arm bent: its hand's closest point to the pelvis is one corner
    q = _standing(vh, left_shoulder_abduction=0.0, left_elbow=0.3)
    rng = np.random.default_rng(3)
    v = np.zeros(model.nv)
    for j in ("left_shoulder_abduction", "left_shoulder_flexion", "left_elbow",
              "lumbar_lateral_bending"):
        v[6 + vh.joint_names.index(j)] = rng.normal()
    rows = clear.rows(q, v, 0.01)
    h = 1e-6
    d0, d1 = _distances(clear, model, q), _distances(clear, model, pin.integrate(model, q, h * v))
    checked = 0
    for (a, b, d), row in zip(rows.pairs, rows.J, strict=True):
        if a.startswith("left") and d > 0.01:   # apart, not touching along an edge
            assert row @ v == pytest.approx((d1[(a, b)] - d0[(a, b)]) / h, rel=0.05, abs=1e-3)
            checked += 1
    assert checked >= 1


def test_the_controller_slows_an_arm_swinging_into_the_trunk(vh_model):
    """The left arm adducting at 3 rad/s towards the abdomen: without the rows the QP lets
    it approach at the full speed; with them it approaches no faster than (d - d_s) / T
    after the step."""
    vh, model, geom = vh_model
    q = _standing(vh)
    v = np.zeros(model.nv)
    v[6 + vh.joint_names.index("left_shoulder_abduction")] = -3.0
    both = dict.fromkeys(vh.sole_frames, True)
    rates = {}
    for on in (False, True):
        ctrl = WholeBodyController(model, vh.sole_frames,
                                   ControllerParams(arm_clearance_m=0.05 if on else 0.0),
                                   geometry=geom)
        out = ctrl.step(0.0, q, v, both)
        probe = ArmClearance(model, geom)
        rows = probe.rows(q, v, 0.01)
        k = [i for i, (a, b, _) in enumerate(rows.pairs)
             if (a, b) == ("left_upper_arm", "abdomen")][0]
        v_next = v + 0.01 * out.result.vdot
        d = rows.pairs[k][2]
        rates[on] = (float(rows.J[k] @ v_next), -(d - probe.params.safety_m)
                     / probe.params.time_s)
        assert (ctrl.clearance is not None) == on
    off_rate, bound = rates[False]
    on_rate, _ = rates[True]
    assert off_rate < bound - 0.1           # the paper's QP: the arm keeps coming
    assert on_rate >= bound - 0.02          # the damper holds (up to its slack)
