# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/controller.md, docs/deviations.md: one-at-a-time variants of the shipped controller
configuration on the paper studies or their robustness designs, in process (the in-process
loop gives the same time series as the FMUs).

usage: PYTHONPATH=. python docs/measure/ablate.py VARIANT SET [WORKERS]
       SET = paper (3 runs: studies/paper/table{3,4,5}) | robust (15 runs:
       studies/robustness/table{3,4,5}) | pelvis; results in $PUSHREC_MEASURE_OUT
       (default /tmp/pushrec-measure)/VARIANT_SET.json

The controller settings are not study keys on this tree, so the variants patch the
controller parameters the recovery units build (a measurement script written against the
tree of its commit; the names it patches move with the step-protocol refactor).
"""
import dataclasses, json, os, sys, time
import numpy as np
from multiprocessing import Pool

VARIANTS = {
    "shipped": {},
    "friction_1.0": {"friction_fraction": 1.0},
    "friction_0.5": {"friction_fraction": 0.5},
    "friction_0.8": {"friction_fraction": 0.8},
    "cop_0": {"cop_margin_m": 0.0},
    "cop_0.01": {"cop_margin_m": 0.01},
    "cop_0.03": {"cop_margin_m": 0.03},
    "fmin_0": {"min_normal_force_N": 0.0},
    "fmin_30": {"min_normal_force_N": 30.0},
    "fmin_150": {"min_normal_force_N": 150.0},
    "kc_0": {"contact_velocity_gain": 0.0},
    "kc_20": {"contact_velocity_gain": 20.0},
    "hE_period": {"energy_horizon_s": None},
    "hE_0.03": {"energy_horizon_s": 0.03},
    "regf_1e-10": {"reg_force": 1e-10},
    "no_damper": "damper",
    "hard_limits": "hard",
    "barrier_on": "barrier",
    "no_relax": "norelax",
}

def patch(name):
    import pushrec_cosim.study  # noqa: import order (config.run <-> study cycle on main)
    import pushrec_cosim.recovery.units as units
    v = VARIANTS[name]
    if isinstance(v, dict) and v:
        orig = units.controller_params
        units.controller_params = lambda run: dataclasses.replace(orig(run), **v)
    elif v == "damper":
        units.VELOCITY_LIMIT_RAD_S = np.inf
    elif v in ("hard", "barrier"):
        JL = units.JointLimits
        extra = {"slack_weight": 0.0} if v == "hard" else {"braking_accel": None}
        units.JointLimits = lambda *a, **k: JL(*a, **{**k, **extra})
    elif v == "norelax":
        import pushrec_cosim.wbc.controller as c
        from pushrec_cosim.errors import ControllerQPFailed
        def refuse(*a, **k):
            raise ControllerQPFailed("relaxed QP disabled (measurement)")
        c.build_relaxed_qp = refuse

def one(args):
    name, path, i = args
    patch(name)
    import pushrec_cosim.study  # noqa (import order)
    from pushrec_cosim.study import load_study
    from pushrec_cosim.recovery import run_recovery
    run = load_study(path).runs()[i]
    t0 = time.perf_counter()
    try:
        r = run_recovery(run)
        s = r.summary
        ts = r.timeseries
        vcols = [c for c in ts.columns if c.startswith("v_") and int(c[2:]) >= 6]
        peak = float(ts[vcols].abs().max().max()) if vcols else None
        out = {"recovered": s["recovered"], "reason": s["fall_reason"], "stop": s["time_to_stop_s"],
               "P": s["P"], "td": s["touchdown_position"], "peak_v": peak}
    except Exception as e:
        out = {"recovered": False, "reason": f"{type(e).__name__}: {e}"[:160]}
    out.update(variant=name, study=path.split('/')[-1], i=i, com_ahead=run.scenario.initial_com_ahead_m,
               link=run.scenario.push.link, wall=round(time.perf_counter() - t0, 2))
    return out

if __name__ == "__main__":
    name, which = sys.argv[1], sys.argv[2]
    workers = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    if which == "paper":
        jobs = [(name, f"studies/paper/table{t}.toml", 0) for t in (3, 4, 5)]
    elif which == "pelvis":
        jobs = [(name, f"studies/paper/pelvis/table{t}.toml", 0) for t in (3, 4, 5)]
    else:
        jobs = [(name, f"studies/robustness/table{t}.toml", i) for t in (3, 4, 5) for i in range(5)]
    with Pool(workers, maxtasksperchild=1) as p:
        res = p.map(one, jobs)
    n = sum(bool(r["recovered"]) for r in res)
    out = os.environ.get("PUSHREC_MEASURE_OUT", "/tmp/pushrec-measure")
    os.makedirs(out, exist_ok=True)
    with open(f"{out}/{name}_{which}.json", "w") as f:
        json.dump(res, f)
    fails = [(r["study"], r["com_ahead"], (r.get("reason") or "")[:70]) for r in res if not r["recovered"]]
    print(f"{name} {which}: recovered {n} of {len(res)}; fails {fails}")
