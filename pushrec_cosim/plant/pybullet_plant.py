"""The virtual human in PyBullet, behind the :class:`~pushrec_cosim.plant.base.Plant` interface.

Choices that matter for fidelity (each one is a PyBullet default we override):

* inertias come from the URDF (``URDF_USE_INERTIA_FROM_FILE``); otherwise PyBullet
  recomputes them from the collision shapes;
* every joint's velocity motor is disabled (it would act as a strong brake), so the 39
  joints are purely torque driven; link linear/angular damping and joint damping are 0;
* torques and the push are re-applied before every internal step (PyBullet clears
  external forces and torque commands after each ``stepSimulation``);
* friction: PyBullet multiplies the two bodies' coefficients, so robot links get 1.0 and
  each environment body the surface's mu;
* PyBullet reports the base pose and velocity at the base link's centre of mass; the
  conversion to the pelvis link frame (Pinocchio's free-flyer) is done here.

Determinism: one private DIRECT client per plant, a fixed step, no sub-stepping and
``deterministicOverlappingPairs``: the same inputs give the same outputs bit for bit.
"""

from __future__ import annotations

import numpy as np

from pushrec_cosim.errors import PlantDiverged, StudySpecError
from pushrec_cosim.model.environment import BoxSpec, Environment, PlaneSpec
from pushrec_cosim.plant.base import PlantObservation, PushSpec
from pushrec_cosim.plant.quiet import import_pybullet_quietly

pb = import_pybullet_quietly()

#: A fall: the pelvis below this height (world z, m) ...
FALL_PELVIS_HEIGHT_M = 0.6
#: ... or a link other than the feet touching the environment.

#: PyBullet silently clamps joint rates to 100 rad/s; lift the clamp far above human rates
#: so that it never shapes the motion (a divergence is reported instead, see observe()).
MAX_JOINT_VELOCITY_RAD_S = 1e4


class PyBulletPlant:
    """Torque-controlled VH on a PyBullet environment. See the module docstring."""

    def __init__(self, environment: Environment, vh=None, time_step_s: float = 1e-3,
                 gravity_world: tuple[float, float, float] = (0.0, 0.0, -9.81),
                 solver_iterations: int = 100) -> None:
        from pushrec_cosim.model.vh import build_vh, urdf_path

        if not time_step_s > 0:
            raise StudySpecError(f"must be > 0 s, got {time_step_s!r}", key="plant.time_step_s")
        self.vh = vh or build_vh()
        self.environment = environment
        self.time_step_s = float(time_step_s)
        self.gravity_world = tuple(float(g) for g in gravity_world)
        self._cid = pb.connect(pb.DIRECT)
        c = self._cid
        pb.setPhysicsEngineParameter(fixedTimeStep=self.time_step_s, numSubSteps=0,
                                     numSolverIterations=solver_iterations,
                                     deterministicOverlappingPairs=1, physicsClientId=c)
        pb.setGravity(*self.gravity_world, physicsClientId=c)
        self._env_bodies = [self._add_surface(s) for s in environment.surfaces]
        self.body = pb.loadURDF(str(urdf_path(self.vh)), flags=pb.URDF_USE_INERTIA_FROM_FILE,
                                physicsClientId=c)
        self._index_links_and_joints()
        self._push = PushSpec()
        self._step_count = 0
        self.reset()

    # ---------------------------------------------------------------- set-up
    def _add_surface(self, s: PlaneSpec | BoxSpec) -> int:
        c = self._cid
        if isinstance(s, PlaneSpec):
            shape = pb.createCollisionShape(pb.GEOM_PLANE, planeNormal=list(s.normal),
                                            physicsClientId=c)
            body = pb.createMultiBody(0, shape, basePosition=list(s.point), physicsClientId=c)
        else:
            half = [x / 2 for x in s.size]
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
            orn = pb.getQuaternionFromEuler(list(np.radians(s.rpy_deg)))
            body = pb.createMultiBody(0, shape, basePosition=list(s.center),
                                      baseOrientation=orn, physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=s.mu, restitution=0.0, physicsClientId=c)
        return body

    def _index_links_and_joints(self) -> None:
        c, b = self._cid, self.body
        self.link_names: dict[int, str] = {-1: pb.getBodyInfo(b, physicsClientId=c)[0].decode()}
        joint_index: dict[str, int] = {}
        for j in range(pb.getNumJoints(b, physicsClientId=c)):
            info = pb.getJointInfo(b, j, physicsClientId=c)
            self.link_names[j] = info[12].decode()
            if info[2] == pb.JOINT_REVOLUTE:
                joint_index[info[1].decode()] = j
        missing = [n for n in self.vh.joint_names if n not in joint_index]
        if missing or len(joint_index) != len(self.vh.joint_names):
            raise StudySpecError(f"URDF and VH joints differ: missing {missing}", key="vh")
        self.link_index = {n: i for i, n in self.link_names.items()}
        # Pinocchio order -> PyBullet joint indices.
        self.joint_ids = [joint_index[n] for n in self.vh.joint_names]
        for link in self.link_names:
            pb.changeDynamics(b, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                              lateralFriction=1.0, restitution=0.0,
                              maxJointVelocity=MAX_JOINT_VELOCITY_RAD_S, physicsClientId=c)
        pb.setJointMotorControlArray(b, self.joint_ids, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * len(self.joint_ids), physicsClientId=c)
        self.link_mass = np.array([pb.getDynamicsInfo(b, i, physicsClientId=c)[0]
                                   for i in sorted(self.link_names)])
        self.mass_kg = float(self.link_mass.sum())
        dyn = pb.getDynamicsInfo(b, -1, physicsClientId=c)
        # Pelvis link frame -> its inertial (COM) frame, in which pybullet reports the base.
        self._base_com_local = np.asarray(dyn[3], dtype=float)
        self._base_inertial_quat = np.asarray(dyn[4], dtype=float)
        self.sole_links: dict[str, int] = {}
        for limb, frame in self.vh.sole_frames.items():
            self.sole_links[limb] = self.link_index[frame]
        self.foot_links: dict[str, set[int]] = {}
        for limb, li in self.sole_links.items():
            parent = pb.getJointInfo(b, li, physicsClientId=c)[16]
            self.foot_links[limb] = {li, parent}

    # ------------------------------------------------------------- interface
    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> None:
        """Put the VH at (q, v) (Pinocchio order); default: standing still, soles on z = 0."""
        q = self.standing_q() if q is None else np.asarray(q, dtype=float)
        v = np.zeros(6 + len(self.joint_ids)) if v is None else np.asarray(v, dtype=float)
        _check_finite("q", q)
        _check_finite("v", v)
        c, b = self._cid, self.body
        rot = quat_to_matrix(q[3:7])
        r_com = rot @ self._base_com_local
        pos_com = q[:3] + r_com
        orn_com = _quat_mul(q[3:7], self._base_inertial_quat)
        omega_world = rot @ v[3:6]
        v_origin_world = rot @ v[0:3]
        pb.resetBasePositionAndOrientation(b, pos_com.tolist(), orn_com.tolist(),
                                           physicsClientId=c)
        pb.resetBaseVelocity(b, list(v_origin_world + np.cross(omega_world, r_com)),
                             list(omega_world), physicsClientId=c)
        for k, j in enumerate(self.joint_ids):
            pb.resetJointState(b, j, q[7 + k], v[6 + k], physicsClientId=c)
        self._time_s = 0.0
        self._step_count = 0

    def standing_q(self) -> np.ndarray:
        """The upright standing configuration (Pinocchio order): soles on z = 0."""
        return np.concatenate([self.vh.standing_base_position_m,
                               self.vh.standing_base_quaternion_xyzw,
                               np.zeros(len(self.joint_ids))])

    def set_push(self, push: PushSpec) -> None:
        if push.link not in self.link_index:
            raise StudySpecError(f"unknown link {push.link!r}", key="scenario.push.link",
                                 fix=f"use one of: {', '.join(sorted(self.link_index))}")
        self._push = push

    def step(self, tau: np.ndarray, n_steps: int = 1) -> None:
        """Hold joint torques ``tau`` (N m, Pinocchio joint order) for ``n_steps`` steps."""
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (len(self.joint_ids),):
            raise StudySpecError(f"tau has shape {tau.shape}, expected ({len(self.joint_ids)},)",
                                 key="tau")
        _check_finite("tau", tau)
        c, b = self._cid, self.body
        forces = tau.tolist()
        push_link = self.link_index[self._push.link]
        for _ in range(n_steps):
            pb.setJointMotorControlArray(b, self.joint_ids, pb.TORQUE_CONTROL, forces=forces,
                                         physicsClientId=c)
            if self._push.active(self._time_s):
                pos = (pb.getBasePositionAndOrientation(b, physicsClientId=c)[0] if push_link < 0
                       else pb.getLinkState(b, push_link, physicsClientId=c)[0])
                pb.applyExternalForce(b, push_link, list(self._push.force_world_N), pos,
                                      pb.WORLD_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
            self._step_count += 1
            self._time_s = self._step_count * self.time_step_s

    def observe(self) -> PlantObservation:
        c, b = self._cid, self.body
        pos_com, orn_com = (np.asarray(x) for x in
                            pb.getBasePositionAndOrientation(b, physicsClientId=c))
        # pybullet's multiplyTransforms rounds to float32: compose in float64 here.
        orn = _quat_mul(orn_com, _quat_conj(self._base_inertial_quat))
        rot = quat_to_matrix(orn)
        pos = pos_com - rot @ self._base_com_local
        vlin_com, omega = (np.asarray(x) for x in pb.getBaseVelocity(b, physicsClientId=c))
        v_origin = vlin_com + np.cross(omega, pos - pos_com)
        js = pb.getJointStates(b, self.joint_ids, physicsClientId=c)
        q = np.concatenate([pos, orn, [s[0] for s in js]])
        v = np.concatenate([rot.T @ v_origin, rot.T @ omega, [s[1] for s in js]])
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))) or np.abs(v).max() > 1e3:
            raise PlantDiverged(f"plant state diverged at t={self._time_s:.3f} s "
                                f"(max |v| = {np.abs(v).max():.3g}); reduce the time step")
        com, com_vel = self._com(pos_com, vlin_com)
        wrenches, cops, in_contact, touching = self._contacts()
        fallen, reason = False, None
        if pos[2] < FALL_PELVIS_HEIGHT_M:
            fallen, reason = True, f"pelvis below {FALL_PELVIS_HEIGHT_M} m"
        feet = set().union(*self.foot_links.values())
        others = sorted({self.link_names[i] for i in touching if i not in feet})
        if others:
            fallen, reason = True, f"{others[0]} touches the environment"
        return PlantObservation(
            time_s=self._time_s, q=q, v=v, com_world=com, com_velocity_world=com_vel,
            sole_in_contact=in_contact, sole_wrench_world=wrenches, sole_cop_world=cops,
            touching_links=tuple(sorted(self.link_names[i] for i in touching)),
            fallen=fallen, fall_reason=reason)

    def close(self) -> None:
        if self._cid is not None and pb.isConnected(self._cid):
            pb.disconnect(self._cid)
        self._cid = None

    def __enter__(self) -> PyBulletPlant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- readings
    def _com(self, base_com: tuple, base_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, b = self._cid, self.body
        links = list(range(pb.getNumJoints(b, physicsClientId=c)))
        states = pb.getLinkStates(b, links, computeLinkVelocity=1, physicsClientId=c)
        pos = np.vstack([base_com] + [s[0] for s in states])
        vel = np.vstack([base_vel] + [s[6] for s in states])
        w = self.link_mass / self.mass_kg
        return w @ pos, w @ vel

    def _contacts(self):
        c, b = self._cid, self.body
        wrenches = {limb: np.zeros(6) for limb in self.sole_links}
        cop_num = {limb: np.zeros(3) for limb in self.sole_links}
        fn_sum = dict.fromkeys(self.sole_links, 0.0)
        touching: set[int] = set()
        limb_of = {li: limb for limb, ls in self.foot_links.items() for li in ls}
        origins = {limb: np.asarray(pb.getLinkState(b, li, physicsClientId=c)[4])
                   for limb, li in self.sole_links.items()}
        for env in self._env_bodies:
            for cp in pb.getContactPoints(b, env, physicsClientId=c):
                link, point = cp[3], np.asarray(cp[6])
                touching.add(link)
                limb = limb_of.get(link)
                if limb is None:
                    continue
                # Force of the environment (B) on the robot (A): B's normal points to A.
                f = (cp[9] * np.asarray(cp[7]) + cp[10] * np.asarray(cp[11])
                     + cp[12] * np.asarray(cp[13]))
                wrenches[limb][:3] += f
                wrenches[limb][3:] += np.cross(point - origins[limb], f)
                cop_num[limb] += cp[9] * point
                fn_sum[limb] += cp[9]
        cops = {limb: (cop_num[limb] / fn_sum[limb] if fn_sum[limb] > 1e-9 else None)
                for limb in self.sole_links}
        in_contact = {limb: fn_sum[limb] > 1e-6 for limb in self.sole_links}
        return wrenches, cops, in_contact, touching


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """3x3 rotation of a unit quaternion (x, y, z, w), in float64."""
    x, y, z, w = quat_xyzw
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _quat_mul(a, b) -> np.ndarray:
    """Hamilton product a * b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def _quat_conj(a) -> np.ndarray:
    return np.array([-a[0], -a[1], -a[2], a[3]])


def _check_finite(name: str, x: np.ndarray) -> None:
    if not np.all(np.isfinite(x)):
        raise StudySpecError(f"{name} holds NaN or inf at indices "
                             f"{np.flatnonzero(~np.isfinite(x)).tolist()[:5]}", key=name)
