"""Arm-body clearance: a velocity damper on arm-trunk distances, soft rows of the QP.

The arms' links keep clear of the trunk, head and thighs. Why: the paper's QP knows no
self-contact. A push moves the trunk sideways into the hanging arms (9 mm away at rest) and
kilonewton contacts fling the 0.5 kg hands beyond 100 rad/s (docs/robustness.md). For every
pair (arm link a, body link b) closer than ``influence_m`` the distance ``d`` (hpp-fcl on the
URDF's collision shapes), the witness points and the normal ``n`` (from b to a) give
``d' = n.(v_a - v_b)`` and the row

    n.(J_a - J_b) vdot + n.(a0_a - a0_b) >= (-(d - d_s) / T - d') / dt

(``a0``: the points' accelerations at ``vdot = 0``): after the step the arm approaches no
faster than ``(d - d_s) / T``, and moves away when closer than ``d_s`` (Faverjon and
Tournassoud's velocity damper). Each row has a slack like the soft joint limits.

Cost (docs/performance.md): one bounding-sphere test over all pairs in numpy a step, the
exact distance only for the pairs it passes, the Jacobians and velocities only at a step
with a row. The spheres pass exactly the pairs of a pair-by-pair test: hpp-fcl starts each
pair's GJK at its last result (Pinocchio's cached guess), so which pairs are computed when
shows in the distances at the GJK tolerance, and the runs stay bitwise the same.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D
from pushrec_cosim.geometry.rotation import cross3

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: The arm links (per side) and the body links they keep clear of (the upper arm and the
#: thorax are adjacent bodies: they overlap at the shoulder and do not collide).
ARM_LINKS = ("upper_arm", "forearm", "hand")
BODY_LINKS = ("pelvis", "abdomen", "thorax", "head", "left_thigh", "right_thigh")
ADJACENT = {("upper_arm", "thorax")}
#: m: a bounding-sphere gap this close to the influence distance is tested pair by pair
_TIE_M = 1e-12


def _bounding_radius(shape) -> float:
    """Radius (m) of a sphere about the shape's origin that holds it."""
    name = type(shape).__name__
    if name == "Box":
        return float(np.linalg.norm(shape.halfSide))
    if name == "Cylinder":
        return float(np.hypot(shape.radius, shape.halfLength))
    if name == "Sphere":
        return float(shape.radius)
    return np.inf


@dataclass(frozen=True)
class ClearanceRows:
    """Rows ``J vdot + s >= a_min`` (m/s^2), ``s >= 0`` at ``weight / 2 s^2`` (J)."""

    J: np.ndarray        # (k, nv)
    a_min: np.ndarray    # (k,)
    weight: float | np.ndarray   # one for all rows, or (k,)
    pairs: tuple[tuple[str, str, float], ...] = ()   # (arm link, body link, d m) per row

    def joined(self, other: ClearanceRows | None) -> ClearanceRows:
        """These rows, then ``other``'s, each with its own weight."""
        if other is None:
            return self
        k, m = self.a_min.size, other.a_min.size
        weight = np.r_[np.broadcast_to(self.weight, (k,)), np.broadcast_to(other.weight, (m,))]
        return ClearanceRows(J=np.vstack([self.J, other.J]),
                             a_min=np.r_[self.a_min, other.a_min], weight=weight,
                             pairs=self.pairs + other.pairs)


@dataclass(frozen=True)
class ClearanceParams:
    """The damper's distances and time constant.

    ``influence_m``: pairs closer than this get a row (0: off); ``safety_m``: ``d_s``;
    ``time_s``: ``T``; ``weight``: the slack penalty, J per (m/s^2)^2; ``lookahead_s``:
    a pair farther away gets a row too when its distance at the current rate would be
    below ``influence_m`` this long from now, s (0: the distance alone).
    """

    influence_m: float = D.ARM_CLEARANCE_INFLUENCE_M
    lookahead_s: float = D.ARM_CLEARANCE_LOOKAHEAD_S
    safety_m: float = D.ARM_CLEARANCE_SAFETY_M
    time_s: float = D.ARM_CLEARANCE_TIME_S
    weight: float = D.ARM_CLEARANCE_WEIGHT


class ArmClearance:
    """The arm-body pairs of a model's collision geometry and their QP rows."""

    def __init__(self, model: pin.Model, geometry: pin.GeometryModel,
                 params: ClearanceParams = ClearanceParams()) -> None:
        self.model, self.params = model, params
        self.geometry = geometry.copy()
        link = {g.name: model.frames[g.parentFrame].name for g in geometry.geometryObjects}
        index = {name: i for i, name in enumerate(link)}
        by_link = {v: k for k, v in link.items()}
        arms = [f"{s}_{a}" for s in ("left", "right") for a in ARM_LINKS]
        for a in arms:
            for b in BODY_LINKS:
                if (a.split("_", 1)[1], b) in ADJACENT:
                    continue
                if a in by_link and b in by_link:
                    # object 1 the body, 2 the arm: hpp-fcl's normal points from 1 to 2
                    self.geometry.addCollisionPair(pin.CollisionPair(index[by_link[b]],
                                                                     index[by_link[a]]))
        self.data = model.createData()
        self.geometry_data = pin.GeometryData(self.geometry)
        for req in self.geometry_data.distanceRequests:
            if hasattr(req, "enable_signed_distance"):   # hpp-fcl 3 / coal
                req.enable_signed_distance = True
            else:
                req.enable_nearest_points = True
        self._zero = np.zeros(model.nv)
        self._radius = np.array([_bounding_radius(o.geometry)
                                 for o in self.geometry.geometryObjects])
        objects, pairs = self.geometry.geometryObjects, self.geometry.collisionPairs
        body = np.array([pair.first for pair in pairs], dtype=int)
        arm = np.array([pair.second for pair in pairs], dtype=int)
        self._body, self._arm = body, arm
        self._radius_body, self._radius_arm = self._radius[body], self._radius[arm]
        #: (pairs, objects): +1 at the pair's body, -1 at its arm (centre differences)
        self._pair_difference = np.zeros((len(body), len(objects)))
        self._pair_difference[np.arange(len(body)), body] = 1.0
        self._pair_difference[np.arange(len(body)), arm] = -1.0
        self._thresholds_of: tuple[float, np.ndarray, np.ndarray] | None = None
        #: per pair: (arm joint, body joint, arm link, body link)
        self._pair_links = [(objects[a].parentJoint, objects[b].parentJoint,
                             model.frames[objects[a].parentFrame].name,
                             model.frames[objects[b].parentFrame].name)
                            for a, b in zip(arm.tolist(), body.tolist(), strict=True)]
        # views of the objects' world positions (updateGeometryPlacements writes them)
        self._centres = [m.translation for m in self.geometry_data.oMg]
        self._object_joints = [o.parentJoint for o in objects]

    def rows(self, q: np.ndarray, v: np.ndarray, dt: float) -> ClearanceRows | None:
        """The rows of the pairs closer than ``influence_m`` at ``(q, v)``; None if none.

        With ``lookahead_s``, also of the farther pairs that approach fast enough to be
        closer than ``influence_m`` within it: a forearm swung at 8 m/s crosses the 5 cm
        in less than a control period (docs/robustness.md, Session 8).
        """
        p = self.params
        if p.influence_m <= 0.0:
            return None
        m, d, g, gd = self.model, self.data, self.geometry, self.geometry_data
        ahead = p.lookahead_s > 0.0
        if ahead:   # the velocities now: the approach rates decide which pairs get a row
            pin.forwardKinematics(m, d, q, v, self._zero)
        else:       # placements; velocities at the first row
            pin.forwardKinematics(m, d, q)
        pin.updateGeometryPlacements(m, d, g, gd)
        J_rows, a_min, pairs = [], [], []
        kinematics = False
        candidates = (self._moving_candidates(p.influence_m, p.lookahead_s) if ahead
                      else self._sphere_candidates(p.influence_m))
        for k in candidates:
            res = pin.computeDistance(g, gd, k)
            dist = float(res.min_distance)
            if dist >= p.influence_m and not (
                    ahead and dist + p.lookahead_s * self._rate(k, res) < p.influence_m):
                continue
            if not kinematics and ahead:
                pin.computeJointJacobians(m, d)
                kinematics = True
            if not kinematics:
                pin.forwardKinematics(m, d, q, v, self._zero)
                pin.computeJointJacobians(m, d)
                kinematics = True
            n = np.asarray(res.normal, float)
            joint_a, joint_b, link_a, link_b = self._pair_links[k]
            Ja, aa = self._point(joint_a, np.asarray(res.getNearestPoint2(), float))
            Jb, ab = self._point(joint_b, np.asarray(res.getNearestPoint1(), float))
            row = n @ (Ja - Jb)
            rate = float(row @ v)
            J_rows.append(row)
            a_min.append((-(dist - p.safety_m) / p.time_s - rate) / dt - float(n @ (aa - ab)))
            pairs.append((link_a, link_b, dist))
        if not J_rows:
            return None
        return ClearanceRows(J=np.array(J_rows), a_min=np.array(a_min), weight=p.weight,
                             pairs=tuple(pairs))

    def _rate(self, k: int, res) -> float:
        """``d'`` (m/s) of pair ``k`` at its witness points (the kinematics with ``v``)."""
        joint_a, joint_b, _, _ = self._pair_links[k]
        n = np.asarray(res.normal, float)
        va = self._point_velocity(joint_a, np.asarray(res.getNearestPoint2(), float))
        vb = self._point_velocity(joint_b, np.asarray(res.getNearestPoint1(), float))
        return float(n @ (va - vb))

    def _point_velocity(self, joint: int, point: np.ndarray) -> np.ndarray:
        """World velocity (m/s) of a world point moving with ``joint``."""
        vel = pin.getVelocity(self.model, self.data, joint, _LWA)
        return vel.linear + cross3(vel.angular, point - self.data.oMi[joint].translation)

    def _moving_candidates(self, influence_m: float, lookahead_s: float) -> list[int]:
        """The pairs whose bounding spheres may come closer than ``influence_m`` in time.

        In pair order: the spheres approaching at the fastest rate their points can have
        now, within ``lookahead_s``. A point of object ``i`` within ``r_i`` of its centre
        moves at most ``|omega_i| r_i`` faster than the centre, so a pair's distance falls
        no faster than ``|c'_b - c'_a| + |omega_a| r_a + |omega_b| r_b``.
        """
        m, d = self.model, self.data
        centre = np.array(self._centres)
        twists = [pin.getVelocity(m, d, j, _LWA) for j in self._object_joints]
        origin = np.array([d.oMi[j].translation for j in self._object_joints])
        omega = np.array([t.angular for t in twists])
        vel = np.array([t.linear for t in twists]) + np.cross(omega, centre - origin)
        spin = np.linalg.norm(omega, axis=1) * self._radius
        diff = self._pair_difference @ centre
        gap = np.linalg.norm(diff, axis=1) - self._radius_body - self._radius_arm
        speed = (np.linalg.norm(self._pair_difference @ vel, axis=1)
                 + spin[self._body] + spin[self._arm])
        return np.flatnonzero(gap - lookahead_s * speed < influence_m + _TIE_M).tolist()

    def _sphere_candidates(self, influence_m: float) -> list[int]:
        """The pairs whose bounding spheres are closer than ``influence_m``, in pair order.

        The pairs of the scalar test ``|c_b - c_a| - r_b - r_a < influence_m`` exactly:
        the vectorised squared distance differs from it by rounding only, and a pair
        within :data:`_TIE_M` of the threshold is decided by the scalar test itself.
        """
        centre = np.array(self._centres)
        diff = self._pair_difference @ centre
        dist2 = np.einsum("ij,ij->i", diff, diff)
        sure, maybe = self._thresholds(influence_m)
        return [k for k in np.flatnonzero(dist2 < maybe).tolist()
                if dist2[k] <= sure[k]
                or (np.linalg.norm(centre[self._body[k]] - centre[self._arm[k]])
                    - self._radius_body[k] - self._radius_arm[k] < influence_m)]

    def _thresholds(self, influence_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Squared centre distances (m^2) below which a pair surely, maybe passes."""
        cached = self._thresholds_of
        if cached is None or cached[0] != influence_m:
            reach = influence_m + self._radius_body + self._radius_arm
            cached = (influence_m, np.maximum(reach - _TIE_M, 0.0) ** 2, (reach + _TIE_M) ** 2)
            self._thresholds_of = cached
        return cached[1], cached[2]

    def _point(self, joint: int, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear Jacobian (3, nv) and acceleration at ``vdot = 0`` of a point on ``joint``.

        The point is in world coordinates; the acceleration is the classical one.
        """
        m, d = self.model, self.data
        J = pin.getJointJacobian(m, d, joint, _LWA)
        r = point - d.oMi[joint].translation
        rx = pin.skew(r)
        Jp = J[:3] - rx @ J[3:]
        vel = pin.getVelocity(m, d, joint, _LWA)
        acc = pin.getAcceleration(m, d, joint, _LWA)
        w = vel.angular
        vp = vel.linear + cross3(w, r)
        ap = acc.linear + cross3(acc.angular, r) + cross3(w, vp)
        return Jp, ap
