"""Brace clearance: a velocity damper keeping the body off the surface a hand braces on.

A hand braced on a wall stops the arm, not the body above it: the trunk and head keep
turning towards the wall, and only the hand (and forearm) may touch it. With the muscles'
force-velocity relation (docs/deviations.md row 50) the env3 50 N s brace had its head on the
wall at 0.36 s: the QP did not know the wall is there (docs/controller.md, Session 10). While
a hand's command targets a surface (swinging or established), each of
:data:`~pushrec_cosim.config.defaults.BRACE_CLEARANCE_LINKS`' collision shapes nearer its
plane than ``influence_m`` gets the row (``c`` the shape's point nearest the plane, ``d``
its distance, ``n`` the plane's normal out of the surface)

    n.J_c vdot + n.a0_c >= (-(d - d_s) / T - d') / dt

that after the step it approaches no faster than ``(d - d_s) / T`` (the arm-body
clearance's damper, :mod:`pushrec_cosim.wbc.clearance`), soft at ``weight / 2 s^2``. A
sphere's rate and drift are its centre's (exact); a box's or cylinder's those of the
nearest point as a point of the body (the arm-body clearance's witness points are too).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D
from pushrec_cosim.errors import ModelError
from pushrec_cosim.wbc.clearance import ClearanceRows

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class BraceClearanceParams:
    """The damper's links, distances, time constant and slack weight (J per (m/s^2)^2)."""

    links: tuple[str, ...] = D.BRACE_CLEARANCE_LINKS
    influence_m: float = D.BRACE_CLEARANCE_INFLUENCE_M
    safety_m: float = D.BRACE_CLEARANCE_SAFETY_M
    time_s: float = D.BRACE_CLEARANCE_TIME_S
    weight: float = D.BRACE_CLEARANCE_WEIGHT


def support_point_local(shape, direction_local: np.ndarray) -> np.ndarray:
    """The point of ``shape`` (Sphere, Box or Cylinder) farthest along a unit direction.

    ``direction_local`` and the point are in the shape's frame (about its origin).
    """
    u = np.asarray(direction_local, dtype=float)
    name = type(shape).__name__
    if name == "Sphere":
        return float(shape.radius) * u
    if name == "Box":
        return np.where(u >= 0.0, 1.0, -1.0) * np.asarray(shape.halfSide, dtype=float)
    if name == "Cylinder":   # axis z
        radial = np.array([u[0], u[1], 0.0])
        r = np.linalg.norm(radial)
        rim = radial / r * float(shape.radius) if r > 1e-12 else np.zeros(3)
        return rim + np.array([0.0, 0.0, np.copysign(float(shape.halfLength), u[2])])
    raise ModelError(f"brace clearance: no support point of a {name} collision shape "
                     "(Sphere, Box and Cylinder only)")


class BraceClearance:
    """The listed links' collision shapes and their rows against a braced plane."""

    def __init__(self, model: pin.Model, geometry: pin.GeometryModel,
                 params: BraceClearanceParams = BraceClearanceParams()) -> None:
        self.model, self.params = model, params
        self.data = model.createData()
        self._zero = np.zeros(model.nv)
        objs = [o for o in geometry.geometryObjects
                if model.frames[o.parentFrame].name in params.links]
        missing = set(params.links) - {model.frames[o.parentFrame].name for o in objs}
        if missing:
            raise ModelError(f"brace clearance: no collision shape of {sorted(missing)}")
        #: per shape: (link, joint, placement in the joint, shape)
        self._shapes = [(model.frames[o.parentFrame].name, o.parentJoint, o.placement.copy(),
                         o.geometry) for o in objs]

    def rows(self, q: np.ndarray, v: np.ndarray, dt: float, point_world: Sequence[float],
             normal_world: Sequence[float]) -> ClearanceRows | None:
        """The rows of the shapes nearer the plane than ``influence_m``; None if none.

        ``point_world``: a point of the plane; ``normal_world``: its normal out of the surface.
        """
        p = self.params
        if not self._shapes or p.influence_m <= 0.0:
            return None
        m, d = self.model, self.data
        n = np.asarray(normal_world, dtype=float)
        n = n / np.linalg.norm(n)
        P = np.asarray(point_world, dtype=float)
        pin.forwardKinematics(m, d, q, v, self._zero)
        near = []
        for link, joint, placement, shape in self._shapes:
            oMg = d.oMi[joint] * placement
            c = oMg.translation + oMg.rotation @ support_point_local(
                shape, oMg.rotation.T @ -n)
            dist = float(n @ (c - P))
            if dist < p.influence_m:
                # a sphere's nearest point slides over it: its centre moves as the distance
                point = oMg.translation if type(shape).__name__ == "Sphere" else c
                near.append((link, joint, point, dist))
        if not near:
            return None
        pin.computeJointJacobians(m, d)
        J_rows, a_min, pairs = [], [], []
        for link, joint, c, dist in near:
            J = pin.getJointJacobian(m, d, joint, _LWA)
            r = c - d.oMi[joint].translation
            Jc = J[:3] - pin.skew(r) @ J[3:]
            vel = pin.getVelocity(m, d, joint, _LWA)
            acc = pin.getAcceleration(m, d, joint, _LWA)
            vc = vel.linear + np.cross(vel.angular, r)
            a0 = acc.linear + np.cross(acc.angular, r) + np.cross(vel.angular, vc)
            J_rows.append(n @ Jc)
            a_min.append((-(dist - p.safety_m) / p.time_s - float(n @ vc)) / dt - float(n @ a0))
            pairs.append((link, "brace surface", dist))
        return ClearanceRows(J=np.array(J_rows), a_min=np.array(a_min), weight=p.weight,
                             pairs=tuple(pairs))
