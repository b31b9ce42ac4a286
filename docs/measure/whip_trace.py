# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md: re-run one run of a stored study and print, at every 1 ms physics step
of the control periods that start in [T0, T1], the fastest joint, the largest one-step change of a joint rate and the VH's
self-contacts (link pairs, summed normal force N): what made a joint whip between two
control steps.

Run: PYTHONPATH=. python docs/measure/whip_trace.py RESULTS_DIR KEY T0 T1
     (KEY: a run's key, see `pushrec study status DIR --json`; the run is found again by its
     push in the folder's study.toml, so results of an older tree do too)
"""
import sys
import numpy as np
import pandas as pd
import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.study import load_study
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.factory import plant_for_run
from _trace import fastest_and_jump, self_contacts, traced_run

root, key, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
row = pd.read_parquet(f"{root}/results.parquet").set_index("key").loc[key]
push = ("scenario.push.link", "scenario.push.direction_deg", "scenario.push.magnitude")
run = next(r for r in load_study(f"{root}/study.toml").runs()
           if (r.scenario.push.link, r.scenario.push.direction_deg, r.scenario.push.magnitude)
           == tuple(row[c] for c in push))
vh = build_vh()
names = vh.joint_names
plant = plant_for_run(run, vh)


def each(plant, v0, o):
    j, k, dv = fastest_and_jump(v0, o.v)
    pairs = self_contacts(plant)
    print(f"{o.time_s:.3f} s  fastest {names[j]} {o.v[6 + j]:+.1f} rad/s  "
          f"jump {names[k]} {dv[k]:+.1f} rad/s  self-contacts "
          f"{ {p: round(f) for p, f in pairs.items() if f > 1.0} }")


traced_run(run, plant, t0, t1, each)
