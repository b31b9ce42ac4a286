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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: The arm links (per side) and the body links they keep clear of (the upper arm and the
#: thorax are adjacent bodies: they overlap at the shoulder and do not collide).
ARM_LINKS = ("upper_arm", "forearm", "hand")
BODY_LINKS = ("pelvis", "abdomen", "thorax", "head", "left_thigh", "right_thigh")
ADJACENT = {("upper_arm", "thorax")}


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
    weight: float
    pairs: tuple[tuple[str, str, float], ...] = ()   # (arm link, body link, d m) per row


@dataclass(frozen=True)
class ClearanceParams:
    """The damper's distances and time constant.

    ``influence_m``: pairs closer than this get a row (0: off); ``safety_m``: ``d_s``;
    ``time_s``: ``T``; ``weight``: the slack penalty, J per (m/s^2)^2.
    """

    influence_m: float = D.ARM_CLEARANCE_INFLUENCE_M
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

    def rows(self, q: np.ndarray, v: np.ndarray, dt: float) -> ClearanceRows | None:
        """The rows of the pairs closer than ``influence_m`` at ``(q, v)``; None if none."""
        p = self.params
        if p.influence_m <= 0.0:
            return None
        m, d, g, gd = self.model, self.data, self.geometry, self.geometry_data
        pin.forwardKinematics(m, d, q, v, self._zero)
        pin.computeJointJacobians(m, d)
        pin.updateGeometryPlacements(m, d, g, gd)
        J_rows, a_min, pairs = [], [], []
        centre = [gd.oMg[i].translation for i in range(len(self._radius))]
        for k, pair in enumerate(g.collisionPairs):
            i, j = pair.first, pair.second
            if (np.linalg.norm(centre[i] - centre[j]) - self._radius[i] - self._radius[j]
                    >= p.influence_m):
                continue   # the bounding spheres are further apart
            res = pin.computeDistance(g, gd, k)
            dist = float(res.min_distance)
            if dist >= p.influence_m:
                continue
            n = np.asarray(res.normal, float)
            ob, oa = g.geometryObjects[pair.first], g.geometryObjects[pair.second]
            Ja, aa = self._point(oa.parentJoint, np.asarray(res.getNearestPoint2(), float))
            Jb, ab = self._point(ob.parentJoint, np.asarray(res.getNearestPoint1(), float))
            row = n @ (Ja - Jb)
            rate = float(row @ v)
            J_rows.append(row)
            a_min.append((-(dist - p.safety_m) / p.time_s - rate) / dt - float(n @ (aa - ab)))
            pairs.append((m.frames[oa.parentFrame].name, m.frames[ob.parentFrame].name, dist))
        if not J_rows:
            return None
        return ClearanceRows(J=np.array(J_rows), a_min=np.array(a_min), weight=p.weight,
                             pairs=tuple(pairs))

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
        vp = vel.linear + np.cross(w, r)
        ap = acc.linear + np.cross(acc.angular, r) + np.cross(w, vp)
        return Jp, ap
