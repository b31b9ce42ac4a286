"""Run functions for the report and check tests (``PUSHREC_RUN_FN=report.runfns:NAME``).

``paper_values`` returns a summary that hits the paper's published values (Tables III-V,
chosen by the push force) and a time series shaped like the closed loop's (``t``,
``q_*``, COM, energies, sole forces, torques), with the real planner's decision at t_BR, so
that every report section has data without depending on the closed loop's quality.
``always_infeasible`` records every run as failed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.study.outcome import RunOutcome

#: Push force -> (com_after_push, com_vel_after_push, P), the paper's Tables III, IV, V.
PAPER = {(0.0, 600.0, 0.0): ([0.0, 0.11, 0.86], [0.01, 0.83, 0.0], [-0.17, 0.73, 0.13]),
         (0.0, -400.0, 0.0): ([0.0, 0.01, 0.86], [0.01, -0.58, 0.02], [-0.14, -0.44, 0.0]),
         (-300.0, 400.0, 0.0): ([-0.02, 0.08, 0.86], [-0.32, 0.49, 0.06], [-0.44, 0.29, 0.0])}


def paper_values(run):
    from pushrec_cosim.model.vh import build_vh
    from pushrec_cosim.simple_model.api import plan

    force = tuple(float(f) for f in run.scenario.push.force)
    com, vel, P = PAPER[force]
    vh = build_vh()
    p = plan(run.environment(), np.array(com), np.array(vel))
    rec = {"t_s": 0.1, "limb": "left_foot", "infeasible_reason": None, **p.to_json(),
           "t_offset_s": 0.0}
    rec.pop("timings", None)
    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    n = len(t)
    q0 = np.concatenate([vh.standing_base_position_m, vh.standing_base_quaternion_xyzw,
                         np.zeros(len(vh.joint_names))])
    cols = {"t": t}
    for i, x in enumerate(q0):
        cols[f"q_{i}"] = np.full(n, x)
    decay = np.exp(-3.0 * np.clip(t - 0.1, 0.0, None))
    for i, ax in enumerate("xyz"):
        cols[f"com_{ax}"] = com[i] + (P[i] - com[i]) * 0.5 * (1 - decay) if ax != "z" \
            else np.full(n, com[2])
        cols[f"com_v{ax}"] = vel[i] * decay
    cols["e_kcom"] = 0.5 * 79.0 * (np.linalg.norm(vel) * decay) ** 2
    cols["e_kint"] = 0.1 * cols["e_kcom"]
    for limb in ("left_foot", "right_foot"):
        cols[f"{limb}_fz"] = np.full(n, 387.0)
        cols[f"{limb}_contact"] = np.ones(n)
    for i in range(len(vh.joint_names)):
        cols[f"tau_{i}"] = np.sin(t + i) * 10.0
    summary = {"recovered": True, "fall_reason": None, "support_change": True,
               "limb": "left_foot", "P": P, "touchdown_position": P, "com_after_push": com,
               "com_vel_after_push": vel, "t_BR": 0.1, "t_E": 0.3,
               "final_com": [P[0] / 2, P[1] / 2, 0.86], "time_to_stop_s": 0.9,
               "offline_time_s": 0.01, "wall_time_s": 0.1, "real_time_factor": 10.0,
               "plans": [rec]}
    return RunOutcome(summary, pd.DataFrame(cols))


def always_infeasible(run):
    raise PlannerInfeasible("no stabilising foot position on the reachable patches (test)",
                            reason="no_feasible_P")
