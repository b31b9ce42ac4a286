"""A stand-in run function: a pushed point mass with a capture-point stepping rule.

**Not the paper's method.** It exists so that the study layer (designs, executors, store,
benchmarks) can be exercised before the closed-loop run (``pushrec_cosim.run:run``) exists:
``PUSHREC_RUN_FN=pushrec_cosim.study.standin:run pushrec study run FILE``.

Model: a linear inverted pendulum (79 kg, COM height 0.86 m) over the paper's two soles
(ankles at x = -/+0.1 m, sole 0.09 x 0.22 m). The centre of pressure (COP) tracks the
instantaneous capture point xi = x + v / omega0 (plus a w_v-weighted gain), clamped to the
support rectangle. The push force acts on the COM from ``onset`` for ``duration``. At t_BR
the capture point is predicted at touch-down t_E; if it is outside the double support, the
``limb`` steps to put its sole under it, at most 0.7 m from the stance ankle. After t_E the
support is the box around both soles. The run falls when the COM leaves the support by
more than 0.4 m or has not stopped at the end. Pure Python floats: deterministic.
Integration at ``plant.time_step``, logging every controller period.
"""

from __future__ import annotations

import math
import time

import pandas as pd

from pushrec_cosim.config.constants import GRAVITY_MPS2, VH_MASS_KG
from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.study.outcome import RunOutcome

COM_HEIGHT_M = 0.86
HALF_WIDTH, HEEL, TOE = 0.045, 0.05, 0.17  # sole, m (model.body_geometry)
MAX_STEP_M = 0.7
ANKLES = {"left_foot": (-0.1, 0.0), "right_foot": (0.1, 0.0)}


def _sole_box(ankle: tuple[float, float]) -> tuple[float, float, float, float]:
    return (ankle[0] - HALF_WIDTH, ankle[0] + HALF_WIDTH, ankle[1] - HEEL, ankle[1] + TOE)


def _union(*boxes: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    return (min(b[0] for b in boxes), max(b[1] for b in boxes),
            min(b[2] for b in boxes), max(b[3] for b in boxes))


def _clamp(p: tuple[float, float], box: tuple[float, float, float, float]):
    return (min(max(p[0], box[0]), box[1]), min(max(p[1], box[2]), box[3]))


def _outside(p: tuple[float, float], box: tuple[float, float, float, float]) -> float:
    c = _clamp(p, box)
    return math.hypot(p[0] - c[0], p[1] - c[1])


def simulate(run: ResolvedRun) -> RunOutcome:
    """Simulate ``run`` (see the module docstring)."""
    t0 = time.perf_counter()
    sc, m, dt = run.scenario, run.method, run.plant.time_step
    w0 = math.sqrt(GRAVITY_MPS2 / COM_HEIGHT_M)
    gain = 1.0 + 0.5 * m.w_v / (m.w_v + m.w_omega)
    feet = dict(ANKLES)
    limb = m.limb if m.limb in feet else "left_foot"
    stance = "right_foot" if limb == "left_foot" else "left_foot"
    support = _union(*(_sole_box(a) for a in feet.values()))
    x, y, vx, vy = 0.0, 0.03, 0.0, 0.0  # standing COM over the soles' middle
    push = sc.push
    t_b, t_br = push.onset + push.duration, push.onset + m.reflex_time
    t_e = None
    step_to: tuple[float, float] | None = None
    after_push = after_push_vel = None
    offline_s = 0.0
    rows = []
    n_total = round(sc.duration / dt)
    log_every = run.plant.steps_per_period
    fallen_reason = None
    stop_time = None
    for i in range(n_total + 1):
        t = i * dt
        xi = (x + vx / w0, y + vy / w0)
        cop = _clamp((xi[0] + (gain - 1.0) * (xi[0] - x), xi[1] + (gain - 1.0) * (xi[1] - y)),
                     support)
        if i % log_every == 0:
            rows.append((t, x, y, COM_HEIGHT_M, vx, vy, cop[0], cop[1], xi[0], xi[1],
                         push.force[0] if push.onset <= t < t_b else 0.0,
                         push.force[1] if push.onset <= t < t_b else 0.0))
        if i == n_total:
            break
        if after_push is None and t >= t_b - 1e-12:
            after_push = [x, y, COM_HEIGHT_M]
            after_push_vel = [vx, vy, 0.0]
        if step_to is None and t_e is None and t >= t_br - 1e-12:
            tp = time.perf_counter()
            if _outside(xi, support) > 0.0:
                stance_box = _sole_box(feet[stance])
                c = _clamp(xi, stance_box)
                grow = math.exp(w0 * m.step_time)
                xe = (c[0] + (xi[0] - c[0]) * grow, c[1] + (xi[1] - c[1]) * grow)
                target = (xe[0], xe[1] - (TOE - HEEL) / 2)
                sx, sy = feet[stance]
                d = math.hypot(target[0] - sx, target[1] - sy)
                if d > MAX_STEP_M:
                    s = MAX_STEP_M / d
                    target = (sx + (target[0] - sx) * s, sy + (target[1] - sy) * s)
                step_to = (round(target[0], 12), round(target[1], 12))
                t_e = t_br + m.step_time
                support = stance_box
            offline_s = time.perf_counter() - tp
        if t_e is not None and step_to is not None and feet[limb] != step_to and t >= t_e - 1e-12:
            feet[limb] = step_to
            support = _union(_sole_box(feet[stance]), _sole_box(step_to))
        fx = push.force[0] if push.onset <= t < t_b else 0.0
        fy = push.force[1] if push.onset <= t < t_b else 0.0
        ax = w0 * w0 * (x - cop[0]) + fx / VH_MASS_KG
        ay = w0 * w0 * (y - cop[1]) + fy / VH_MASS_KG
        vx, vy = vx + ax * dt, vy + ay * dt
        x, y = x + vx * dt, y + vy * dt
        if _outside((x, y), support) > 0.4:
            fallen_reason = "com_left_support"
            break
        speed = math.hypot(vx, vy)
        if speed < 0.01 and stop_time is None and t > t_b:
            stop_time = t
        elif speed >= 0.01:
            stop_time = None
    if fallen_reason is None and math.hypot(vx, vy) >= 0.05:
        fallen_reason = "not_stopped"
    wall = time.perf_counter() - t0
    touchdown = [step_to[0], step_to[1], 0.0] if step_to else None
    summary = {
        "recovered": fallen_reason is None,
        "outcome": "recovered" if fallen_reason is None
        else "not_stopped" if fallen_reason == "not_stopped" else "fell",
        "fall_reason": fallen_reason,
        "support_change": step_to is not None, "limb": limb if step_to else None,
        "P": touchdown, "touchdown_position": touchdown if t_e is not None and
        (fallen_reason is None or t >= t_e) else None,
        "com_after_push": after_push, "com_vel_after_push": after_push_vel,
        "t_BR": t_br, "t_E": t_e, "final_com": [x, y, COM_HEIGHT_M],
        "time_to_stop_s": None if fallen_reason or stop_time is None else stop_time - t_b,
        "offline_time_s": offline_s, "wall_time_s": wall,
        "real_time_factor": sc.duration / wall if wall > 0 else None, "mass_kg": VH_MASS_KG,
    }
    columns = ["t [s]", "com.x [m]", "com.y [m]", "com.z [m]", "com_vel.x [m/s]",
               "com_vel.y [m/s]", "cop.x [m]", "cop.y [m]", "capture.x [m]", "capture.y [m]",
               "push.x [N]", "push.y [N]"]
    return RunOutcome(summary, pd.DataFrame(rows, columns=columns))


def run(run: ResolvedRun) -> RunOutcome:
    """The stand-in run function (``pushrec_cosim.study.standin:run``)."""
    return simulate(run)


def run_busy(run: ResolvedRun) -> RunOutcome:
    """The stand-in plus a fixed amount of deterministic CPU work (about 0.3 s).

    Benchmarks then measure scaling on a cost closer to a real run than executor overhead.
    """
    t0 = time.perf_counter()
    acc = 0
    for i in range(3_000_000):
        acc = (acc + i * i) % 1_000_003
    out = simulate(run)
    out.extra["busy_checksum"] = acc
    wall = time.perf_counter() - t0  # the whole run function, busy work included
    out.summary.update(wall_time_s=wall, real_time_factor=run.scenario.duration / wall)
    return out
