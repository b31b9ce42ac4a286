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


@pytest.mark.parametrize("com_ahead_m", [0.055, 0.0575, 0.06, 0.0625, 0.065])
def test_at_rest_the_damper_keeps_the_arms_where_they_hang(vh_model, com_ahead_m):
    """The safety distance is below every arm-body gap of the quiet stances the benchmarks
    start from (10.4 mm): standing still, every row lets its arm approach (a_min < 0)."""
    vh, model, geom = vh_model
    clear = ArmClearance(model, geom)
    q = initial_configuration(vh, "standing", com_ahead_m)
    rows = clear.rows(q, np.zeros(model.nv), 0.01)
    assert rows is not None
    gaps = [d for _, _, d in rows.pairs]
    assert min(gaps) > ClearanceParams().safety_m
    assert np.all(rows.a_min < 0.0)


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


def _random_states(vh, model, n, seed):
    """A random walk of ``n`` states (q, v): the rest pose moved by up to the joint limits'
    range, the base turned and moved, random velocities. Consecutive states are near each
    other (hpp-fcl starts each pair's GJK at its last result) and every fourth is anywhere
    in the joints' ranges (the arms through the trunk too)."""
    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    q = _standing(vh)
    for i in range(n):
        q = q.copy()
        if i % 4 == 3:
            q[7:] = rng.uniform(lo, hi)
        else:
            q[7:] = np.clip(q[7:] + rng.normal(scale=0.1, size=lo.size), lo, hi)
        q[:3] += rng.normal(scale=0.05, size=3)
        quat = pin.Quaternion(q[6], *q[3:6]) * pin.Quaternion(
            pin.rpy.rpyToMatrix(*rng.normal(scale=0.1, size=3)))
        q[3:7] = quat.normalized().coeffs()
        yield q, rng.normal(scale=2.0, size=model.nv)


def _reference_rows(clear, q, v, dt):
    """The rows as Session 7 built them: all pairs one by one, the sphere test in the
    loop, the kinematics and Jacobians at every step, numpy's cross products."""
    p, m, d, g, gd = clear.params, clear.model, clear.data, clear.geometry, clear.geometry_data
    pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
    pin.computeJointJacobians(m, d)
    pin.updateGeometryPlacements(m, d, g, gd)

    def point(joint, x):
        J = pin.getJointJacobian(m, d, joint, pin.LOCAL_WORLD_ALIGNED)
        r = x - d.oMi[joint].translation
        vel = pin.getVelocity(m, d, joint, pin.LOCAL_WORLD_ALIGNED)
        acc = pin.getAcceleration(m, d, joint, pin.LOCAL_WORLD_ALIGNED)
        vp = vel.linear + np.cross(vel.angular, r)
        return (J[:3] - pin.skew(r) @ J[3:],
                acc.linear + np.cross(acc.angular, r) + np.cross(vel.angular, vp))

    centre = [gd.oMg[i].translation for i in range(len(g.geometryObjects))]
    rows, a_min, pairs = [], [], []
    for k, pair in enumerate(g.collisionPairs):
        i, j = pair.first, pair.second
        if (np.linalg.norm(centre[i] - centre[j]) - clear._radius[i] - clear._radius[j]
                >= p.influence_m):
            continue
        res = pin.computeDistance(g, gd, k)
        dist = float(res.min_distance)
        if dist >= p.influence_m:
            continue
        n = np.asarray(res.normal, float)
        ob, oa = g.geometryObjects[i], g.geometryObjects[j]
        Ja, aa = point(oa.parentJoint, np.asarray(res.getNearestPoint2(), float))
        Jb, ab = point(ob.parentJoint, np.asarray(res.getNearestPoint1(), float))
        row = n @ (Ja - Jb)
        rows.append(row)
        a_min.append((-(dist - p.safety_m) / p.time_s - float(row @ v)) / dt
                     - float(n @ (aa - ab)))
        pairs.append((m.frames[oa.parentFrame].name, m.frames[ob.parentFrame].name, dist))
    return pairs, rows, a_min


@pytest.mark.parametrize("influence_m", [0.05, 0.2])
def test_the_rows_are_bitwise_those_of_the_pair_by_pair_loop(vh_model, influence_m):
    """On the same sequence of states the fast path gives the pairs, rows and bounds of
    the loop it replaced, to the bit (the broad phase computes the same pairs, so each
    pair's GJK warm start has the same history). The distance alone: no look-ahead."""
    vh, model, geom = vh_model
    params = ClearanceParams(influence_m=influence_m, lookahead_s=0.0)
    fast, ref = ArmClearance(model, geom, params), ArmClearance(model, geom, params)
    n_rows = steps_with_rows = 0
    for q, v in _random_states(vh, model, 400, seed=7):
        rows = fast.rows(q, v, 0.01)
        pairs, J, a_min = _reference_rows(ref, q, v, 0.01)
        if rows is None:
            assert pairs == []
            continue
        assert rows.pairs == tuple(pairs)
        assert np.array_equal(rows.J, np.array(J))
        assert np.array_equal(rows.a_min, np.array(a_min))
        n_rows += len(pairs)
        steps_with_rows += 1
    assert steps_with_rows >= 100 and n_rows >= 300   # the comparison saw rows


def test_the_sphere_test_never_drops_a_pair_the_exact_distances_keep(vh_model):
    """Every pair an exact distance of all pairs puts closer than the influence distance
    passes the bounding-sphere test, and each sphere gap is below the exact distance."""
    vh, model, geom = vh_model
    clear = ArmClearance(model, geom)
    g, gd = clear.geometry, clear.geometry_data
    tol = max(gd.distanceRequests[0].gjk_tolerance, gd.distanceRequests[0].epa_tolerance)
    exact_near = 0
    for q, _ in _random_states(vh, model, 300, seed=11):
        pin.forwardKinematics(model, clear.data, q)
        pin.updateGeometryPlacements(model, clear.data, g, gd)
        dist = np.array([pin.computeDistance(g, gd, k).min_distance
                         for k in range(len(g.collisionPairs))])
        centre = np.array([gd.oMg[i].translation for i in range(len(g.geometryObjects))])
        gap = (np.linalg.norm(centre[clear._body] - centre[clear._arm], axis=1)
               - clear._radius_body - clear._radius_arm)
        assert np.all(gap <= dist + tol)
        for influence_m in (0.01, 0.05, 0.2):
            kept = set(np.flatnonzero(dist < influence_m).tolist())
            assert kept <= set(clear._sphere_candidates(influence_m))
            exact_near += len(kept)
    assert exact_near >= 500


def test_the_cross_product_rounds_as_numpy():
    from pushrec_cosim.geometry.rotation import cross3 as _cross

    rng = np.random.default_rng(5)
    for a, b in rng.normal(scale=10.0, size=(1000, 2, 3)):
        assert np.array_equal(_cross(a, b), np.cross(a, b))


def _all_distances(clear, model, q):
    """Exact distance (m) of every pair of ``clear``, in pair order."""
    g, gd = clear.geometry, clear.geometry_data
    pin.forwardKinematics(model, clear.data, q)
    pin.updateGeometryPlacements(model, clear.data, g, gd)
    return np.array([pin.computeDistance(g, gd, k).min_distance
                     for k in range(len(g.collisionPairs))])


def test_the_look_ahead_rate_is_the_distance_rate_by_finite_differences(vh_model):
    """The rate that decides a farther pair's row is ``d'``: the distance's derivative
    along ``v`` (central differences), for the pairs apart by more than 1 cm where the
    distance is smooth (forward and backward differences agree: not where a face turns
    parallel to the other shape's, where the witness points jump)."""
    vh, model, geom = vh_model
    clear = ArmClearance(model, geom)
    h, checked = 1e-6, 0
    for q, v in _random_states(vh, model, 60, seed=5):
        d0 = _all_distances(clear, model, q)
        dp = _all_distances(clear, model, pin.integrate(model, q, h * v))
        dm = _all_distances(clear, model, pin.integrate(model, q, -h * v))
        pin.forwardKinematics(model, clear.data, q, v, np.zeros(model.nv))
        pin.updateGeometryPlacements(model, clear.data, clear.geometry, clear.geometry_data)
        fwd, bwd = (dp - d0) / h, (d0 - dm) / h
        smooth = np.abs(fwd - bwd) <= 1e-4 + 1e-4 * np.abs(fwd)
        for k in np.flatnonzero((d0 > 0.01) & smooth):
            res = pin.computeDistance(clear.geometry, clear.geometry_data, int(k))
            fd = (dp[k] - dm[k]) / (2 * h)
            assert clear._rate(int(k), res) == pytest.approx(fd, rel=1e-3, abs=1e-4)
            checked += 1
    assert checked >= 500


def test_the_moving_sphere_test_never_drops_a_pair_the_look_ahead_keeps(vh_model):
    """Every pair whose exact distance, extrapolated at its finite-difference rate over
    the look-ahead, falls below the influence distance passes the broad phase."""
    vh, model, geom = vh_model
    p = ClearanceParams()
    clear = ArmClearance(model, geom, p)
    h, kept_beyond = 1e-6, 0
    for q, v in _random_states(vh, model, 200, seed=13):
        v = 5.0 * v                                    # up to ~10 m/s at the hands
        d0 = _all_distances(clear, model, q)
        rate = (_all_distances(clear, model, pin.integrate(model, q, h * v)) - d0) / h
        keep = d0 + p.lookahead_s * np.minimum(rate, 0.0) < p.influence_m - 1e-6
        pin.forwardKinematics(model, clear.data, q, v, np.zeros(model.nv))
        pin.updateGeometryPlacements(model, clear.data, clear.geometry, clear.geometry_data)
        got = set(clear._moving_candidates(p.influence_m, p.lookahead_s))
        assert set(np.flatnonzero(keep).tolist()) <= got
        kept_beyond += int(np.sum(keep & (d0 >= p.influence_m)))
    assert kept_beyond >= 20          # the look-ahead kept pairs the distance alone drops


def test_a_fast_arm_beyond_the_influence_distance_gets_its_row(vh_model):
    """The left arm abducted 40 deg, swung back at the trunk: at 2 rad/s its pairs stay
    out of the rows (distance alone and look-ahead alike); at 20 rad/s (the hand at
    about 12 m/s) the look-ahead gives the hand-pelvis pair its damper row, with the
    damper's bound at the row's rate."""
    vh, model, geom = vh_model
    q = _standing(vh, left_shoulder_abduction=0.7)
    p = ClearanceParams()
    near = ArmClearance(model, geom, ClearanceParams(lookahead_s=0.0))
    ahead = ArmClearance(model, geom, p)
    d0 = _distances(ahead, model, q)
    farther = {k for k, d in d0.items() if d >= p.influence_m and k[0] == "left_hand"}
    assert ("left_hand", "pelvis") in farther or ("left_hand", "left_thigh") in farther
    for speed, expect in ((-2.0, False), (-20.0, True)):
        v = np.zeros(model.nv)
        v[6 + vh.joint_names.index("left_shoulder_abduction")] = speed
        got = ahead.rows(q, v, 0.01)
        pairs = set() if got is None else {(a, b) for a, b, _ in got.pairs}
        base = near.rows(q, v, 0.01)
        assert not ({(a, b) for a, b, _ in base.pairs} & farther)
        assert bool(pairs & farther) == expect
        if expect:
            for (a, b, d), row in zip(got.pairs, got.J, strict=True):
                if (a, b) in farther:
                    rate = float(row @ v)
                    assert d + p.lookahead_s * rate < p.influence_m <= d
