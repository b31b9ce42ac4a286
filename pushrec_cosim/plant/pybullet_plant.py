"""The virtual human in PyBullet, behind the :class:`~pushrec_cosim.plant.base.Plant` interface.

Choices that matter for fidelity (each one overrides a PyBullet default; what each costs
and checks: docs/model.md and docs/performance.md):

* inertias from the URDF (``URDF_USE_INERTIA_FROM_FILE``), not from the collision shapes;
* every joint's velocity motor disabled (it would brake), so the 39 joints are purely
  torque driven; no link damping, each joint's passive damping from the URDF;
* torques and the push re-applied before every internal step (PyBullet clears them after
  each ``stepSimulation``);
* the muscles' force-velocity relation (``plant.muscle_max_speed``, ``model/muscle.py``): at
  every step a joint's torque in the direction it turns is clipped to what Hill's relation
  gives;
* friction: PyBullet multiplies the two bodies' coefficients, so robot links get 1.0 and
  each environment body the surface's mu;
* the base pose and velocity converted from the base link's centre of mass to the pelvis
  link frame (Pinocchio's free-flyer);
* 20 contact solver iterations per step (``plant.solver_iterations``; PyBullet's 50);
* self-collision (``plant.self_collision``) between every two shaped links but adjacent
  bodies (a shaped link and its nearest shaped ancestor); a self-contact deeper than
  :data:`SELF_PENETRATION_TOLERANCE_M` is a fall;
* soft tissue (``plant.tissue_stiffness``, off by default): every shaped link but the
  soles, hands and forearms gets a compliant contact, so that a limb hitting the body is
  a cushioned impact; the limbs that touch the environment as contacts stay rigid. What
  it changes: docs/robustness.md;
* hands: a hand's box and forearm touching the environment are reported like a sole
  (``right_hand``, the wrench about the palm frame's origin); on a wall or a rail they
  brace, on any other surface they are a fall.

Determinism: one private DIRECT client per plant, a fixed step, no sub-stepping and
``deterministicOverlappingPairs``: the same inputs give the same outputs bit for bit.
"""

from __future__ import annotations

import math
from itertools import chain

import numpy as np

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.constants import FALL_PELVIS_HEIGHT_M, GRAVITY_WORLD_MPS2
from pushrec_cosim.errors import ModelError, PlantDiverged, StudySpecError
from pushrec_cosim.geometry.rotation import cross3, quat_conj, quat_mul, quat_to_matrix
from pushrec_cosim.model.environment import BoxSpec, Environment, PlaneSpec, RailSpec, WallSpec
from pushrec_cosim.model.hand import HANDS, hand_link, palm_frame_in_hand_link
from pushrec_cosim.model.muscle import clip_one, onset_speed
from pushrec_cosim.plant.base import PlantObservation, PushSpec
from pushrec_cosim.plant.quiet import import_pybullet_quietly

pb = import_pybullet_quietly()

# A fall: the pelvis below FALL_PELVIS_HEIGHT_M (config.constants), or a link other than
# the feet touching the environment (a hand may touch a wall or a rail).

#: PyBullet silently clamps joint rates to 100 rad/s; lift the clamp far above human rates
#: so that it never shapes the motion (a divergence is reported instead, see observe()).
MAX_JOINT_VELOCITY_RAD_S = 1e4
#: Every VH link's friction coefficient: PyBullet multiplies the two bodies' coefficients,
#: so a sole (a hand, a self-contact) on a surface has the surface's mu.
LINK_FRICTION = 1.0
#: Speeds beyond any human body's are a diverged plant, not a motion (joint rates and the
#: pelvis's angular rate, rad/s; the pelvis's linear speed, m/s): the fastest human joint
#: rates (a pitcher's shoulder) stay below 100 rad/s, a sprinter below 12 m/s.
DIVERGED_JOINT_SPEED_RAD_S = 100.0
DIVERGED_LINEAR_SPEED_M_S = 20.0
#: Two of the VH's links interpenetrating deeper than this (m) is a fall. PyBullet's
#: contact solver lets a loaded contact sink: the soles into the floor by up to 0.4 mm in
#: Table IV and 3.4 mm at Table III's touch-down on the slope (docs/model.md); 5 mm is
#: beyond what the solver leaves and a tenth of the shank's radius: a deeper self-contact
#: is one the solver could not resolve, a pose the body cannot take.
SELF_PENETRATION_TOLERANCE_M = 0.005
#: The same for a self-contact of a soft-tissue link (see ``tissue_stiffness_N_m``), m: its
#: depth is the tissue's compression (about 1 mm per 50 N); two layers of the 1-3 cm of soft
#: tissue over the trunk, thighs and arms, compressed by more than 2 cm (1000 N), is a pose
#: the body cannot take.
TISSUE_PENETRATION_TOLERANCE_M = 0.02


class PyBulletPlant:
    """Torque-controlled VH on a PyBullet environment. See the module docstring.

    ``visual_shapes`` False: the VH is loaded without its visual shapes (a plant that is
    not drawn, as a run's; the dynamics and collisions are the same).
    """

    def __init__(self, environment: Environment, vh=None, time_step_s: float = 1e-3,
                 gravity_world: tuple[float, float, float] = GRAVITY_WORLD_MPS2,
                 solver_iterations: int = 20, initial_posture: str = "standing",
                 initial_com_ahead_m: float | None = None,
                 self_collision: bool = D.PLANT_SELF_COLLISION,
                 visual_shapes: bool = True,
                 tissue_stiffness_N_m: float = D.PLANT_TISSUE_STIFFNESS_N_M,
                 tissue_damping_N_s_m: float = D.PLANT_TISSUE_DAMPING_N_S_M,
                 muscle_max_speed_rad_s: float = D.PLANT_MUSCLE_MAX_SPEED_RAD_S,
                 muscle_curvature: float = D.PLANT_MUSCLE_CURVATURE) -> None:
        from pushrec_cosim.model.posture import initial_configuration
        from pushrec_cosim.model.vh import build_vh, urdf_path

        if not time_step_s > 0:
            raise StudySpecError(f"must be > 0 s, got {time_step_s!r}", key="plant.time_step_s")
        self.vh = vh or build_vh()
        self._q_initial = initial_configuration(self.vh, initial_posture, initial_com_ahead_m)
        self.environment = environment
        self.time_step_s = float(time_step_s)
        self.gravity_world = tuple(float(g) for g in gravity_world)
        self._cid = pb.connect(pb.DIRECT)
        c = self._cid
        pb.setPhysicsEngineParameter(fixedTimeStep=self.time_step_s, numSubSteps=0,
                                     numSolverIterations=solver_iterations,
                                     deterministicOverlappingPairs=1, physicsClientId=c)
        pb.setGravity(*self.gravity_world, physicsClientId=c)
        self._env_bodies = [self._add_surface(s) for s in environment.solids]  # walls, rails: boxes
        #: the bodies a hand may brace on without falling (walls and rails)
        self._brace_bodies = {b for b, s in zip(self._env_bodies, environment.surfaces,
                                                strict=True)
                              if isinstance(s, WallSpec | RailSpec)}
        self.self_collision = bool(self_collision)
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        if not visual_shapes:   # nothing to draw: 4.5 instead of 11 ms to load the VH
            flags |= pb.URDF_IGNORE_VISUAL_SHAPES
        if self.self_collision:
            flags |= pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        self.body = pb.loadURDF(str(urdf_path(self.vh)), flags=flags, physicsClientId=c)
        self._index_links_and_joints()
        self._index_self_collision_pairs()
        self._set_tissue_contact(tissue_stiffness_N_m, tissue_damping_N_s_m)
        if muscle_max_speed_rad_s < 0.0 or not muscle_curvature > 0.0:
            raise StudySpecError(f"must be >= 0 rad/s and > 0, got {muscle_max_speed_rad_s!r}, "
                                 f"{muscle_curvature!r}", key="plant.muscle_max_speed")
        #: Hill's force-velocity relation of the joints' muscles (model/muscle.py; 0: off)
        self.muscle_max_speed_rad_s = float(muscle_max_speed_rad_s)
        self.muscle_curvature = float(muscle_curvature)
        self._effort = [float(e) for e in self.vh.effort_Nm]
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
        damping = dict(zip(self.joint_ids, self.vh.damping_Nms_rad, strict=True))
        for link in self.link_names:
            # The link's settings alone in one call: with a body-wide setting in the same
            # call (linearDamping, angularDamping, maxJointVelocity) PyBullet applies the
            # link's friction, restitution and joint damping to the base instead, and the
            # links kept the default friction 0.5 (0.4 on a 0.8 surface; Session 10).
            pb.changeDynamics(b, link, jointDamping=float(damping.get(link, 0.0)),
                              lateralFriction=LINK_FRICTION, restitution=0.0,
                              physicsClientId=c)
        pb.changeDynamics(b, -1, linearDamping=0.0, angularDamping=0.0,
                          maxJointVelocity=MAX_JOINT_VELOCITY_RAD_S, physicsClientId=c)
        wrong = [self.link_names[i] for i in self.link_names
                 if pb.getDynamicsInfo(b, i, physicsClientId=c)[1] != LINK_FRICTION]
        if wrong:
            raise ModelError(f"PyBullet did not take the links' friction {LINK_FRICTION} "
                             f"for {wrong[:3]} ({len(wrong)} links)")
        pb.setJointMotorControlArray(b, self.joint_ids, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * len(self.joint_ids), physicsClientId=c)
        self.link_mass = np.array([pb.getDynamicsInfo(b, i, physicsClientId=c)[0]
                                   for i in sorted(self.link_names)])
        self.mass_kg = float(self.link_mass.sum())
        dyn = pb.getDynamicsInfo(b, -1, physicsClientId=c)
        # Pelvis link frame -> its inertial (COM) frame, in which pybullet reports the base.
        self._base_com_local = np.asarray(dyn[3], dtype=float)
        self._base_inertial_quat = np.asarray(dyn[4], dtype=float)
        self._base_inertial_quat_conj = tuple(quat_conj(self._base_inertial_quat).tolist())
        self._link_ids = list(range(pb.getNumJoints(b, physicsClientId=c)))
        self._mass_weights = self.link_mass / self.mass_kg
        self.sole_links: dict[str, int] = {}
        for limb, frame in self.vh.sole_frames.items():
            self.sole_links[limb] = self.link_index[frame]
        self.foot_links: dict[str, set[int]] = {}
        for limb, li in self.sole_links.items():
            parent = pb.getJointInfo(b, li, physicsClientId=c)[16]
            self.foot_links[limb] = {li, parent}
        if min(self.sole_links.values()) < 0:
            raise StudySpecError("a sole frame is the base link", key="vh.sole_frames")
        self._feet = set().union(*self.foot_links.values())
        self._limb_of = {li: limb for limb, ls in self.foot_links.items() for li in ls}
        #: limb -> (link index, its contact frame's origin in that link's frame): the sole
        #: frames are links, a palm frame is an offset on the hand link
        self._contact_origin: dict[str, tuple[int, np.ndarray | None]] = {
            limb: (li, None) for limb, li in self.sole_links.items()}
        #: hand -> its hand and forearm links (as a foot's are its sole and foot links)
        self.hand_links: dict[str, set[int]] = {}
        for hand in HANDS:
            li = self.link_index[hand_link(hand)]
            forearm = self.link_index[hand_link(hand).replace("hand", "forearm")]
            self.hand_links[hand] = {li, forearm}
            self._limb_of.update({li: hand, forearm: hand})
            self._contact_origin[hand] = (li, palm_frame_in_hand_link(hand)[1])
        self._hand_link_ids = set().union(*self.hand_links.values())
        self._nq, self._nv = 7 + len(self.joint_ids), 6 + len(self.joint_ids)

    def _index_self_collision_pairs(self) -> None:
        """Shaped links, adjacent bodies (excluded from self-collision), the other pairs."""
        c, b = self._cid, self.body
        shaped = [i for i in sorted(self.link_names)
                  if pb.getCollisionShapeData(b, i, physicsClientId=c)]
        parent = {j: pb.getJointInfo(b, j, physicsClientId=c)[16] for j in self._link_ids}
        adjacent: set[frozenset[int]] = set()
        for link in shaped:
            up = parent.get(link)
            while up is not None and up not in shaped:   # through the auxiliary links
                up = parent.get(up)
            if up is not None:
                adjacent.add(frozenset((link, up)))
        #: pairs of link indices (shaped, not adjacent): the self-collision pairs
        self.self_collision_pairs = [(a, z) for k, a in enumerate(shaped) for z in shaped[k + 1:]
                                     if frozenset((a, z)) not in adjacent]
        self.adjacent_pairs = sorted(tuple(sorted(p)) for p in adjacent)
        if self.self_collision:
            for a, z in self.adjacent_pairs:
                pb.setCollisionFilterPair(b, b, a, z, 0, physicsClientId=c)

    def _set_tissue_contact(self, stiffness_N_m: float, damping_N_s_m: float) -> None:
        """Compliant contact of the shaped links but the soles, hands, forearms (0: rigid)."""
        if stiffness_N_m < 0.0 or damping_N_s_m < 0.0:
            raise StudySpecError(f"must be >= 0, got {stiffness_N_m!r} N/m, {damping_N_s_m!r} "
                                 "N s/m", key="plant.tissue")
        c, b = self._cid, self.body
        # the limbs' links that touch the environment as contacts (soles; hands and forearms
        # on a wall or a rail) keep PyBullet's rigid contact
        rigid = set(self.sole_links.values()).union(*self.hand_links.values())
        #: the links with a soft-tissue contact (link indices)
        self.tissue_links = sorted(
            i for i in self.link_names
            if stiffness_N_m > 0.0 and i not in rigid
            and pb.getCollisionShapeData(b, i, physicsClientId=c))
        self._tissue_names = {self.link_names[i] for i in self.tissue_links}
        for i in self.tissue_links:
            pb.changeDynamics(b, i, contactStiffness=stiffness_N_m,
                              contactDamping=damping_N_s_m, physicsClientId=c)

    def _self_tolerance_m(self, link_a: str, link_b: str) -> float:
        """The interpenetration (m) beyond which a self-contact of two links is a fall."""
        soft = self._tissue_names
        return (TISSUE_PENETRATION_TOLERANCE_M if link_a in soft or link_b in soft
                else SELF_PENETRATION_TOLERANCE_M)

    def self_contacts(self) -> list[tuple[str, str, float]]:
        """Self-contacts PyBullet found at the last step, deepest first.

        Each is (link A, link B, depth m, > 0 when interpenetrating); empty when
        self-collision is off. About 7 us per call (16 shapes).
        """
        if not self.self_collision:
            return []
        c, b, names = self._cid, self.body, self.link_names
        deepest: dict[tuple[int, int], float] = {}
        for cp in pb.getContactPoints(bodyA=b, bodyB=b, physicsClientId=c):
            pair = (cp[3], cp[4]) if cp[3] < cp[4] else (cp[4], cp[3])
            deepest[pair] = max(deepest.get(pair, -np.inf), -cp[8])
        return sorted(((names[a], names[z], d) for (a, z), d in deepest.items()),
                      key=lambda x: -x[2])

    def _deepest_self_contact(self) -> tuple[float, tuple[str, str] | None]:
        """The deepest self-contact of the last step: (depth m, its two links).

        The first entry of :meth:`self_contacts`; ``(0.0, None)`` when there is none.
        """
        c, b = self._cid, self.body
        deepest: dict[tuple[int, int], float] = {}
        for cp in pb.getContactPoints(bodyA=b, bodyB=b, physicsClientId=c):
            pair = (cp[3], cp[4]) if cp[3] < cp[4] else (cp[4], cp[3])
            d = -cp[8]
            if d > deepest.get(pair, -np.inf):
                deepest[pair] = d
        if not deepest:
            return 0.0, None
        (a, z), d = max(deepest.items(), key=lambda x: x[1])   # the first of the deepest
        return d, (self.link_names[a], self.link_names[z])

    def min_self_distance(self, max_distance_m: float = 1.0
                          ) -> tuple[float, str | None, str | None]:
        """Smallest distance between two non-adjacent collision shapes, and their links.

        Signed, m (< 0: interpenetration), in the current state; ``(inf, None, None)``
        when no pair is closer than ``max_distance_m``. Works whether or not
        self-collision is on (``getClosestPoints`` over :attr:`self_collision_pairs`,
        105 pairs: about 1.7 ms per call).
        """
        c, b = self._cid, self.body
        best: tuple[float, str | None, str | None] = (np.inf, None, None)
        for a, z in self.self_collision_pairs:
            for cp in pb.getClosestPoints(b, b, max_distance_m, linkIndexA=a, linkIndexB=z,
                                          physicsClientId=c):
                if cp[8] < best[0]:
                    best = (float(cp[8]), self.link_names[a], self.link_names[z])
        return best

    # ------------------------------------------------------------- interface
    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> None:
        """Put the VH at (q, v) (Pinocchio order).

        Default: at rest in the initial posture
        (:func:`pushrec_cosim.model.posture.initial_configuration`), soles on z = 0.
        """
        q = self.standing_q() if q is None else np.asarray(q, dtype=float)
        v = np.zeros(6 + len(self.joint_ids)) if v is None else np.asarray(v, dtype=float)
        _check_finite("q", q)
        _check_finite("v", v)
        c, b = self._cid, self.body
        rot = quat_to_matrix(q[3:7])
        r_com = rot @ self._base_com_local
        pos_com = q[:3] + r_com
        orn_com = quat_mul(q[3:7], self._base_inertial_quat)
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
        """The initial configuration, Pinocchio order.

        The ``initial_posture`` given to the constructor; default: quiet stance, the COM
        above the middle of the soles.
        """
        return self._q_initial.copy()

    def set_push(self, push: PushSpec) -> None:
        """Apply ``push`` (link, world force, onset, duration) during the coming steps."""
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
        held = forces
        watch = self._muscle_watch(held)
        for _ in range(n_steps):
            if watch:   # what the muscles deliver at the joints' rates now
                forces = self._deliverable(held, watch)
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

    def _muscle_watch(self, tau: list[float]) -> list[tuple[int, float]]:
        """The joints (index, rate from which Hill's relation clips) a held ``tau`` may exceed."""
        w0, k = self.muscle_max_speed_rad_s, self.muscle_curvature
        if w0 <= 0.0:
            return []
        effort = self._effort
        # below 0.999999 of its onset rate a joint's torque is not clipped (a margin for the
        # rounding of the inversion; the clip itself is exact)
        return [(i, 0.999999 * onset_speed(abs(t) / effort[i], w0, k))
                for i, t in enumerate(tau) if t != 0.0]

    def _deliverable(self, tau: list[float], watch: list[tuple[int, float]]) -> list[float]:
        """``tau`` with the watched joints clipped to what the muscles deliver now."""
        states = pb.getJointStates(self.body, [self.joint_ids[i] for i, _ in watch],
                                   physicsClientId=self._cid)
        out = tau
        for (i, onset), st in zip(watch, states, strict=True):
            w = st[1]
            if abs(w) > onset and w * tau[i] > 0.0:
                if out is tau:
                    out = list(tau)
                out[i] = clip_one(tau[i], w, self._effort[i], self.muscle_max_speed_rad_s,
                                  self.muscle_curvature)
        return out

    def observe(self) -> PlantObservation:
        """The state now: q, v, COM, sole wrenches and contacts, and whether it fell."""
        c, b = self._cid, self.body
        pos_com_t, orn_com_t = pb.getBasePositionAndOrientation(b, physicsClientId=c)
        pos_com = np.array(pos_com_t)
        # pybullet's multiplyTransforms rounds to float32: compose in float64 here.
        orn = quat_mul(orn_com_t, self._base_inertial_quat_conj)
        rot = quat_to_matrix(orn.tolist())
        pos = pos_com - rot @ self._base_com_local
        vlin_t, omega_t = pb.getBaseVelocity(b, physicsClientId=c)
        v_origin = np.array(vlin_t) + cross3(omega_t, (pos - pos_com).tolist())
        js = pb.getJointStates(b, self.joint_ids, physicsClientId=c)
        # q, v filled in place (the same values as concatenating the parts)
        q, v = np.empty(self._nq), np.empty(self._nv)
        q[:3] = pos
        q[3:7] = orn
        q[7:] = [s[0] for s in js]
        rot_t = rot.T
        v[:3] = rot_t @ v_origin
        v[3:6] = rot_t @ np.array(omega_t)
        v[6:] = [s[1] for s in js]
        if not (math.isfinite(q.sum()) and math.isfinite(v.sum())) and not (
                np.isfinite(q).all() and np.isfinite(v).all()):   # a finite sum: all finite
            raise PlantDiverged(f"plant state diverged at t={self._time_s:.3f} s (not finite)")
        speed = np.abs(v)
        k = int(speed[3:].argmax())
        lin = float(speed[:3].max())
        if lin > DIVERGED_LINEAR_SPEED_M_S or speed[3 + k] > DIVERGED_JOINT_SPEED_RAD_S:
            what = ("the pelvis's linear speed" if lin > DIVERGED_LINEAR_SPEED_M_S
                    else "the pelvis's angular rate" if k < 3
                    else f"{self.vh.joint_names[k - 3]}'s rate")
            raise PlantDiverged(
                f"plant state diverged at t={self._time_s:.3f} s: {what} beyond a human "
                f"body's (joint rates > {DIVERGED_JOINT_SPEED_RAD_S:g} rad/s or pelvis > "
                f"{DIVERGED_LINEAR_SPEED_M_S:g} m/s; max joint rate {speed[6:].max():.3g} "
                "rad/s)")
        # one call for every link's COM state and frame origin (computeForwardKinematics=0:
        # the poses of the last step, as getLinkState gives them)
        states = pb.getLinkStates(b, self._link_ids, computeLinkVelocity=1, physicsClientId=c)
        com, com_vel = self._com(pos_com_t, vlin_t, states)
        wrenches, cops, in_contact, touching, braced = self._contacts(states)
        fallen, reason = False, None
        if pos[2] < FALL_PELVIS_HEIGHT_M:
            fallen, reason = True, f"pelvis below {FALL_PELVIS_HEIGHT_M} m"
        others = touching - braced - self._feet
        if others:
            fallen, reason = True, \
                f"{min(self.link_names[i] for i in others)} touches the environment"
        extras: dict = {}
        if self.self_collision:
            depth, pair = self._deepest_self_contact()
            extras["self_penetration_m"] = max(depth, 0.0)
            if self._tissue_names:  # soft links have their own tolerance: every pair
                deep = [(a, z, d) for a, z, d in self.self_contacts()
                        if d > self._self_tolerance_m(a, z)]
            else:
                deep = ([(pair[0], pair[1], depth)] if pair is not None
                        and depth > SELF_PENETRATION_TOLERANCE_M else [])
            if deep and not fallen:
                fallen = True
                reason = f"self_collision: {deep[0][0]}/{deep[0][1]} {1e3 * deep[0][2]:.1f} mm"
        return PlantObservation(
            time_s=self._time_s, q=q, v=v, com_world=com, com_velocity_world=com_vel,
            sole_in_contact=in_contact, sole_wrench_world=wrenches, sole_cop_world=cops,
            touching_links=tuple(sorted(self.link_names[i] for i in touching)),
            fallen=fallen, fall_reason=reason, extras=extras)

    def close(self) -> None:
        """Disconnect from the physics server (idempotent)."""
        if self._cid is not None and pb.isConnected(self._cid):
            pb.disconnect(self._cid)
        self._cid = None

    def __enter__(self) -> PyBulletPlant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- readings
    def _com(self, base_com: tuple, base_vel: tuple, states) -> tuple[np.ndarray, np.ndarray]:
        """Whole-body COM position (m) and velocity (m/s), world: mass-weighted link COMs."""
        n = len(states) + 1
        pos = np.fromiter(chain(base_com, *(s[0] for s in states)), float, 3 * n).reshape(n, 3)
        vel = np.fromiter(chain(base_vel, *(s[6] for s in states)), float, 3 * n).reshape(n, 3)
        w = self._mass_weights
        return w @ pos, w @ vel

    def _origin(self, limb: str, states) -> tuple[float, float, float]:
        """World position of the limb's contact frame origin (sole frame or palm), m."""
        li, offset = self._contact_origin[limb]
        if offset is None:
            return states[li][4]
        o = np.asarray(states[li][4]) + quat_to_matrix(states[li][5]) @ offset
        return float(o[0]), float(o[1]), float(o[2])

    def _contacts(self, states):
        """Per limb (soles and hands): wrench, COP, contact flag; links touching, braced.

        Wrenches in world axes, torques about the sole (palm) origin. Sums run over the
        contact points in PyBullet's order, in float64 scalars (the same operations as
        3-vector numpy). ``braced``: the hand links touching only walls and rails.
        """
        c, b = self._cid, self.body
        # per limb touched: force (3), torque (3), sum of fn * point (3), sum of fn, and the
        # contact frame's origin (3)
        acc: dict[str, list[float]] = {}
        touching: set[int] = set()
        braces: set[int] = set()
        not_braces: set[int] = set()
        limb_of = self._limb_of
        for env in self._env_bodies:
            points = pb.getContactPoints(b, env, physicsClientId=c)
            if not points:
                continue
            links = {cp[3] for cp in points}
            touching |= links
            (braces if env in self._brace_bodies else not_braces).update(links)
            for cp in points:
                limb = limb_of.get(cp[3])
                if limb is None:
                    continue
                a = acc.get(limb)
                if a is None:
                    a = acc[limb] = [0.0] * 10 + list(self._origin(limb, states))
                px, py, pz = cp[6]
                fn, (nx, ny, nz) = cp[9], cp[7]
                f1, (d1x, d1y, d1z) = cp[10], cp[11]
                f2, (d2x, d2y, d2z) = cp[12], cp[13]
                # Force of the environment (B) on the robot (A): B's normal points to A.
                fx = fn * nx + f1 * d1x + f2 * d2x
                fy = fn * ny + f1 * d1y + f2 * d2y
                fz = fn * nz + f1 * d1z + f2 * d2z
                rx, ry, rz = px - a[10], py - a[11], pz - a[12]
                a[0] += fx
                a[1] += fy
                a[2] += fz
                a[3] += ry * fz - rz * fy
                a[4] += rz * fx - rx * fz
                a[5] += rx * fy - ry * fx
                a[6] += fn * px
                a[7] += fn * py
                a[8] += fn * pz
                a[9] += fn
        wrenches: dict[str, np.ndarray] = {}
        cops: dict[str, np.ndarray | None] = {}
        in_contact: dict[str, bool] = {}
        for limb in self._contact_origin:
            a = acc.get(limb)
            if a is None:     # no contact point: zero sums
                wrenches[limb], cops[limb], in_contact[limb] = np.zeros(6), None, False
                continue
            wrenches[limb] = np.array(a[:6])
            cops[limb] = np.array(a[6:9]) / a[9] if a[9] > 1e-9 else None
            in_contact[limb] = a[9] > 1e-6
        braced = (braces - not_braces) & self._hand_link_ids
        return wrenches, cops, in_contact, touching, braced


def _check_finite(name: str, x: np.ndarray) -> None:
    if not np.all(np.isfinite(x)):
        raise StudySpecError(f"{name} holds NaN or inf at indices "
                             f"{np.flatnonzero(~np.isfinite(x)).tolist()[:5]}", key=name)
