"""Desired trajectory of the limb changing contact (the swing sole), and the PD law (6).

Position: minimum-jerk interpolation from the lift-off position to the target ``P`` plus a
mid-swing raise ``clearance * 64 s^3 (1 - s)^3`` along the world vertical (zero velocity
and acceleration of the raise at both ends, peak ``clearance`` at mid-swing); a hand's
raise is along the target surface's normal (``raise_direction``), so that the palm comes
to a wall from in front of it. Orientation:
slerp (constant body axis) from the lift-off rotation to the target rotation with the same
minimum-jerk time law. After the step time the trajectory holds the target pose.

Around the stance leg (:func:`around_stance`): when the straight horizontal path would take
the swing leg's footprint through the stance leg's (a crossover step in front of or behind
the stance foot), the path is bent by *staggering* its components: the part of the
displacement along the stance foot's sagittal axis leads (minimum-jerk over ``[0, a]`` of
the normalised time), the rest lags (over ``[1 - a, 1]``), so that the swing foot first
moves in front of (behind) the stance foot, then across. ``a`` is the largest value in
``(0.5, 1]`` whose path stays out of the keep-out box (:class:`StanceKeepOut`); ``a = 0.5``
is the L-shaped path, clear whenever the start is beside the stance leg and the target in
front of or behind it (the planner's swing-leg rule). Both laws are minimum-jerk on their
interval and constant outside it, so position, velocity and acceleration stay continuous
and vanish at both ends. ``a = 1`` is the ordinary path, computed by the same expressions
as without the keep-out (bit-identical).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from pushrec_cosim.config import defaults as D

_EZ = np.array([0.0, 0.0, 1.0])


def minimum_jerk(s: float) -> tuple[float, float, float]:
    """sigma, dsigma/ds, d2sigma/ds2 of the minimum-jerk law on s in [0, 1]."""
    s2, s3 = s * s, s * s * s
    return (10 * s3 - 15 * s3 * s + 6 * s3 * s2,
            30 * s2 - 60 * s3 + 30 * s2 * s2,
            60 * s - 180 * s2 + 120 * s3)


def _min_jerk_v(s: np.ndarray) -> np.ndarray:
    """Sigma of the minimum-jerk law, vectorised."""
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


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


def staggered(s: float, a: float, lead: bool) -> tuple[float, float, float]:
    """Minimum-jerk law on ``[0, a]`` (``lead``) or ``[1 - a, 1]``, and its s-derivatives."""
    u = s / a if lead else (s - (1.0 - a)) / a
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    sig, dsig, ddsig = minimum_jerk(u)
    return sig, dsig / a, ddsig / (a * a)


@dataclass(frozen=True)
class StanceKeepOut:
    """Where the swing sole origin must not pass: a box about the stance ankle, horizontal.

    Attributes:
        origin_world: stance sole origin (below the ankle), m, world.
        lateral_world, forward_world: the stance sole's horizontal axes (unit, world).
        lateral_m, front_m, back_m: the open box ``|d.lateral| < lateral_m``,
            ``-back_m < d.forward < front_m`` of the horizontal offset ``d`` from the
            origin, m (:func:`pushrec_cosim.model.body_geometry.stance_keep_out_local`).
    """

    origin_world: np.ndarray
    lateral_world: np.ndarray
    forward_world: np.ndarray
    lateral_m: float
    front_m: float
    back_m: float

    def depth(self, points_world: np.ndarray) -> np.ndarray:
        """How deep each point (n, 3) is inside the box, m (<= 0: outside)."""
        d = np.asarray(points_world, float)[:, :2] - self.origin_world[:2]
        dl, df = d @ self.lateral_world[:2], d @ self.forward_world[:2]
        return np.minimum(np.minimum(self.lateral_m - np.abs(dl), self.front_m - df),
                          df + self.back_m)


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
        stagger: ``a`` of the module docstring, in (0.5, 1]; 1: the straight path.
        sagittal_world: the leading axis when ``stagger < 1`` (unit, horizontal).
        raise_direction: the direction of the mid-swing raise (unit, world; None: up).
    """

    start_position: np.ndarray
    start_rotation: np.ndarray
    target_position: np.ndarray
    target_rotation: np.ndarray
    lift_off_s: float
    duration_s: float
    clearance_m: float = 0.05
    stagger: float = 1.0
    sagittal_world: np.ndarray | None = None
    raise_direction: np.ndarray | None = None   # unit, world; None: the world vertical

    def __post_init__(self) -> None:
        if not self.duration_s > 0.0:
            raise ValueError(f"duration_s must be > 0, got {self.duration_s}")
        if not 0.5 <= self.stagger <= 1.0:
            raise ValueError(f"stagger must be in [0.5, 1], got {self.stagger}")
        if self.stagger < 1.0 and self.sagittal_world is None:
            raise ValueError("a staggered path needs its sagittal_world axis")

    @property
    def _up(self) -> np.ndarray:
        return _EZ if self.raise_direction is None else np.asarray(self.raise_direction)

    @property
    def end_s(self) -> float:
        """Touch-down time (t_E), s."""
        return self.lift_off_s + self.duration_s

    def positions(self, s: np.ndarray) -> np.ndarray:
        """Desired sole positions (n, 3), m, at normalised times ``s`` in [0, 1].

        Vectorised, for checking a path; :meth:`sample` is the reference.
        """
        s = np.clip(np.asarray(s, float), 0.0, 1.0)[:, None]
        start = np.asarray(self.start_position, float)
        dp = np.asarray(self.target_position, float) - start
        b = 64 * s**3 * (1.0 - s)**3 * self.clearance_m * self._up
        if self.stagger == 1.0 or self.sagittal_world is None:
            return start + _min_jerk_v(s) * dp + b
        a = self.stagger
        sag = float(dp @ self.sagittal_world) * self.sagittal_world
        lead = _min_jerk_v(np.clip(s / a, 0.0, 1.0))
        lag = _min_jerk_v(np.clip((s - (1.0 - a)) / a, 0.0, 1.0))
        return start + lead * sag + lag * (dp - sag) + b

    def sample(self, time_s: float) -> SwingSample:
        """The desired sole pose, twist and acceleration at ``time_s`` (held after t_E)."""
        T = self.duration_s
        s = min(max((time_s - self.lift_off_s) / T, 0.0), 1.0)
        sig, dsig, ddsig = minimum_jerk(s)
        b, db, ddb = _raise(s)
        dp = np.asarray(self.target_position) - np.asarray(self.start_position)
        h = self.clearance_m * self._up
        if self.stagger == 1.0:
            pos = self.start_position + sig * dp + b * h
            vel = (dsig * dp + db * h) / T
            acc = (ddsig * dp + ddb * h) / T**2
        else:
            assert self.sagittal_world is not None
            sag = float(dp @ self.sagittal_world) * self.sagittal_world
            rest = dp - sag
            s1, ds1, dds1 = staggered(s, self.stagger, lead=True)
            s2, ds2, dds2 = staggered(s, self.stagger, lead=False)
            pos = self.start_position + s1 * sag + s2 * rest + b * h
            vel = (ds1 * sag + ds2 * rest + db * h) / T
            acc = (dds1 * sag + dds2 * rest + ddb * h) / T**2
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


#: Samples of the normalised time on which a path is checked against the keep-out box, and
#: the stagger values tried (largest first: the gentlest path that clears).
_CHECK_SAMPLES = np.linspace(0.0, 1.0, 4001)
_STAGGERS = tuple(round(1.0 - 0.025 * k, 3) for k in range(21))


def path_depth(traj: SwingTrajectory, keep_out: StanceKeepOut) -> float:
    """Deepest point of the trajectory's path inside the keep-out box, m (<= 0: clear)."""
    return float(np.max(keep_out.depth(traj.positions(_CHECK_SAMPLES))))


def around_stance(traj: SwingTrajectory, keep_out: StanceKeepOut | None,
                  tol_m: float = 1e-9) -> SwingTrajectory:
    """``traj`` bent around the stance leg if its straight path enters ``keep_out``.

    Returned unchanged (the same object) when the straight path is clear or there is no
    keep-out; else with the largest stagger whose path is clear (module docstring), or,
    when none is (a start or a target inside the box), the one that enters it least.
    """
    if keep_out is None or path_depth(traj, keep_out) <= tol_m:
        return traj
    axis = np.array([keep_out.forward_world[0], keep_out.forward_world[1], 0.0])
    axis /= np.linalg.norm(axis)
    best: tuple[float, SwingTrajectory] | None = None
    for a in _STAGGERS[1:]:
        cand = replace(traj, stagger=a, sagittal_world=axis)
        depth = path_depth(cand, keep_out)
        if depth <= tol_m:
            return cand
        if best is None or depth < best[0]:
            best = (depth, cand)
    assert best is not None
    return best[1]


#: ``over_z_m`` of a command without an obstacle on the way (m: far below any surface).
NO_OBSTACLE = -1.0e3
#: Raises tried over an obstacle, m (smallest first), and the stagger values (vertical
#: displacement leading: the sole rises first, then travels).
_OVER_RAISES = tuple(round(0.05 + 0.025 * k, 3) for k in range(15))


def over_depth(traj: SwingTrajectory, over_z_m: float, over_from: float,
               over_to: float) -> float:
    """How far (m) the path dips below ``over_z_m`` where it should be above it.

    Over ``[over_from, over_to]`` of its horizontal travel; <= 0: clear.
    """
    p = traj.positions(_CHECK_SAMPLES)
    start = np.asarray(traj.start_position, float)[:2]
    total = float(np.linalg.norm(np.asarray(traj.target_position, float)[:2] - start))
    if total < 1e-9:
        return float(over_z_m - p[:, 2].min())
    progress = np.linalg.norm(p[:, :2] - start, axis=1) / total
    over = (progress >= over_from - 1e-9) & (progress <= over_to + 1e-9)
    return float(np.max(over_z_m - p[over, 2])) if over.any() else -np.inf


def over_obstacle(traj: SwingTrajectory, over_z_m: float, over_from: float = 0.0,
                  over_to: float = 1.0) -> SwingTrajectory:
    """``traj`` raised and staggered (vertical first) to pass over an obstacle.

    The sole stays above ``over_z_m`` (m, world) over ``[over_from, over_to]`` of its
    horizontal travel.

    The gentlest path that clears: the smallest raise (from ``traj.clearance_m``), then
    the largest stagger; unchanged (the same object) when it is already clear; the
    highest, most staggered one when none clears.
    """
    if over_depth(traj, over_z_m, over_from, over_to) <= 0.0:
        return traj
    best: tuple[float, SwingTrajectory] | None = None
    for h in (r for r in _OVER_RAISES if r >= traj.clearance_m):
        for a in _STAGGERS:
            cand = replace(traj, clearance_m=h, stagger=a, sagittal_world=_EZ.copy())
            depth = over_depth(cand, over_z_m, over_from, over_to)
            if depth <= 0.0:
                return cand
            if best is None or depth < best[0]:
                best = (depth, cand)
    assert best is not None
    return best[1]


def stance_keep_out(position_world: np.ndarray, rotation_world: np.ndarray,
                    clearance_m: float) -> StanceKeepOut:
    """The keep-out box of a stance sole at this pose (world), for this clearance (m)."""
    from pushrec_cosim.model.body_geometry import stance_keep_out_local

    lat, front, back = stance_keep_out_local(clearance_m)

    def horizontal(v: np.ndarray) -> np.ndarray:
        u = np.array([v[0], v[1], 0.0])
        return u / np.linalg.norm(u)

    return StanceKeepOut(np.asarray(position_world, float).copy(),
                         horizontal(rotation_world[:, 0]), horizontal(rotation_world[:, 1]),
                         lat, front, back)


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
