# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/controller.md: the largest joint speed |v.<joint>| (rad/s) of every stored run under
DIR/*/runs/ (a results folder of `pushrec check` or `pushrec study run`).
Run: PYTHONPATH=. python docs/measure/peak_joint_speed.py [DIR]  (default results/)."""
import json, glob, sys
import pushrec_cosim.study  # noqa: F401  (import order)
import numpy as np, pyarrow.parquet as pq
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery import columns as C
vh = build_vh()
cols = C.v_names(vh.joint_names)[6:]          # the joint rates, "v.<joint> [rad/s]"
root = sys.argv[1] if len(sys.argv) > 1 else "results"
for f in sorted(glob.glob(f"{root}/*/runs/*.parquet")):
    t = pq.read_table(f); m = json.loads(t.schema.metadata[b'pushrec.run']); s = m['summary']
    df = C.upgrade_legacy(t.to_pandas(), vh.joint_names)   # format 3 files too
    V = df[cols].abs()
    mx = V.max(); c = mx.idxmax()
    top = mx.sort_values(ascending=False).head(4)
    jname = lambda col: C.split(col)[0].removeprefix("v.")
    try:
        tm = json.load(open(f.replace(".parquet", ".timing.json")))
    except Exception:
        tm = {}
    print(f.split('/')[-3], "rec", s['recovered'], "stop", s['time_to_stop_s'], s['fall_reason'],
          "| peak", round(mx.max(), 1), "rad/s", jname(c), "t=", round(float(df[C.T][V[c].idxmax()]), 3),
          "| next", [(jname(k), round(v, 1)) for k, v in top.items()][1:],
          "| n>15:", int((V > 15).any(axis=1).sum()), "samples", "| timing", {k: round(v, 3) for k, v in tm.items()})
