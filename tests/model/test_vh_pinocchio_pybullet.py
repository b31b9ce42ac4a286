"""Pinocchio and PyBullet see the same VH: masses, COM, frames and mass matrix.

PyBullet conventions found here (``calculateMassMatrix`` with ``flags=0`` on a floating
base, 45 x 45): rows/cols are (omega_base, v_base, joint rates), i.e. angular first,
both base parts in the *base* frame (Pinocchio: linear first, base frame). The VH's
pelvis frame is its COM frame, so PyBullet's base (inertial) frame and Pinocchio's root
frame coincide. PyBullet's joint order (movable joints of ``getJointInfo``, skipping the
fixed sole joints) equals ``VirtualHuman.joint_names``; use ``joint_index_map`` anyway.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

from pushrec_cosim.model.pinocchio_model import load_pinocchio, standing_configuration
from pushrec_cosim.model.vh import build_vh, joint_index_map, urdf_path

#: PyBullet (omega, v, qdot) index -> Pinocchio (v, omega, qdot) index.
PB_TO_PIN = np.r_[3, 4, 5, 0, 1, 2, 6:45]


@pytest.fixture(scope="module")
def vh():
    return build_vh()


@pytest.fixture(scope="module")
def pin_model(vh):
    return load_pinocchio(vh)


@pytest.fixture(scope="module")
def bullet(vh):
    cid = p.connect(p.DIRECT)
    body = p.loadURDF(str(urdf_path(vh)), flags=p.URDF_USE_INERTIA_FROM_FILE,
                      useFixedBase=False, physicsClientId=cid)
    names = [p.getJointInfo(body, i, physicsClientId=cid)[1].decode()
             for i in range(p.getNumJoints(body, physicsClientId=cid))]
    yield cid, body, names
    p.disconnect(cid)


def _random_q(vh, rng) -> np.ndarray:
    quat = rng.normal(size=4)
    return np.concatenate([rng.normal(size=3), quat / np.linalg.norm(quat),
                           rng.uniform(vh.lower_rad, vh.upper_rad)])


def _set_bullet(bullet, vh, q, v=None) -> None:
    cid, body, names = bullet
    idx = joint_index_map(names, vh)
    p.resetBasePositionAndOrientation(body, q[:3], q[3:7], physicsClientId=cid)
    rot = pin.Quaternion(q[6], *q[3:6]).toRotationMatrix()
    if v is not None:  # Pinocchio base twist (local) -> PyBullet (world, base COM)
        p.resetBaseVelocity(body, rot @ v[:3], rot @ v[3:6], physicsClientId=cid)
    for k, j in enumerate(idx):
        p.resetJointState(body, int(j), q[7 + k], 0.0 if v is None else v[6 + k],
                          physicsClientId=cid)


def _bullet_links(bullet):
    cid, body, names = bullet
    states = p.getLinkStates(body, list(range(len(names))), computeLinkVelocity=1,
                             computeForwardKinematics=1, physicsClientId=cid)
    return states


def test_pybullet_joint_order_and_base_frame(vh, bullet):
    cid, body, names = bullet
    movable = [n for i, n in enumerate(names)
               if p.getJointInfo(body, i, physicsClientId=cid)[2] == p.JOINT_REVOLUTE]
    assert tuple(movable) == vh.joint_names
    dyn = p.getDynamicsInfo(body, -1, physicsClientId=cid)
    assert tuple(dyn[3]) == (0.0, 0.0, 0.0) and tuple(dyn[4]) == (0.0, 0.0, 0.0, 1.0)
    damping = dict(zip(vh.joint_names, vh.damping_Nms_rad, strict=True))
    for i in range(len(names)):
        d = p.getJointInfo(body, i, physicsClientId=cid)
        # the URDF's passive damping (fixed joints: none), no friction
        assert d[6] == pytest.approx(damping.get(d[1].decode(), 0.0)) and d[7] == 0.0


def test_total_and_link_masses(vh, pin_model, bullet):
    cid, body, names = bullet
    model, _ = pin_model
    link_names = ["pelvis"] + [p.getJointInfo(body, i, physicsClientId=cid)[12].decode()
                               for i in range(len(names))]
    masses = [p.getDynamicsInfo(body, i, physicsClientId=cid)[0]
              for i in range(-1, len(names))]
    pb = dict(zip(link_names, masses, strict=True))
    assert pb.keys() == vh.link_masses_kg.keys()
    for name, m in vh.link_masses_kg.items():
        assert pb[name] == pytest.approx(m, abs=1e-12), name
    assert abs(sum(masses) - 79.0) <= 1e-9
    assert abs(pin.computeTotalMass(model) - 79.0) <= 1e-9
    # Pinocchio bodies = URDF links merged over fixed joints (foot + sole).
    soles = set(vh.sole_frames.values())
    for jid in range(1, model.njoints):
        bodies = [f.name for f in model.frames
                  if f.parentJoint == jid and f.type == pin.FrameType.BODY]
        assert len([b for b in bodies if b not in soles]) == 1, bodies
        expected = sum(pb[b] for b in bodies)
        assert model.inertias[jid].mass == pytest.approx(expected, abs=1e-12), bodies


@pytest.mark.parametrize("seed", [None, 0, 1, 2])
def test_com_agrees(vh, pin_model, bullet, seed):
    cid, body, names = bullet
    model, data = pin_model
    q = standing_configuration(model, vh) if seed is None else _random_q(
        vh, np.random.default_rng(seed))
    _set_bullet(bullet, vh, q)
    base_pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=cid)
    m0 = p.getDynamicsInfo(body, -1, physicsClientId=cid)[0]
    moment = m0 * np.asarray(base_pos)
    total = m0
    for i, s in enumerate(_bullet_links(bullet)):
        m = p.getDynamicsInfo(body, i, physicsClientId=cid)[0]
        moment += m * np.asarray(s[0])
        total += m
    com_pb = moment / total
    com_pin = pin.centerOfMass(model, data, q)
    assert np.abs(com_pb - com_pin).max() <= 1e-9
    if seed is None:
        np.testing.assert_allclose(com_pin, vh.com_position_world_m, atol=1e-12)


def test_standing_soles_on_the_ground(vh, pin_model, bullet):
    cid, body, names = bullet
    model, data = pin_model
    q = standing_configuration(model, vh)
    pin.framesForwardKinematics(model, data, q)
    _set_bullet(bullet, vh, q)
    states = _bullet_links(bullet)
    for limb, frame in vh.sole_frames.items():
        oMf = data.oMf[model.getFrameId(frame)]
        np.testing.assert_allclose(oMf.translation, vh.sole_positions_world_m[limb],
                                   atol=1e-12)
        np.testing.assert_allclose(oMf.rotation, np.eye(3), atol=1e-12)
        link_pos = states[names.index(f"{frame}_joint")][4]
        np.testing.assert_allclose(link_pos, vh.sole_positions_world_m[limb], atol=1e-12)
    aabb_min_z = min(p.getAABB(body, i, physicsClientId=cid)[0][2]
                     for i in range(-1, len(names)))
    assert aabb_min_z == pytest.approx(0.0, abs=0.01)   # AABB margin of PyBullet


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_mass_matrix_agrees(vh, pin_model, bullet, seed):
    cid, body, names = bullet
    model, data = pin_model
    q = _random_q(vh, np.random.default_rng(seed))
    _set_bullet(bullet, vh, q)
    idx = joint_index_map(names, vh)
    movable = [i for i in range(len(names))
               if p.getJointInfo(body, i, physicsClientId=cid)[2] == p.JOINT_REVOLUTE]
    pb_q = np.empty(len(movable))
    pb_q[np.searchsorted(movable, idx)] = q[7:]
    m_pb = np.asarray(p.calculateMassMatrix(body, list(pb_q), physicsClientId=cid))
    assert m_pb.shape == (45, 45)
    # PyBullet's dof order = movable joints in index order; map it to VH order.
    dof = np.r_[0:6, 6 + np.searchsorted(movable, idx)]
    m_pb = m_pb[np.ix_(dof, dof)]
    m_pin = pin.crba(model, data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    assert np.abs(m_pb[6:, 6:] - m_pin[6:, 6:]).max() <= 1e-8
    m_pin_in_pb = m_pin[np.ix_(PB_TO_PIN, PB_TO_PIN)]
    assert np.abs(m_pb - m_pin_in_pb).max() <= 1e-8


@pytest.mark.parametrize("seed", [0, 1])
def test_kinetic_energy_fixes_the_velocity_convention(vh, pin_model, bullet, seed):
    """0.5 v' M v with Pinocchio's local base twist = PyBullet's sum over links."""
    cid, body, names = bullet
    model, data = pin_model
    rng = np.random.default_rng(100 + seed)
    q = _random_q(vh, rng)
    v = rng.normal(size=45)
    _set_bullet(bullet, vh, q, v)

    def link_energy(m, inertia_diag, rot, lin, ang):
        w_local = np.asarray(rot).reshape(3, 3).T @ np.asarray(ang)
        return 0.5 * m * np.dot(lin, lin) + 0.5 * w_local @ (np.asarray(inertia_diag)
                                                             * w_local)

    dyn = p.getDynamicsInfo(body, -1, physicsClientId=cid)
    pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=cid)
    lin, ang = p.getBaseVelocity(body, physicsClientId=cid)
    energy = link_energy(dyn[0], dyn[2], p.getMatrixFromQuaternion(orn), lin, ang)
    for i, s in enumerate(_bullet_links(bullet)):
        dyn = p.getDynamicsInfo(body, i, physicsClientId=cid)
        energy += link_energy(dyn[0], dyn[2], p.getMatrixFromQuaternion(s[1]), s[6], s[7])
    assert energy == pytest.approx(pin.computeKineticEnergy(model, data, q, v), rel=1e-10)
