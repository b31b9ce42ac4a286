r"""Step-by-step kinetic-energy minimisation with a fixed contact set (Fig. 2, t_BR..t_E).

While the limb moves (step time), the remaining contacts minimise the point-mass kinetic
energy period by period, one QP per period (length T):

    minimise    1/2 m ||Xd_k+1||^2 = 1/2 m ||Xd_k + T (sum f / m + g)||^2  (+ eps ||W||^2)
    subject to  sum_i (O_i - X_k) x f_i + tau_i = 0,   A_i W_i <= b_i

The direction of motion is free here (a single stance foot cannot in general keep the
motion along d), and so is the height: the cost penalises the vertical velocity too.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.simple_model._qp import solve_dense_qp
from pushrec_cosim.simple_model.contact import ContactSurface, stacked_constraints
from pushrec_cosim.simple_model.dynamics import GRAVITY_WORLD, period_maps, step

_REG = 1e-9


@dataclass(frozen=True)
class KineticResult:
    """Predicted COM trajectory of :func:`solve_kinetic_steps` (times from its start, s)."""

    status: str
    times_s: np.ndarray
    com_world: np.ndarray
    com_vel_world: np.ndarray
    solve_time: float


def solve_kinetic_steps(contacts: Sequence[ContactSurface], mass_kg: float,
                        com_world: np.ndarray, com_vel_world: np.ndarray, duration_s: float,
                        period_s: float = 0.05) -> KineticResult:
    """Minimise the kinetic energy step by step over ``duration_s`` (see module docstring).

    Raises :class:`PlannerInfeasible` if a period's QP is infeasible.
    """
    t0 = time.perf_counter()
    if not contacts:
        raise PlannerInfeasible("no contacts remain during the step (keep at least one "
                                "contact or use a contact addition)", reason="no_contacts")
    n_per = max(1, int(round(duration_s / period_s)))
    T = duration_s / n_per
    n = len(contacts)
    mg = mass_kg * GRAVITY_MPS2
    x = np.asarray(com_world, float).copy()
    v = np.asarray(com_vel_world, float).copy()
    xs, vs = [x.copy()], [v.copy()]
    a_ub, b_ub = stacked_constraints(contacts, mg)
    origins = np.array([c.origin_world for c in contacts])
    for k in range(n_per):
        maps = period_maps(origins, x)
        F = maps.force_sum * mg / mass_kg  # acceleration per unit scaled wrench
        r0 = v + T * GRAVITY_WORLD
        P = T**2 * F.T @ F + _REG * np.eye(6 * n)
        q = T * F.T @ r0
        res = solve_dense_qp(P, q, maps.moment * mg, np.zeros(3), a_ub, b_ub)
        if not res.ok or res.x is None:
            raise PlannerInfeasible(
                f"kinetic-energy QP infeasible at period {k} ({res.status}): the remaining "
                "contacts cannot hold the COM (try a contact addition instead of a change)",
                reason="step_phase_infeasible")
        acc = F @ res.x + GRAVITY_WORLD
        x, v = step(x, v, acc, T)
        xs.append(x.copy())
        vs.append(v.copy())
    return KineticResult("ok", np.arange(n_per + 1) * T, np.array(xs), np.array(vs),
                         time.perf_counter() - t0)
