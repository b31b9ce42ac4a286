"""Pictures of the VH at given configurations: PyBullet's CPU renderer, no display needed.

:func:`render_configurations` puts the VH of a DIRECT plant at each configuration ``q``
(Pinocchio order, as logged in a run's ``q_0..q_45`` columns) and takes one
``getCameraImage`` with ``ER_TINY_RENDERER``. PyBullet draws its planes with a checker
texture; inclined contact patches are added as thin coloured visual boxes on top, so that
a slope shows where it is a contact surface.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pushrec_cosim.model.environment import Environment
from pushrec_cosim.plant.quiet import import_pybullet_quietly

#: RGBA colour of inclined patches.
SLOPE_RGBA = (0.86, 0.72, 0.50, 1.0)
_THICKNESS_M = 0.004
_MAX_HALF_M = 2.5  # patches are clipped to a square of this half-size around the origin


def render_configurations(environment: Environment, qs: Sequence[np.ndarray],
                          width: int = 320, height: int = 240,
                          yaw_deg: float = 50.0, pitch_deg: float = -15.0,
                          distance_m: float = 2.6,
                          cameras: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                          fov_deg: float = 45.0) -> list[np.ndarray]:
    """One RGB picture (height, width, 3) uint8 per configuration (see module docstring).

    The camera looks at the pelvis of each configuration (horizontally) at 0.8 m height,
    from ``distance_m`` away, ``yaw_deg`` about z (0: from +x... PyBullet convention) and
    ``pitch_deg`` (negative: from above); or, with ``cameras``, from each ``(eye, target)``
    (world, m; z up). ``fov_deg``: vertical field of view.
    """
    from pushrec_cosim.plant.pybullet_plant import PyBulletPlant

    pb = import_pybullet_quietly()
    out: list[np.ndarray] = []
    with PyBulletPlant(environment) as plant:
        c = plant._cid
        _add_patch_visuals(pb, c, environment)
        proj = pb.computeProjectionMatrixFOV(fov=fov_deg, aspect=width / height, nearVal=0.05,
                                             farVal=20.0, physicsClientId=c)
        for i, q in enumerate(qs):
            q = np.asarray(q, dtype=float)
            plant.reset(q)
            if cameras is not None:
                eye, aim = cameras[i]
                view = pb.computeViewMatrix(list(map(float, eye)), list(map(float, aim)),
                                            [0.0, 0.0, 1.0], physicsClientId=c)
            else:
                target = [float(q[0]), float(q[1]), 0.8]
                view = pb.computeViewMatrixFromYawPitchRoll(
                    cameraTargetPosition=target, distance=distance_m, yaw=yaw_deg,
                    pitch=pitch_deg, roll=0.0, upAxisIndex=2, physicsClientId=c)
            img = pb.getCameraImage(width, height, viewMatrix=view, projectionMatrix=proj,
                                    renderer=pb.ER_TINY_RENDERER, shadow=0,
                                    physicsClientId=c)
            rgba = np.asarray(img[2], dtype=np.uint8).reshape(height, width, 4)
            out.append(rgba[:, :, :3].copy())
    return out


def _add_patch_visuals(pb, client: int, environment: Environment) -> None:
    for patch in environment.contact_patches():
        v = np.clip(patch.vertices_local, -_MAX_HALF_M, _MAX_HALF_M)
        lo, hi = v.min(axis=0), v.max(axis=0)
        if np.any(hi - lo < 1e-6):
            continue
        centre_local = 0.5 * (lo + hi)
        r = patch.rotation_world
        n = r[:, 2]
        if n[2] > 0.999:  # level: PyBullet draws its planes (checker) already
            continue
        # just above the plane (no z-fighting with PyBullet's own drawing of it)
        centre = patch.origin_world + r[:, :2] @ centre_local + n * (0.002 - _THICKNESS_M)
        vis = pb.createVisualShape(pb.GEOM_BOX,
                                   halfExtents=[*(0.5 * (hi - lo)).tolist(), _THICKNESS_M],
                                   rgbaColor=list(SLOPE_RGBA),
                                   physicsClientId=client)
        pb.createMultiBody(0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis,
                           basePosition=centre.tolist(),
                           baseOrientation=_matrix_to_quat(r).tolist(),
                           physicsClientId=client)


def _matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """Rotation matrix -> quaternion (x, y, z, w)."""
    t = np.trace(r)
    if t > 0:
        s = 0.5 / np.sqrt(t + 1.0)
        return np.array([(r[2, 1] - r[1, 2]) * s, (r[0, 2] - r[2, 0]) * s,
                         (r[1, 0] - r[0, 1]) * s, 0.25 / s])
    i = int(np.argmax(np.diag(r)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
    q = np.zeros(4)
    q[i] = 0.25 * s
    q[j] = (r[j, i] + r[i, j]) / s
    q[k] = (r[k, i] + r[i, k]) / s
    q[3] = (r[k, j] - r[j, k]) / s
    return q
