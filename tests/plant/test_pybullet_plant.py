"""The PyBullet plant: conventions, impulse, standing with a test PD, determinism."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.holding_pd import GravityCompensatingPD

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.body_geometry import ANKLE_LEFT_WORLD_M, ANKLE_RIGHT_WORLD_M
from pushrec_cosim.model.environment import parse_environment
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.plant import PushSpec, PyBulletPlant, steps_per_period
from pushrec_cosim.plant.pybullet_plant import LINK_FRICTION, pb


@pytest.fixture(scope="module")
def pin_model():
    return load_pinocchio()


def _far_away_floor() -> object:
    # No ground in reach: a plane 100 m below so the environment is not empty.
    return parse_environment({"environment": {"name": "void"}, "surface": [
        {"name": "far", "type": "plane", "point": [0, 0, -100.0], "normal": [0, 0, 1],
         "mu": 0.8}]})


def test_q_v_follow_pinocchio_conventions(env1, pin_model):
    """Random (q, v): reset then observe returns them, and the COM agrees with Pinocchio."""
    model, data = pin_model
    rng = np.random.default_rng(3)
    with PyBulletPlant(env1) as plant:
        for _ in range(3):
            q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
            q[:3] = [0.1, -0.2, 1.5]
            v = rng.normal(size=model.nv)
            plant.reset(q, v)
            obs = plant.observe()
            np.testing.assert_allclose(obs.q[7:], q[7:], atol=1e-12)
            np.testing.assert_allclose(obs.q[:3], q[:3], atol=1e-9)
            # Same rotation (quaternions up to sign).
            assert abs(abs(obs.q[3:7] @ q[3:7]) - 1) < 1e-9
            np.testing.assert_allclose(obs.v, v, atol=1e-9)
            com = pin.centerOfMass(model, data, q, v)
            np.testing.assert_allclose(obs.com_world, com, atol=1e-9)
            np.testing.assert_allclose(obs.com_velocity_world, data.vcom[0], atol=1e-9)


def test_standing_pose_puts_ankles_at_table_1(env1, pin_model):
    model, data = pin_model
    with PyBulletPlant(env1) as plant:
        q = plant.observe().q
    pin.framesForwardKinematics(model, data, q)
    left = data.oMf[model.getFrameId("left_sole")].translation
    right = data.oMf[model.getFrameId("right_sole")].translation
    np.testing.assert_allclose(left, ANKLE_LEFT_WORLD_M, atol=1e-9)
    np.testing.assert_allclose(right, ANKLE_RIGHT_WORLD_M, atol=1e-9)


def test_impulse_without_gravity_gives_p_over_m():
    """600 N for 0.1 s on the pelvis, no gravity, no ground: COM dv = 60/79 m/s (0.5 %)."""
    with PyBulletPlant(_far_away_floor(), gravity_world=(0, 0, 0)) as plant:
        plant.set_push(PushSpec("pelvis", (0.0, 600.0, 0.0), onset_s=0.0, duration_s=0.1))
        v0 = plant.observe().com_velocity_world
        tau = np.zeros(len(plant.joint_ids))
        plant.step(tau, 200)
        dv = plant.observe().com_velocity_world - v0
    expected = np.array([0.0, 60.0 / 79.0, 0.0])
    err = np.linalg.norm(dv - expected) / np.linalg.norm(expected)
    print(f"impulse: dv = {dv} m/s, relative error {err:.2e}")
    assert err < 5e-3


def test_standing_with_holding_pd_on_env1(env1, pin_model):
    """2 s with a gravity-compensating joint PD (a test helper): soles stay, COM drift < 5 mm.

    Upright posture (zero angles), not the plant's default quiet stance, and 100 contact
    solver iterations, not the default 20. The helper's feed-forward assumes the
    minimum-norm split of the weight between the soles, which the contact solver reaches
    only when converged: measured COM drift in 2 s 3.3 mm with 100 iterations, 8.5 with 50,
    23 with 30 and 35 with 20 (and 35 mm from the quiet stance with 100; cause not
    investigated, it is a test helper). The product controller holds the quiet stance for
    5 s with the defaults (tests/recovery/test_paper_cases.py).
    """
    model, _ = pin_model
    with PyBulletPlant(env1, solver_iterations=100) as plant:
        plant.reset(initial_configuration(plant.vh, "upright"))  # zero angles, arms at rest
        pd = GravityCompensatingPD(model, plant.observe().q)
        obs0 = plant.observe()
        soles0 = {k: v.copy() for k, v in obs0.sole_wrench_world.items()}
        for _ in range(200):
            obs = plant.observe()
            plant.step(pd(obs.q, obs.v), 10)
        obs = plant.observe()
    assert not obs.fallen
    assert obs.sole_in_contact == {"left_foot": True, "right_foot": True,
                                   "left_hand": False, "right_hand": False}
    drift = np.linalg.norm(obs.com_world - obs0.com_world)
    print(f"COM drift after 2 s: {drift * 1e3:.3f} mm")
    assert drift < 5e-3
    total = sum(obs.sole_wrench_world[s][:3] for s in ("left_foot", "right_foot"))
    np.testing.assert_allclose(total[2], plant.mass_kg * 9.81, rtol=0.02)
    # at t = 0, before the first physics step, each sole has a reading and it is zero: no
    # contact has been solved yet (the weight above is the solver's, not a preset value)
    assert set(soles0) == set(obs.sole_wrench_world) == {"left_foot", "right_foot",
                                                         "left_hand", "right_hand"}
    for w in soles0.values():
        assert w.shape == (6,)
        np.testing.assert_array_equal(w, 0.0)
    assert not any(obs0.sole_in_contact.values())


def test_same_inputs_same_outputs_bit_for_bit(env1):
    def run() -> np.ndarray:
        with PyBulletPlant(env1) as plant:
            plant.set_push(PushSpec("pelvis", (0.0, 300.0, 0.0), 0.0, 0.1))
            tau = np.full(len(plant.joint_ids), 0.5)
            plant.step(tau, 300)
            o = plant.observe()
            return np.concatenate([o.q, o.v, o.com_world])

    a, b = run(), run()
    assert np.array_equal(a, b)


def test_control_period_must_be_a_whole_multiple():
    assert steps_per_period(0.01, 1e-3) == 10
    with pytest.raises(StudySpecError, match="whole multiple"):
        steps_per_period(0.0105, 1e-3)


def test_bad_torques_and_links_are_clear_errors(env1):
    with PyBulletPlant(env1) as plant:
        with pytest.raises(StudySpecError, match="NaN"):
            plant.step(np.full(len(plant.joint_ids), np.nan))
        with pytest.raises(StudySpecError, match="shape"):
            plant.step(np.zeros(3))
        with pytest.raises(StudySpecError, match="unknown link"):
            plant.set_push(PushSpec("tail", (1.0, 0, 0), 0, 1))


def test_pybullet_clears_torques_after_each_step(env1):
    """Why step() re-sends tau before every internal step: a TORQUE_CONTROL command acts
    for one stepSimulation only (sending it once equals sending it, then zeros)."""
    from pushrec_cosim.plant.pybullet_plant import pb

    tau = np.random.default_rng(0).normal(scale=20.0, size=39).tolist()

    def run(schedule) -> bytes:
        with PyBulletPlant(env1) as plant:
            for forces in schedule:
                if forces is not None:
                    pb.setJointMotorControlArray(plant.body, plant.joint_ids, pb.TORQUE_CONTROL,
                                                 forces=forces, physicsClientId=plant._cid)
                pb.stepSimulation(physicsClientId=plant._cid)
            obs = plant.observe()
            return np.concatenate([obs.q, obs.v]).tobytes()

    once = run([tau] + [None] * 4)
    assert once == run([tau] + [[0.0] * 39] * 4)
    assert once != run([tau] * 5)


def test_solver_iterations_reach_the_engine(env1):
    from pushrec_cosim.plant.quiet import import_pybullet_quietly

    pb = import_pybullet_quietly()
    for n in (20, 100):
        with PyBulletPlant(env1, solver_iterations=n) as plant:
            params = pb.getPhysicsEngineParameters(physicsClientId=plant._cid)
            assert params["numSolverIterations"] == n


@pytest.mark.parametrize("index, speed, what", [(6 + 20, 150.0, "rate beyond a human body's"),
                                                (0, 25.0, "pelvis's linear speed"),
                                                (4, 120.0, "pelvis's angular rate")])
def test_speeds_beyond_a_human_bodys_are_a_diverged_plant(env1, index, speed, what):
    from pushrec_cosim.errors import PlantDiverged
    from pushrec_cosim.model.vh import build_vh

    plant = PyBulletPlant(env1, self_collision=False)
    try:
        q = plant.observe().q.copy()
        v = np.zeros(45)
        v[index] = 50.0 if index >= 6 else 5.0  # fast, but a body's: not diverged
        plant.reset(q, v)
        plant.observe()
        v[index] = speed
        plant.reset(q, v)
        with pytest.raises(PlantDiverged, match=what) as exc:
            plant.observe()
        if index >= 6:
            assert build_vh().joint_names[index - 6] in str(exc.value)
    finally:
        plant.close()


def test_a_plant_without_visual_shapes_moves_the_same(env1):
    # a run's plant loads the VH without its visual shapes (nothing draws it): the same
    # states and contact wrenches, bit for bit, under a push and varying torques
    push = PushSpec("thorax", (0.0, 300.0, 0.0), 0.0, 0.1)
    rng = np.random.default_rng(0)
    taus = rng.normal(scale=0.3, size=(30, 39))   # small: the light wrists stay slow
    runs = []
    for visual in (True, False):
        with PyBulletPlant(env1, visual_shapes=visual) as plant:
            plant.set_push(push)
            rows = []
            for tau in taus:
                plant.step(tau, 10)
                obs = plant.observe()
                rows.append(np.concatenate([obs.q, obs.v, obs.com_world,
                                            *obs.sole_wrench_world.values()]))
            runs.append(np.array(rows))
    assert np.abs(runs[0][-1, 7:46] - runs[0][0, 7:46]).max() > 0.01   # it moved
    np.testing.assert_array_equal(runs[0], runs[1])


def test_a_sliding_sole_has_the_surfaces_friction(env1):
    """Soles sliding on env1 (mu 0.8): every contact point's friction is at 0.8 of its normal.

    The VH's links have friction 1.0 and PyBullet multiplies the two coefficients. Main
    561cf63 gave 0.4: the links' friction was set in the same ``changeDynamics`` call as a
    body-wide setting and PyBullet dropped it (left the default 0.5), so the soles slid on
    the 30° slope at 0.4 of the normal force (docs/robustness.md, Session 10).
    """
    with PyBulletPlant(env1) as plant:
        plant.reset(initial_configuration(plant.vh, "standing"))
        zero = np.zeros(len(plant.joint_ids))
        plant.step(zero, 20)                     # on the ground
        obs = plant.observe()
        v = obs.v.copy()
        v[0] = 0.5                               # the whole body sliding forward, 0.5 m/s
        plant.reset(obs.q, v)
        plant.step(zero, 1)
        ratios = [np.hypot(cp[10], cp[12]) / cp[9]
                  for cp in pb.getContactPoints(plant.body, plant._env_bodies[0],
                                                physicsClientId=plant._cid) if cp[9] > 1.0]
        links = {pb.getDynamicsInfo(plant.body, i, physicsClientId=plant._cid)[1]
                 for i in plant.link_names}
    assert links == {LINK_FRICTION}
    assert len(ratios) >= 4
    np.testing.assert_allclose(ratios, 0.8 * LINK_FRICTION, rtol=1e-3)


def test_pybullet_drops_link_friction_set_with_a_body_wide_setting():
    """Why the plant sets a link's friction in a call of its own (a PyBullet 3.2 pitfall).

    With ``maxJointVelocity`` in the same call, a link's ``lateralFriction`` goes to the base:
    the link keeps PyBullet's default 0.5. If this fails, PyBullet changed, and the comment in
    ``PyBulletPlant._index_links_and_joints`` is stale.
    """
    c = pb.connect(pb.DIRECT)
    try:
        base = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.1] * 3, physicsClientId=c)
        body = pb.createMultiBody(1.0, base, linkMasses=[1.0], linkCollisionShapeIndices=[base],
                                  linkVisualShapeIndices=[-1], linkPositions=[[0, 0, 0.5]],
                                  linkOrientations=[[0, 0, 0, 1]],
                                  linkInertialFramePositions=[[0, 0, 0]],
                                  linkInertialFrameOrientations=[[0, 0, 0, 1]],
                                  linkParentIndices=[0], linkJointTypes=[pb.JOINT_REVOLUTE],
                                  linkJointAxis=[[1, 0, 0]], physicsClientId=c)
        pb.changeDynamics(body, 0, lateralFriction=1.0, maxJointVelocity=1e4, physicsClientId=c)
        together = pb.getDynamicsInfo(body, 0, physicsClientId=c)[1]
        pb.changeDynamics(body, 0, lateralFriction=1.0, physicsClientId=c)
        alone = pb.getDynamicsInfo(body, 0, physicsClientId=c)[1]
    finally:
        pb.disconnect(c)
    assert (together, alone) == (0.5, 1.0)
