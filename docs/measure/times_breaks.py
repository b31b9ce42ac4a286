# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md: the timings sweep's reflex-rule breaks, from a stored results folder.

Run: PYTHONPATH=. python docs/measure/times_breaks.py RESULTS_DIR
     (RESULTS_DIR: `pushrec study run studies/sweeps/times.toml --out RESULTS_DIR`)

A break: at the same step and post-step times a shorter reflex time does not recover and a
longer one does. For each run of a break, from the stored time series: the outcome and why,
P, and after the touch-down (the stepping sole's first reported contact): how far the
stepping sole slides down its surface (largest drop of its centre's height, m), the stepping
hip's flexion and knee angle 0.3 s after touch-down (rad), the rear ankle's flexion then,
and the joints at a position limit (within 0.02 rad) then.
"""
import sys

import numpy as np
import pandas as pd
import pinocchio as pin

from pushrec_cosim.model.pinocchio_model import load_pinocchio


def breaks(d):
    out = []
    for (s, p), g in d.groupby(["method.step_time", "method.post_step_time"]):
        runs = sorted(zip(g["method.reflex_time"], g.outcome, g.key))
        for i, (t1, o1, k1) in enumerate(runs):
            out += [(s, p, k1, k2) for t2, o2, k2 in runs[i + 1:]
                    if o1 != "recovered" and o2 == "recovered"]
    return out


def describe(root, row, model, data):
    ts = pd.read_parquet(f"{root}/runs/{row.key}.parquet")
    limb = row.limb
    side = limb.split("_")[0]
    rear = "left" if side == "right" else "right"
    qcols = [c for c in ts.columns if c.startswith("q.")]
    touch = np.flatnonzero((ts[f"contact.{limb} [-]"].to_numpy() > 0.5)
                           & (ts["t [s]"].to_numpy() > row.t_BR + 0.02))
    if not len(touch):
        return "no touch-down"
    i0 = int(touch[0])
    fid = model.getFrameId(f"{side}_sole")
    z = []
    for i in range(i0, len(ts)):
        pin.framesForwardKinematics(model, data, ts.iloc[i][qcols].to_numpy(float))
        z.append(data.oMf[fid].translation[2])
    slide = float(z[0] - min(z))
    j = min(i0 + 30, len(ts) - 1)
    r = ts.iloc[j]
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    names = [model.names[k] for k in range(2, model.njoints)]
    at = [n for k, n in enumerate(names)
          if not lo[k] + 0.02 < r[f"q.{n} [rad]"] < hi[k] - 0.02]
    return (f"touch-down {ts['t [s]'].iloc[i0]:.2f} s, slide down {slide:.3f} m; at "
            f"{r['t [s]']:.2f} s {side} hip flexion {r[f'q.{side}_hip_flexion [rad]']:+.2f}, knee "
            f"{r[f'q.{side}_knee [rad]']:+.2f}, {rear} ankle flexion "
            f"{r[f'q.{rear}_ankle_flexion [rad]']:+.2f}; {len(at)} joints at a limit")


def main(root):
    d = pd.read_parquet(f"{root}/results.parquet").set_index("key", drop=False)
    model, data = load_pinocchio()
    found = breaks(d)
    print(f"{root}: {int((d.outcome == 'recovered').sum())} of {len(d)} recover, "
          f"{len(found)} reflex-rule breaks")
    for s, p, k1, k2 in found:
        print(f"step {s} s, post-step {p} s:")
        for k in (k1, k2):
            row = d.loc[k]
            why = row.fall_reason or f"stop {row.time_to_stop_s:.2f} s"
            print(f"  reflex {row['method.reflex_time']} s: {row.outcome} ({why}), {row.limb}, "
                  f"P {np.round(row.P, 3).tolist()}; {describe(root, row, model, data)}")


if __name__ == "__main__":
    main(sys.argv[1])
