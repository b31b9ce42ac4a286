"""The torque a joint's muscles can deliver at its speed: Hill's force-velocity relation.

A muscle shortening faster pulls less (Hill 1938): ``T(w) = T0 (1 - w/w0) / (1 + w/(k w0))``
for a joint turning at ``w >= 0`` in the direction of its torque (concentric), zero from
``w0`` (the joint's shortening speed limit) on; braking (eccentric) torques keep ``T0``. The
plant applies the commanded torque clipped to what the muscles deliver, at every physics
step: a held stance torque on a foot that leaves the ground, or an arm driven at its torque
bound towards its range end, stops accelerating instead of whipping into the joint stop
(docs/robustness.md, Session 9). The controller's QP bounds its torques the same way
(:func:`torque_bounds`), so that it does not count on torque the muscles do not have.
"""

from __future__ import annotations

import math

import numpy as np


def hill_fraction(speed_rad_s: np.ndarray, max_speed_rad_s: float,
                  curvature: float) -> np.ndarray:
    """``T(w) / T0`` of a concentric joint turning at ``speed_rad_s`` (>= 0).

    1 at rest, 0 from ``max_speed_rad_s`` on; ``curvature`` is Hill's ``a / F0`` (inf: a
    straight line).
    """
    return _hill(np.minimum(np.asarray(speed_rad_s, dtype=float) / max_speed_rad_s, 1.0),
                 curvature)


def _hill(x, curvature: float):
    """Hill's ``T / T0`` at ``x = w / w0`` in [0, 1] (a float or an array, elementwise)."""
    return 1.0 - x if math.isinf(curvature) else (1.0 - x) / (1.0 + x / curvature)


def torque_bounds(effort_Nm: np.ndarray, v_rad_s: np.ndarray, max_speed_rad_s: float,
                  curvature: float) -> tuple[np.ndarray, np.ndarray]:
    """The bounds ``(lo, hi)`` (N m) of the torques the muscles deliver at the rates ``v_rad_s``.

    ``hi = effort * hill_fraction(v)`` where the joint turns positively (else ``effort``),
    ``lo`` the same for the negative side; ``(-effort, effort)`` if ``max_speed_rad_s`` is 0.
    """
    effort = np.asarray(effort_Nm, dtype=float)
    if max_speed_rad_s <= 0.0:
        return -effort, effort
    v = np.asarray(v_rad_s, dtype=float)
    cap = effort * hill_fraction(np.abs(v), max_speed_rad_s, curvature)
    return np.where(v < 0.0, -cap, -effort), np.where(v > 0.0, cap, effort)


def onset_speed(fraction: float, max_speed_rad_s: float, curvature: float) -> float:
    """The rate (rad/s) from which a concentric torque of ``fraction`` of the effort is clipped.

    The inverse of :func:`hill_fraction`: ``w0 (1 - f) / (1 + f / k)``.
    """
    f = min(max(fraction, 0.0), 1.0)
    if math.isinf(curvature):
        return max_speed_rad_s * (1.0 - f)
    return max_speed_rad_s * (1.0 - f) / (1.0 + f / curvature)


def clip_one(tau_Nm: float, v_rad_s: float, effort_Nm: float, max_speed_rad_s: float,
             curvature: float) -> float:
    """``tau_Nm`` clipped to what the joint's muscles deliver at the rate ``v_rad_s``.

    ``|tau| <= effort * hill_fraction(|v|)`` where ``tau`` and ``v`` have the same sign;
    unchanged where they do not (braking). In plain floats: the plant calls it per joint at
    every physics step (with ``max_speed_rad_s > 0``).
    """
    if not tau_Nm * v_rad_s > 0.0:
        return tau_Nm
    cap = effort_Nm * _hill(min(abs(v_rad_s) / max_speed_rad_s, 1.0), curvature)
    return min(max(tau_Nm, -cap), cap)
