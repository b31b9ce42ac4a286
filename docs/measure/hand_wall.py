# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/planner.md (hand contacts): the acceptance figures of a hand brace on a wall.

usage: PYTHONPATH=. python docs/measure/hand_wall.py [STUDY.toml]   (default
       studies/hands/wall_push.toml: its base run, env3, 50 N s to the right)

Runs the study's base run once in process, the plant measuring at every control period
its smallest self-distance (PyBulletPlant.min_self_distance), and prints: the outcome, the
limb, the hand's touch-down and whether it stays in contact to the end, its normal force
(along the wall normal) and friction use |f_t| / f_n (mean, max over the contact; the
wall's mu and the controller's pyramid, mu times the friction fraction), the peak
normal force against the hand's f_max, the smallest self-distance, and the palm's
largest approach speed along the wall normal over the three control periods before the
reported touch-down (the palm frame's origin, from the controller's dynamics; the plant
reports a touch up to a period after the impact).
"""
import json, sys

import numpy as np

import pushrec_cosim.plant.pybullet_plant as pp
from pushrec_cosim.model.hand import HAND_F_MAX_BODY_WEIGHT_FRACTION
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

record = {"d": np.inf}


class Measuring(pp.PyBulletPlant):
    def observe(self):
        obs = super().observe()
        d, a, b = self.min_self_distance()
        if d < record["d"]:
            record.update(d=d, pair=f"{a}/{b}", t=obs.time_s)
        return obs


pp.PyBulletPlant = Measuring   # the plant factory imports it from there at each run

import pushrec_cosim.wbc.controller as wc

palm_velocity: dict[float, np.ndarray] = {}
_step = wc.WholeBodyController.step


def step(self, t, q, v, in_contact):
    out = _step(self, t, q, v, in_contact)
    fs = out.terms.frames.get("right_palm")
    if fs is not None:
        palm_velocity[round(float(t), 3)] = fs.twist_world[:3].copy()
    return out


wc.WholeBodyController.step = step

path = sys.argv[1] if len(sys.argv) > 1 else "studies/hands/wall_push.toml"
run = load_study(path).base_run()
res = run_recovery(run)
s, frame = res.summary, res.timeseries
limb = s["limb"]
out = {k: s[k] for k in ("recovered", "fall_reason", "limb", "P", "time_to_stop_s")}
if limb and limb.endswith("hand"):
    env = run.environment()
    wall = env.patch("wall.front")
    n = np.asarray(wall.normal_world, float)
    t = frame["t [s]"].to_numpy()
    on = frame[C.contact(limb)].to_numpy() > 0.5
    f = frame[C.wrench(limb)[:3]].to_numpy()
    after = t > s["t_BR"]
    first = int(np.argmax(on & after))
    held = on[first:]
    fn = f[first:] @ n
    ft = np.linalg.norm(f[first:] - fn[:, None] * n, axis=1)
    loaded = fn > 1.0
    use = ft[loaded] / fn[loaded]
    mg = 79.0 * 9.81
    before = [palm_velocity[k] for k in (round(float(t[first - i]), 3) for i in (1, 2, 3))
              if k in palm_velocity]
    out.update({
        "touch_down_s": round(float(t[first]), 3),
        "palm_approach_speed_m_s": (
            round(max(float(-(b @ n)) for b in before), 3) if before else None),
        "in_contact_to_the_end": bool(held.all()),
        "periods_out_of_contact_after_touch_down": int((~held).sum()),
        "normal_force_N_mean_max": [round(float(fn.mean()), 1), round(float(fn.max()), 1)],
        "hand_f_max_N": round(HAND_F_MAX_BODY_WEIGHT_FRACTION * mg, 1),
        "friction_use_mean_max": [round(float(use.mean()), 3), round(float(use.max()), 3)],
        "wall_mu": wall.mu,
        "controller_mu": round(wall.mu * run.method.controller.friction_fraction, 3),
    })
out["min_self_distance_m"] = round(float(record["d"]), 4)
out["min_self_distance_pair"] = record.get("pair")
out["min_self_distance_t_s"] = record.get("t")
print(json.dumps(out, indent=1))
