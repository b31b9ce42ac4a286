# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/controller.md: the largest joint speed |v_6..v_44| (rad/s) of every stored run under
DIR/*/runs/ (a results folder of `pushrec check` or `pushrec study run`).
Run: PYTHONPATH=. python docs/measure/peak_joint_speed.py [DIR]  (default results/)."""
import json, glob, sys
import pushrec_cosim.study  # noqa: F401  (import order)
import numpy as np, pyarrow.parquet as pq
from pushrec_cosim.model.pinocchio_model import load_pinocchio
model, _ = load_pinocchio()
names = []
for j in model.joints[1:]:
    pass
# velocity index -> joint name
vname = {}
for jid in range(2, model.njoints):
    vname[model.joints[jid].idx_v] = model.names[jid]
root = sys.argv[1] if len(sys.argv) > 1 else "results"
for f in sorted(glob.glob(f"{root}/*/runs/*.parquet")):
    t = pq.read_table(f); m = json.loads(t.schema.metadata[b'pushrec.run']); s = m['summary']
    df = t.to_pandas()
    cols = [f"v_{i}" for i in range(6, model.nv)]
    V = df[cols].abs()
    mx = V.max(); c = mx.idxmax(); i = int(c[2:])
    top = mx.sort_values(ascending=False).head(4)
    try:
        tm = json.load(open(f.replace(".parquet", ".timing.json")))
    except Exception:
        tm = {}
    print(f.split('/')[-3], "rec", s['recovered'], "stop", s['time_to_stop_s'], s['fall_reason'],
          "| peak", round(mx.max(), 1), "rad/s", vname[i], "t=", round(float(df['t'][V[c].idxmax()]), 3),
          "| next", [(vname[int(k[2:])], round(v, 1)) for k, v in top.items()][1:],
          "| n>15:", int((V > 15).any(axis=1).sum()), "samples", "| timing", {k: round(v, 3) for k, v in tm.items()})
