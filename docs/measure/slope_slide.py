# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md (Session 10): how far the stepping sole slides down the slope.

Run: PYTHONPATH=. python docs/measure/slope_slide.py RESULTS_DIR [RESULTS_DIR ...]
     (RESULTS_DIR: `pushrec study run studies/sweeps/times.toml --out RESULTS_DIR`)

Per run, from the stored time series (every 5th logged sample), after
the stepping sole's first reported contact: the largest displacement of its frame down the
30° slope (along -(0, cos 30°, sin 30°)) from where it touched down, m. Prints the median,
the maximum and how many runs slide more than 5 cm.
"""
import sys

import numpy as np
import pandas as pd
import pinocchio as pin

from pushrec_cosim.model.pinocchio_model import load_pinocchio

UP = np.array([0.0, np.cos(np.radians(30.0)), np.sin(np.radians(30.0))])


def slide(root, row, model, data):
    ts = pd.read_parquet(f"{root}/runs/{row.key}.parquet")
    qcols = [c for c in ts.columns if c.startswith("q.")]
    fid = model.getFrameId(f"{row.limb.split('_')[0]}_sole")
    t = ts["t [s]"].to_numpy()
    touch = np.flatnonzero((ts[f"contact.{row.limb} [-]"].to_numpy() > 0.5) & (t > row.t_BR + 0.02))
    if not len(touch):
        return np.nan
    p = []
    for i in range(int(touch[0]), len(ts), 5):
        pin.framesForwardKinematics(model, data, ts.iloc[i][qcols].to_numpy(float))
        p.append(data.oMf[fid].translation.copy())
    return float(-((np.array(p) - p[0]) @ UP).min())


def main(roots):
    model, data = load_pinocchio()
    for root in roots:
        d = pd.read_parquet(f"{root}/results.parquet")
        s = np.array([slide(root, row, model, data) for _, row in d.iterrows()])
        print(f"{root}: slide down the slope after touch-down: median {np.nanmedian(s):.3f} m, "
              f"max {np.nanmax(s):.3f} m, runs above 5 cm: {int(np.sum(s > 0.05))} of {len(s)}")


if __name__ == "__main__":
    main(sys.argv[1:])
