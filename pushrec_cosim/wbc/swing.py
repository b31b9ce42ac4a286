"""Desired trajectory of the limb changing contact (the swing sole), and the PD law (6).

Position: minimum-jerk interpolation from the lift-off position to the target ``P`` plus a
mid-swing raise ``clearance * 64 s^3 (1 - s)^3`` along the world vertical (zero velocity
and acceleration of the raise at both ends, peak ``clearance`` at mid-swing). Orientation:
slerp (constant body axis) from the lift-off rotation to the target rotation with the same
minimum-jerk time law. After the step time the trajectory holds the target pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D

_EZ = np.array([0.0, 0.0, 1.0])


def _min_jerk(s: float) -> tuple[float, float, float]:
    """sigma, dsigma/ds, d2sigma/ds2 of the minimum-jerk law on s in [0, 1]."""
    s2, s3 = s * s, s * s * s
    return (10 * s3 - 15 * s3 * s + 6 * s3 * s2,
            30 * s2 - 60 * s3 + 30 * s2 * s2,
            60 * s - 180 * s2 + 120 * s3)


def _raise(s: float) -> tuple[float, float, float]:
    """Mid-swing raise profile b(s) = 64 s^3 (1-s)^3 and its first two derivatives in s."""
    u = 1.0 - s
    return (64 * s**3 * u**3,
            64 * (3 * s**2 * u**3 - 3 * s**3 * u**2),
            64 * (6 * s * u**3 - 18 * s**2 * u**2 + 6 * s**3 * u))


def target_rotation(normal_world: np.ndarray, start_rotation: np.ndarray) -> np.ndarray:
    """Sole rotation on a surface of normal ``normal_world`` keeping the start heading.

    The heading (yaw of the sole's x axis about the world vertical) is taken from
    ``start_rotation``; then the minimal rotation from the world vertical to the normal.
    """
    x = start_rotation[:, 0]
    yaw = np.arctan2(x[1], x[0])
    Rz = pin.utils.rpyToMatrix(0.0, 0.0, float(yaw))
    n = np.asarray(normal_world, dtype=float) / np.linalg.norm(normal_world)
    axis = np.cross(_EZ, n)
    s, c = np.linalg.norm(axis), float(_EZ @ n)
    tilt = np.eye(3) if s < 1e-12 else pin.exp3(axis / s * np.arctan2(s, c))
    return tilt @ Rz


@dataclass(frozen=True)
class SwingSample:
    """Desired sole pose, twist and acceleration at one time, world axes."""

    position: np.ndarray       # m
    rotation: np.ndarray       # (3, 3)
    velocity: np.ndarray       # (6,) m/s, rad/s
    acceleration: np.ndarray   # (6,) m/s^2, rad/s^2


@dataclass(frozen=True)
class SwingTrajectory:
    """Sole trajectory from lift-off to touch-down.

    Attributes:
        start_position, start_rotation: sole pose at lift-off (m, world).
        target_position, target_rotation: sole pose at touch-down (P and the surface's
            orientation).
        lift_off_s: lift-off time (t_BR), s.
        duration_s: step time, s (> 0).
        clearance_m: mid-swing raise above the straight line, m.
    """

    start_position: np.ndarray
    start_rotation: np.ndarray
    target_position: np.ndarray
    target_rotation: np.ndarray
    lift_off_s: float
    duration_s: float
    clearance_m: float = 0.05

    def __post_init__(self) -> None:
        if not self.duration_s > 0.0:
            raise ValueError(f"duration_s must be > 0, got {self.duration_s}")

    @property
    def end_s(self) -> float:
        """Touch-down time (t_E), s."""
        return self.lift_off_s + self.duration_s

    def sample(self, time_s: float) -> SwingSample:
        """The desired sole pose, twist and acceleration at ``time_s`` (held after t_E)."""
        T = self.duration_s
        s = min(max((time_s - self.lift_off_s) / T, 0.0), 1.0)
        sig, dsig, ddsig = _min_jerk(s)
        b, db, ddb = _raise(s)
        dp = np.asarray(self.target_position) - np.asarray(self.start_position)
        h = self.clearance_m * _EZ
        pos = self.start_position + sig * dp + b * h
        vel = (dsig * dp + db * h) / T
        acc = (ddsig * dp + ddb * h) / T**2
        w_rel = pin.log3(self.start_rotation.T @ self.target_rotation)
        rot = self.start_rotation @ pin.exp3(sig * w_rel)
        axis_world = self.start_rotation @ w_rel
        if s in (0.0, 1.0) and (time_s < self.lift_off_s or time_s > self.end_s):
            vel, acc = np.zeros(3), np.zeros(3)
            omega, domega = np.zeros(3), np.zeros(3)
        else:
            omega, domega = axis_world * dsig / T, axis_world * ddsig / T**2
        return SwingSample(position=pos, rotation=rot, velocity=np.concatenate([vel, omega]),
                           acceleration=np.concatenate([acc, domega]))


@dataclass(frozen=True)
class PDGains:
    """PD gains of eq. (6): translation (1/s^2, 1/s) and rotation (1/s^2, 1/s)."""

    kp_lin: float = D.KP_LIN_1_S2
    kd_lin: float = D.KD_LIN_1_S
    kp_rot: float = D.KP_ROT_1_S2
    kd_rot: float = D.KD_ROT_1_S


def desired_acceleration(sample: SwingSample, position: np.ndarray, rotation: np.ndarray,
                         twist: np.ndarray, gains: PDGains, feedforward: bool = True
                         ) -> np.ndarray:
    """Desired swing acceleration ``a_c^des = a_ff + Kp dP + Kd (V_des - V)``, (6,) world.

    Eq. (6) plus the trajectory's acceleration as feed-forward; the rotation error is
    ``log3(R_des R^T)`` (world axes).
    """
    e_p = sample.position - position
    e_r = pin.log3(sample.rotation @ rotation.T)
    e_v = sample.velocity - twist
    a = np.concatenate([gains.kp_lin * e_p + gains.kd_lin * e_v[:3],
                        gains.kp_rot * e_r + gains.kd_rot * e_v[3:]])
    if feedforward:
        a = a + sample.acceleration
    return a
