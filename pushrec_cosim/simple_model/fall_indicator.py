r"""Fall indicator (paper Section II-C, Fig. 3): is a support change needed?

Given contacts and the COM state ``(X_BR, Xd_BR)`` at t_BR, the direction of the push is
``d = horizontal(Xd_BR) / ||horizontal(Xd_BR)||``. One LP per period (length ``T``):

    minimise    d . Xd_k+1         (the point-mass kinetic energy along d, as d . Xd >= 0)
    subject to  d . Xd_k+1 >= 0                        (no reversal)
                d_perp . Xdd_k = 0                     (the COM keeps direction d; paper)
                e_z . Xd_k+1 = 0   (``hold_height``)    (the COM height is held; the
                                    state's vertical velocity is taken as 0, the paper's
                                    negligible one)
                sum_i (O_i - X_k) x f_i + tau_i = 0     (zero rate of angular momentum)
                A_i W_i <= b_i                          (friction, COP, f_max, torsion)

with ``m Xdd_k = sum f_i + m g`` and the closed forms of :mod:`.dynamics`. The COM moves
along the ray ``X_BR + s d``. ``X_bd`` is where that ray leaves the static region (one LP
of :func:`.static_region.ray_extent`; None when the region is unbounded along ``d``).
Verdicts:

* ``"stable"``: a full stop (``d . Xd <= stop_speed``) with the stop point in the static
  region: no support change;
* ``"support_change"``: the COM passes X_bd before stopping, an LP is infeasible (the
  contacts cannot keep the motion along d), or no stop within ``max_time_s``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.simple_model._qp import solve_lp
from pushrec_cosim.simple_model.contact import ContactSurface, stacked_constraints
from pushrec_cosim.simple_model.dynamics import GRAVITY_WORLD, period_maps, step
from pushrec_cosim.simple_model.static_region import ray_extent, static_feasible


@dataclass(frozen=True)
class FallIndicatorConfig:
    """Parameters of the fall indicator.

    Attributes:
        period_s: LP period T, s.
        max_time_s: horizon after which a non-stopped COM counts as a fall, s.
        stop_speed_m_s: speed along d under which the COM has stopped, m/s.
        hold_height: hold the COM height (else the vertical acceleration is free).
    """

    period_s: float = 0.02
    max_time_s: float = 3.0
    stop_speed_m_s: float = 1e-5
    hold_height: bool = True


@dataclass(frozen=True)
class FallIndicatorResult:
    """Outcome of :func:`solve_fall_indicator`.

    Attributes:
        status: ``"stable"`` or ``"support_change"``.
        reason: ``"stopped_inside"``, ``"passed_X_bd"``, ``"lp_infeasible"``,
            ``"stopped_outside"`` or ``"no_stop"``.
        support_change: True when a support change is needed.
        direction: (3,) unit horizontal d.
        times_s: (K+1,) times from t_BR, s.
        com_world: (K+1, 3) predicted COM positions, m.
        com_vel_world: (K+1, 3) predicted COM velocities, m/s.
        X_bd: (3,) where the ray leaves the static region (at the COM height), or None.
        stop_point: (3,) COM at the full stop, or None.
        solve_time: wall time, s.
    """

    status: str
    reason: str
    support_change: bool
    direction: np.ndarray
    times_s: np.ndarray
    com_world: np.ndarray
    com_vel_world: np.ndarray
    X_bd: np.ndarray | None
    stop_point: np.ndarray | None
    solve_time: float
    wrenches: list = field(default_factory=list, repr=False)


def build_period_lp(contacts: Sequence[ContactSurface], mass_kg: float, com: np.ndarray,
                    com_vel: np.ndarray, d: np.ndarray, period_s: float, hold_height: bool):
    """LP data (c, A_eq, b_eq, A_ub, b_ub) over the scaled wrench w = W / (m g0)."""
    mg = mass_kg * GRAVITY_MPS2
    maps = period_maps(np.array([c.origin_world for c in contacts]), com)
    F = maps.force_sum * mg  # sum f in N for scaled w
    acc0 = GRAVITY_WORLD
    dp = np.array([-d[1], d[0], 0.0])
    eq = [maps.moment * mg, (dp @ F)[None, :] / mass_kg]
    rhs = [np.zeros(3), np.array([-dp @ acc0])]
    if hold_height:
        eq.append(F[2][None, :] / mass_kg)
        rhs.append(np.array([-com_vel[2] / period_s - acc0[2]]))
    a_c, b_c = stacked_constraints(contacts, mg)
    ub, ubr = [a_c], [b_c]
    # d . (v + T acc) >= 0  ->  -T d.F w / m <= d.v + T d.g
    ub.append(-(period_s / mass_kg) * (d @ F)[None, :])
    ubr.append(np.array([d @ com_vel + period_s * (d @ acc0)]))
    cost = (d @ F) / mass_kg
    return cost, np.vstack(eq), np.concatenate(rhs), np.vstack(ub), np.concatenate(ubr), F


def solve_fall_indicator(contacts: Sequence[ContactSurface], mass_kg: float,
                         com_world: np.ndarray, com_vel_world: np.ndarray,
                         config: FallIndicatorConfig = FallIndicatorConfig()
                         ) -> FallIndicatorResult:
    """Run the fall indicator from the state at t_BR (see the module docstring)."""
    t0 = time.perf_counter()
    if not contacts:
        raise PlannerInfeasible("no contacts given to the fall indicator (give at least one "
                                "contact surface, e.g. contact.table1_contacts())",
                                reason="no_contacts")
    x = np.asarray(com_world, float).copy()
    v = np.asarray(com_vel_world, float).copy()
    if config.hold_height:
        # the paper's perturbed state has a negligible vertical velocity (Section II-A); a
        # measured one (re-planning) is not cancelled in one period at the contacts' f_max
        v[2] = 0.0
    vh = np.array([v[0], v[1], 0.0])
    speed = float(np.linalg.norm(vh))
    T = config.period_s
    if speed <= config.stop_speed_m_s:
        ok = static_feasible(contacts, mass_kg, x[:2])
        return FallIndicatorResult(
            "stable" if ok else "support_change", "stopped_inside" if ok else "stopped_outside",
            not ok, np.zeros(3), np.zeros(1), x[None], v[None], None, x if ok else None,
            time.perf_counter() - t0)
    d = vh / speed
    ext = ray_extent(contacts, mass_kg, x[:2], d[:2])
    s_bd = None if ext is None else ext[1]
    # an infinite s_bd: the region is unbounded along d (no X_bd; the COM never passes it)
    x_bd = None if s_bd is None or not np.isfinite(s_bd) else \
        np.array([x[0] + s_bd * d[0], x[1] + s_bd * d[1], x[2]])
    xs, vs, ts, ws = [x.copy()], [v.copy()], [0.0], []
    status, reason, stop = "support_change", "no_stop", None
    n_max = int(np.ceil(config.max_time_s / T))
    x_start = x.copy()
    for k in range(n_max):
        cost, a_eq, b_eq, a_ub, b_ub, F = build_period_lp(contacts, mass_kg, x, v, d, T,
                                                          config.hold_height)
        res = solve_lp(cost, a_eq, b_eq, a_ub, b_ub)
        if not res.ok or res.x is None:
            reason = "lp_infeasible"
            break
        acc = F @ res.x / mass_kg + GRAVITY_WORLD
        x, v = step(x, v, acc, T)
        xs.append(x.copy())
        vs.append(v.copy())
        ts.append((k + 1) * T)
        ws.append(res.x * mass_kg * GRAVITY_MPS2)
        s = float(d @ (x - x_start))
        if s_bd is None or s > s_bd + 1e-9:
            reason = "passed_X_bd"
            break
        if d @ v <= config.stop_speed_m_s:
            inside = ext is not None and ext[0] - 1e-9 <= s <= ext[1] + 1e-9
            status = "stable" if inside else "support_change"
            reason = "stopped_inside" if inside else "stopped_outside"
            stop = x.copy()
            break
    return FallIndicatorResult(status, reason, status != "stable", d, np.array(ts),
                               np.array(xs), np.array(vs), x_bd, stop,
                               time.perf_counter() - t0, ws)
