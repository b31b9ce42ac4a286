"""Small rotation and vector helpers in plain float64 arithmetic.

Written out term for term: on 3-vectors and quaternions numpy's per-call overhead is many
times the arithmetic, and PyBullet's own quaternion helpers round to float32.
"""

from __future__ import annotations

import numpy as np


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """3x3 rotation of a unit quaternion (x, y, z, w), in float64."""
    x, y, z, w = quat_xyzw
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quat_mul(a, b) -> np.ndarray:
    """Hamilton product a * b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def quat_conj(a) -> np.ndarray:
    """The conjugate of a quaternion (x, y, z, w)."""
    return np.array([-a[0], -a[1], -a[2], a[3]])


def cross3(a, b) -> np.ndarray:
    """``a x b`` of two 3-vectors (arrays or sequences of floats), rounded as numpy.cross."""
    a0, a1, a2 = a.tolist() if isinstance(a, np.ndarray) else a
    b0, b1, b2 = b.tolist() if isinstance(b, np.ndarray) else b
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))
