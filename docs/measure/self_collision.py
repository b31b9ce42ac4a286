# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/model.md: self-collision of the VH, as measured.

usage: PYTHONPATH=. python docs/measure/self_collision.py distance STUDY.toml [...] [--off]
           every run of the studies in process; per run the outcome, P, and the smallest
           distance between non-adjacent collision shapes over the run (the plant's
           min_self_distance at every control period) with its links and time;
           --off: with the plant's self-collision off (the shapes pass through each other,
           the distance is still measured); --baseline: also without the planner's
           swing-leg rule and the swing path around the stance leg (the tree before them,
           but for the arms' rest abduction)
       PYTHONPATH=. python docs/measure/self_collision.py cost [REPEATS]
           wall time of Table III in process with self-collision on and off, interleaved,
           and the cost of the per-observe self-contact query

The plant factory (pushrec_cosim.plant.factory) builds pushrec_cosim.plant.pybullet_plant.PyBulletPlant;
the script replaces that class by a measuring subclass.
"""
import json, sys, time
import numpy as np

import pushrec_cosim.plant.pybullet_plant as loop  # the plant factory builds this class
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant, pb

LEG = ("thigh", "shank", "sole")
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study


def tracking_plant(self_collision: bool, record: dict):
    class Tracking(PyBulletPlant):
        def __init__(self, *a, **k):
            k["self_collision"] = self_collision
            super().__init__(*a, **k)

        def observe(self):
            obs = super().observe()
            d, a, b = self.min_self_distance()
            if d < record["d"]:
                record.update(d=d, pair=f"{a}/{b}", t=obs.time_s)
            legs = [(x, y) for x, y in self.self_collision_pairs
                    if all(any(k in self.link_names[i] for k in LEG) for i in (x, y))]
            for x, y in legs:
                for cp in pb.getClosestPoints(self.body, self.body, 1.0, linkIndexA=x,
                                              linkIndexB=y, physicsClientId=self._cid):
                    if cp[8] < record["legs_d"]:
                        record.update(legs_d=cp[8], legs_t=obs.time_s, legs_pair=(
                            f"{self.link_names[x]}/{self.link_names[y]}"))
            return obs
    return Tracking


def distance(paths, off=False):
    rows = []
    for path in paths:
        study = load_study(path)
        for i, run in enumerate(study.runs()):
            rec = {"d": np.inf, "pair": None, "t": None, "legs_d": np.inf, "legs_pair": None,
                   "legs_t": None}
            loop.PyBulletPlant = tracking_plant(not off, rec)
            res = run_recovery(run)
            s = res.summary
            row = {"study": path, "run": i, "impulse_Ns": round(run.scenario.push.magnitude
                                                                * run.scenario.push.duration, 3),
                   "direction_deg": run.scenario.push.direction_deg,
                   "recovered": s["recovered"], "fall_reason": s["fall_reason"],
                   "P": None if s.get("P") is None else [round(x, 3) for x in s["P"]],
                   "min_distance_mm": round(1e3 * rec["d"], 1), "pair": rec["pair"],
                   "at_s": rec["t"], "legs_min_distance_mm": round(1e3 * rec["legs_d"], 1),
                   "legs_pair": rec["legs_pair"], "legs_at_s": rec["legs_t"]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    loop.PyBulletPlant = PyBulletPlant
    return rows


def cost(repeats=5):
    run = load_study("studies/paper/table3.toml").base_run()
    out = {}
    for flag in (True, False):   # warm-ups
        loop.PyBulletPlant = tracking_off(flag)
        run_recovery(run)
    times = {True: [], False: []}
    for _ in range(repeats):
        for flag in (True, False):
            loop.PyBulletPlant = tracking_off(flag)
            t0 = time.perf_counter()
            res = run_recovery(run)
            times[flag].append(time.perf_counter() - t0)
            out[flag] = res
    loop.PyBulletPlant = PyBulletPlant
    sim = float(out[True].timeseries["t [s]"].iloc[-1])
    for flag in (True, False):
        m = float(np.median(times[flag]))
        print(json.dumps({"self_collision": flag, "median_s": m,
                          "p90_s": float(np.quantile(times[flag], 0.9)), "n": repeats,
                          "simulated_s": sim, "real_time_factor": sim / m,
                          "recovered": out[flag].summary["recovered"]}))
    from pushrec_cosim.model.environment import load_environment
    with PyBulletPlant(load_environment("env1")) as p:
        for name, f in (("self_contacts", p.self_contacts), ("min_self_distance",
                                                            p.min_self_distance)):
            n = 2000 if name == "self_contacts" else 200
            t0 = time.perf_counter()
            for _ in range(n):
                f()
            print(json.dumps({"name": name, "per_call_us": 1e6 * (time.perf_counter() - t0) / n}))


def tracking_off(flag):
    class P(PyBulletPlant):
        def __init__(self, *a, **k):
            k["self_collision"] = flag
            super().__init__(*a, **k)
    return P


def baseline():
    import dataclasses
    import pushrec_cosim.recovery.offline as offline
    import pushrec_cosim.wbc.controller as controller
    from pushrec_cosim.simple_model.support_change import default_limb

    offline.default_limb = lambda *a, **k: dataclasses.replace(default_limb(*a, **k),
                                                               swing_leg_clearance_m=None)
    controller.around_stance = lambda traj, keep_out: traj


if __name__ == "__main__":
    if sys.argv[1] == "distance":
        args = [a for a in sys.argv[2:] if not a.startswith("--")]
        if "--baseline" in sys.argv:
            baseline()
        distance(args, off="--off" in sys.argv or "--baseline" in sys.argv)
    else:
        cost(int(sys.argv[2]) if len(sys.argv) > 2 else 5)
