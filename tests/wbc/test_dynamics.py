"""Pinocchio terms and the kinetic-energy split (paper eqs. (2)-(4), (9)-(11))."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.wbc.dynamics import DynamicsComputer, kinetic_energies


def _random_state(model, rng):
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    q[:3] = rng.uniform(-1.0, 1.0, 3)
    return q, rng.normal(size=model.nv)


@pytest.mark.parametrize("seed", range(10))
def test_energy_split_identities(test_model, seed):
    rng = np.random.default_rng(seed)
    dc = DynamicsComputer(test_model.model, list(test_model.sole_frames.values()))
    q, v = _random_state(test_model.model, rng)
    t = dc.compute(q, v)
    e_k, e_com, e_int = kinetic_energies(t, v)
    assert abs(e_com + e_int - e_k) <= 1e-10 * e_k
    ref = 0.5 * t.mass_kg * float(t.com_velocity_world @ t.com_velocity_world)
    assert abs(e_com - ref) <= 1e-10 * ref
    # M_v v is the linear momentum: centroidal map agrees in norm
    assert np.isclose(np.linalg.norm(t.M[0:3] @ v), np.linalg.norm(t.centroidal_momentum[:3]),
                      rtol=1e-10)
    # the internal part is positive semi-definite (Koenig)
    assert np.linalg.eigvalsh(t.M_w).min() > -1e-9 * np.linalg.eigvalsh(t.M).max()


@pytest.mark.parametrize("seed", range(3))
def test_frame_jacobian_and_drift_match_finite_differences(test_model, seed):
    model = test_model.model
    rng = np.random.default_rng(100 + seed)
    dc = DynamicsComputer(model, list(test_model.sole_frames.values()))
    q, v = _random_state(model, rng)
    a = rng.normal(size=model.nv)
    t = dc.compute(q, v)
    h = 1e-6
    for frame in test_model.sole_frames.values():
        fs = t.frames[frame]
        tp = dc.compute(pin.integrate(model, q, v * h + 0.5 * a * h * h), v + a * h)
        tm = dc.compute(pin.integrate(model, q, -v * h + 0.5 * a * h * h), v - a * h)
        fd = (tp.frames[frame].twist_world - tm.frames[frame].twist_world) / (2 * h)
        np.testing.assert_allclose(fs.jacobian @ a + fs.drift, fd,
                                   atol=1e-5 * (1 + np.abs(fd).max()))
        dp = (tp.frames[frame].position_world - tm.frames[frame].position_world) / (2 * h)
        np.testing.assert_allclose(fs.twist_world[:3], dp, atol=1e-6 * (1 + np.abs(dp).max()))


def test_dynamics_match_rnea(test_model):
    model = test_model.model
    rng = np.random.default_rng(7)
    dc = DynamicsComputer(model, list(test_model.sole_frames.values()))
    q, v = _random_state(model, rng)
    a = rng.normal(size=model.nv)
    t = dc.compute(q, v)
    # the equation of motion with the joints' passive damping: M a + h = rnea + D v
    tau = pin.rnea(model, model.createData(), q, v, a) + model.damping * v
    np.testing.assert_allclose(t.M @ a + t.h, tau, atol=1e-9 * np.abs(tau).max())


@pytest.mark.parametrize("seed", range(3))
def test_terms_are_the_separate_algorithms_terms(test_model, seed):
    # against forwardKinematics(q, v, 0) + computeJointJacobians + crba + nonLinearEffects
    # + ccrba on a fresh Data: a guard for a faster path (computeAllTerms gives the same
    # values to 1e-14 but measured 10-15 % slower here, docs/performance.md)
    model = test_model.model
    rng = np.random.default_rng(200 + seed)
    dc = DynamicsComputer(model, list(test_model.sole_frames.values()))
    q, v = _random_state(model, rng)
    t = dc.compute(q, v)
    data = model.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data)
    pin.updateFramePlacements(model, data)
    for name in test_model.sole_frames.values():
        fid = model.getFrameId(name)
        fs = t.frames[name]
        np.testing.assert_allclose(fs.jacobian, pin.getFrameJacobian(model, data, fid, lwa),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            fs.drift, pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector,
            rtol=0, atol=1e-10)
        np.testing.assert_allclose(fs.twist_world,
                                   pin.getFrameVelocity(model, data, fid, lwa).vector,
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(fs.position_world, data.oMf[fid].translation, rtol=0,
                                   atol=1e-12)
    M = pin.crba(model, data, q).copy()
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(t.M, M, rtol=0, atol=1e-10 * np.abs(M).max())
    h = pin.nonLinearEffects(model, data, q, v) + model.damping * v
    np.testing.assert_allclose(t.h, h, rtol=0, atol=1e-10 * np.abs(h).max())
    pin.ccrba(model, data, q, v)
    np.testing.assert_allclose(t.centroidal_momentum, data.hg.vector, rtol=0,
                               atol=1e-10 * (1 + np.abs(data.hg.vector).max()))
    np.testing.assert_allclose(t.com_world, data.com[0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("bad", ["q_nan", "v_nan", "q_size", "v_inf"])
def test_bad_state_is_rejected(test_model, bad):
    model = test_model.model
    dc = DynamicsComputer(model, list(test_model.sole_frames.values()))
    q, v = test_model.q_standing.copy(), np.zeros(model.nv)
    if bad == "q_nan":
        q[10] = np.nan
    elif bad == "v_nan":
        v[3] = np.nan
    elif bad == "v_inf":
        v[-1] = np.inf
    else:
        q = q[:-1]
    with pytest.raises(ValueError, match="non-finite|entries"):
        dc.compute(q, v)


def test_a_subset_of_frames_gives_the_same_terms(test_model):
    # the controller computes only the frames it reads (the soles, a palm in use): the
    # frames computed and every other term are bit for bit those of all frames
    model = test_model.model
    frames = list(test_model.sole_frames.values())
    dc = DynamicsComputer(model, frames)
    q, v = _random_state(model, np.random.default_rng(3))
    every, some = dc.compute(q, v), dc.compute(q, v, frames[:1])
    assert list(some.frames) == frames[:1] and len(every.frames) == len(frames)
    for name in ("position_world", "rotation_world", "twist_world", "jacobian", "drift"):
        np.testing.assert_array_equal(getattr(some.frames[frames[0]], name),
                                      getattr(every.frames[frames[0]], name))
    for name in ("M", "h", "com_world", "com_velocity_world", "M_v", "M_w"):
        np.testing.assert_array_equal(getattr(some, name), getattr(every, name))
