r"""Discretised point-mass dynamics of the simple model (paper Section II-A).

State ``(X, Xd)`` of the COM (m, m/s, world frame), mass ``m`` (kg), gravity
``g = (0, 0, -g)`` m/s^2 (:mod:`pushrec_cosim.config.constants`). Over period k
(``t in ]t_k, t_k+1]``, length ``T`` s) the
contact wrenches ``W_k = (W_1k ... W_nk)`` are constant, so the acceleration is constant
(zero jerk, the paper's Taylor expansion):

    m Xdd_k = sum_i f_ik + m g
    X_k+1   = X_k + T Xd_k + T^2/2 Xdd_k
    Xd_k+1  = Xd_k + T Xdd_k

Null inertia about the COM: the rate of angular momentum about the COM is zero,
``sum_i (O_i - X) x f_i + tau_i = 0``. It is bilinear in (X, f); the simple model imposes
it with ``X = X_k``, the COM at the start of the period (known when the periods are solved
one at a time, so the constraint is linear in W_k). Inside the support-change NLP, X_k is
itself a function of the earlier wrenches and the bilinear form is kept exactly.

Wrench vector layout: ``W_k = (f_1, tau_1, f_2, tau_2, ...)``, 6 entries per contact,
torques about each contact's origin ``O_i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_WORLD_MPS2

#: Gravity, world frame, m/s^2.
GRAVITY_WORLD = np.array(GRAVITY_WORLD_MPS2)


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b = a x b``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class PeriodMaps:
    """Linear maps of one period, for contacts at ``origins`` and the COM at ``X_k``.

    Attributes:
        force_sum: (3, 6n), ``force_sum @ W = sum_i f_i`` (N).
        moment: (3, 6n), ``moment @ W = sum_i (O_i - X_k) x f_i + tau_i`` (N m).
    """

    force_sum: np.ndarray
    moment: np.ndarray


def period_maps(origins_world: np.ndarray, com_world: np.ndarray) -> PeriodMaps:
    """Maps of :class:`PeriodMaps` for contact origins (n, 3) and the COM X_k (3,)."""
    origins = np.atleast_2d(np.asarray(origins_world, dtype=float))
    n = len(origins)
    fs = np.zeros((3, 6 * n))
    mo = np.zeros((3, 6 * n))
    for i, o in enumerate(origins):
        fs[:, 6 * i:6 * i + 3] = np.eye(3)
        mo[:, 6 * i:6 * i + 3] = skew(o - com_world)
        mo[:, 6 * i + 3:6 * i + 6] = np.eye(3)
    return PeriodMaps(fs, mo)


def acceleration(force_sum_n: np.ndarray, mass_kg: float,
                 gravity: np.ndarray = GRAVITY_WORLD) -> np.ndarray:
    """COM acceleration ``sum f / m + g`` (m/s^2) from the summed contact force (N)."""
    return np.asarray(force_sum_n) / mass_kg + gravity


def step(com_world: np.ndarray, com_vel_world: np.ndarray, com_acc_world: np.ndarray,
         period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed form of one period at constant acceleration: ``(X_k+1, Xd_k+1)``."""
    x = com_world + period_s * com_vel_world + 0.5 * period_s**2 * com_acc_world
    v = com_vel_world + period_s * com_acc_world
    return x, v


def state_at(com_world: np.ndarray, com_vel_world: np.ndarray, com_acc_world: np.ndarray,
             t_s: float) -> tuple[np.ndarray, np.ndarray]:
    """State a time ``t_s`` (0 <= t_s <= T) into a period of constant acceleration."""
    return step(com_world, com_vel_world, com_acc_world, t_s)
