"""Run functions for the report and check tests (``PUSHREC_RUN_FN=report.runfns:NAME``).

``stand_in`` returns a summary made by :func:`stand_in_values` (a closed form of the run's
push, independent of the paper's published values: the tests compute the verdicts that
follow from it and the studies' ``[reference]``, or write references a known offset
away) and a time series shaped like the closed loop's (``t [s]``, ``q.*``, ``v.*``, COM, energies,
sole wrenches, torques), with the real planner's decision at t_BR, so that every report section
has data without depending on the closed loop's quality. ``hand_stand_in`` is the same
for a brace on env3's wall: the VH moved right until its right palm lies on the wall, the
hand's force inside the wall's cone from 0.3 s, the real planner's right-hand plan at
t_BR. ``always_infeasible`` records every run as failed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.study.outcome import RunOutcome

#: The stand-in's own model (not the paper's values): a point mass of MASS_KG at
#: COM_HEIGHT_M above the origin takes the push's impulse; the left foot steps from its
#: ankle along that velocity for STEP_AHEAD_S, on the ground.
MASS_KG = 79.0
COM_HEIGHT_M = 0.9
LEFT_ANKLE_M = (-0.1, 0.0, 0.0)
STEP_AHEAD_S = 0.6


def stand_in_values(run) -> dict:
    """The summary values :func:`stand_in` reports for ``run``: ``recovered`` (true),
    ``com_after_push`` (m), ``com_vel_after_push`` (impulse / mass, m/s), ``P`` and
    ``touchdown_position`` (m)."""
    push = run.scenario.push
    vel = np.asarray(push.force, dtype=float) * push.duration / MASS_KG
    com = np.array([0.0, 0.0, COM_HEIGHT_M])
    P = np.asarray(LEFT_ANKLE_M) + vel * STEP_AHEAD_S
    P[2] = 0.0
    return {"recovered": True, "com_after_push": com.tolist(), "com_vel_after_push":
            vel.tolist(), "P": P.tolist(), "touchdown_position": P.tolist()}


def stand_in(run):
    from pushrec_cosim.model.vh import build_vh
    from pushrec_cosim.simple_model.api import plan

    v = stand_in_values(run)
    com, vel, P = v["com_after_push"], v["com_vel_after_push"], v["P"]
    vh = build_vh()
    p = plan(run.environment(), np.array(com), np.array(vel))
    rec = {"t_s": 0.1, "limb": "left_foot", "infeasible_reason": None, **p.to_json(),
           "t_offset_s": 0.0}
    rec.pop("timings", None)
    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    n = len(t)
    q0 = np.concatenate([vh.standing_base_position_m, vh.standing_base_quaternion_xyzw,
                         np.zeros(len(vh.joint_names))])
    cols = {C.T: t}
    for c, x in zip(C.q_names(vh.joint_names), q0, strict=True):
        cols[c] = np.full(n, x)
    for c in C.v_names(vh.joint_names):
        cols[c] = np.zeros(n)
    decay = np.exp(-3.0 * np.clip(t - 0.1, 0.0, None))
    for i, ax in enumerate("xyz"):
        cols[C.COM[i]] = com[i] + (P[i] - com[i]) * 0.5 * (1 - decay) if ax != "z" \
            else np.full(n, com[2])
        cols[C.COM_VEL[i]] = vel[i] * decay
    cols[C.E_KCOM] = 0.5 * 79.0 * (np.linalg.norm(vel) * decay) ** 2
    cols[C.E_KINT] = 0.1 * cols[C.E_KCOM]
    for limb in ("left_foot", "right_foot"):
        for c in C.wrench(limb):
            cols[c] = np.zeros(n)
        cols[C.vec("force", limb)[2]] = np.full(n, 387.0)
        cols[C.contact(limb)] = np.ones(n)
    for i, c in enumerate(C.tau_names(vh.joint_names)):
        cols[c] = np.sin(t + i) * 10.0
    summary = {"fall_reason": None, "support_change": True, "limb": "left_foot", **v,
               "t_BR": 0.1, "t_E": 0.3,
               "final_com": [P[0] / 2, P[1] / 2, com[2]], "time_to_stop_s": 0.9,
               "offline_time_s": 0.01, "wall_time_s": 0.1, "real_time_factor": 10.0,
               "plans": [rec]}
    return RunOutcome(summary, pd.DataFrame(cols))


#: env3's wall face (``wall.front``): x = 0.5 m, normal towards the VH (-x).
WALL_X_M = 0.5
WALL_NORMAL = np.array([-1.0, 0.0, 0.0])
#: The hand stand-in's brace: from HAND_TOUCH_S, a force of HAND_FORCE_N along the wall's
#: normal with a tangential (upward) part of HAND_FRICTION_SHARE x mu of it.
HAND_TOUCH_S = 0.3
HAND_FORCE_N = 200.0
HAND_FRICTION_SHARE = 0.4


def palm_on_wall_frame(t: np.ndarray, hand_force_N: np.ndarray, hand_contact: np.ndarray
                       ) -> pd.DataFrame:
    """A time series of the standing VH moved right until its right palm lies on env3's
    wall face: ``q``, ``v`` (zero), the hands' wrenches (the right one ``hand_force_N``,
    (n, 3) world, contact ``hand_contact``; the left hand never touches)."""
    import pinocchio as pin

    from pushrec_cosim.report.geometry import _vh_model

    vh, model, data = _vh_model()
    q = pin.neutral(model)
    q[:3] = vh.standing_base_position_m
    q[3:7] = vh.standing_base_quaternion_xyzw
    pin.framesForwardKinematics(model, data, q)
    q[0] += WALL_X_M - data.oMf[model.getFrameId("right_palm")].translation[0]
    n = len(t)
    cols = {C.T: np.asarray(t, float)}
    cols.update({c: np.full(n, x) for c, x in zip(C.q_names(vh.joint_names), q, strict=True)})
    cols.update({c: np.zeros(n) for c in C.v_names(vh.joint_names)})
    for hand in ("left_hand", "right_hand"):
        cols.update({c: np.zeros(n) for c in C.wrench(hand)})
    for i, c in enumerate(C.vec("force", "right_hand")):
        cols[c] = hand_force_N[:, i]
    cols[C.contact("right_hand")] = np.asarray(hand_contact, float)
    cols[C.contact("left_hand")] = np.zeros(n)
    return pd.DataFrame(cols)


def hand_stand_in(run):
    from pushrec_cosim.simple_model.api import plan

    env = run.environment()
    mu = next(p.mu for p in env.contact_patches() if p.name == "wall.front")
    vel = np.asarray(run.scenario.push.force, float) * run.scenario.push.duration / MASS_KG
    com = np.array([0.0, 0.0, COM_HEIGHT_M])
    p = plan(env, com, vel, limb="right_hand")
    rec = {"t_s": 0.1, "infeasible_reason": None, **p.to_json(), "t_offset_s": 0.0}
    rec.pop("timings", None)
    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    on = t >= HAND_TOUCH_S
    f = np.zeros((len(t), 3))
    f[on] = HAND_FORCE_N * WALL_NORMAL + [0.0, 0.0, HAND_FRICTION_SHARE * mu * HAND_FORCE_N]
    ts = palm_on_wall_frame(t, f, on)
    com_t = ts[C.T].to_numpy() * 0.0
    for i in range(3):
        ts[C.COM[i]] = com[i] + com_t
        ts[C.COM_VEL[i]] = vel[i] * np.exp(-3.0 * t)
    for limb in ("left_foot", "right_foot"):
        for c in C.wrench(limb):
            ts[c] = np.zeros(len(t))
        ts[C.vec("force", limb)[2]] = np.full(len(t), 387.0)
        ts[C.contact(limb)] = np.ones(len(t))
    summary = {"fall_reason": None, "support_change": True, "limb": "right_hand",
               "recovered": True, "P": p.P.tolist(), "touchdown_position": p.P.tolist(),
               "com_after_push": com.tolist(), "com_vel_after_push": vel.tolist(),
               "t_BR": 0.1, "t_E": HAND_TOUCH_S, "final_com": com.tolist(),
               "time_to_stop_s": 0.9, "offline_time_s": 0.01, "wall_time_s": 0.1,
               "real_time_factor": 10.0, "plans": [rec]}
    return RunOutcome(summary, ts)


def always_infeasible(run):
    raise PlannerInfeasible("no stabilising foot position on the reachable patches (test)",
                            reason="no_feasible_P")
