# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/deviations.md (energy horizon): the stance (right) sole's largest normal force
between t_BR and t_BR + 0.4 s in Table III, shipped or with the energy horizon at the
control period. Run: PYTHONPATH=. python docs/measure/stance_force.py [hE_period]"""
import sys

import ablate  # noqa: F401  (docs/measure on sys.path when run from there)

import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

if len(sys.argv) > 1:
    ablate.patch(sys.argv[1])
run = load_study("studies/paper/table3.toml").runs()[0]
ts = run_recovery(run).timeseries
w = ts[(ts.t >= 0.1) & (ts.t <= 0.5)]
i = w.right_foot_fz.idxmax()
print(f"{sys.argv[1] if len(sys.argv) > 1 else 'shipped'}: right sole fz max "
      f"{w.right_foot_fz.max():.0f} N at t = {w.t[i]:.2f} s (weight {79 * 9.81:.0f} N)")
