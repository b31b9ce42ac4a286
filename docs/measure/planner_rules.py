# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""Measurement (docs/): the planner's P on the published COM states (Table I contacts)
for the three rules of choosing P, and without the 0.08 m pelvis allowance of the reach."""
import dataclasses, functools, json
import numpy as np
import pushrec_cosim.study  # noqa
import pushrec_cosim.simple_model.timeline as tl
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.support_change import default_limb
CASES = {
    "III": ("env2", (0.0, 0.11, 0.86), (0.01, 0.83, 0.0), (-0.17, 0.73, 0.13)),
    "IV": ("env1", (0.0, 0.01, 0.86), (0.01, -0.58, 0.02), (-0.14, -0.44, 0.0)),
    "V": ("env1", (-0.02, 0.08, 0.86), (-0.32, 0.49, 0.06), (-0.44, 0.29, 0.0)),
}
orig = tl.SupportChangeConfig
for rule in ("mid_range", "capture_point", "feasible_centre"):
    tl.SupportChangeConfig = functools.partial(orig, nominal=rule)
    for allowance in ((0.08, 0.0) if rule == "mid_range" else (0.08,)):
        limb = default_limb("left_foot")
        limb = dataclasses.replace(limb, reach_m=limb.reach_m - 0.08 + allowance)
        row = []
        for name, (env, com, vel, pub) in CASES.items():
            try:
                p = plan(env, com, vel, limb=limb)
            except Exception as e:
                row.append(f"{name}: infeasible"); continue
            d = float(np.linalg.norm(np.asarray(p.P) - pub)) if p.P is not None else None
            row.append(f"{name}: P={np.round(p.P, 3).tolist() if p.P is not None else None} d={d:.3f}" if d is not None else f"{name}: none")
        print(rule, "allowance", allowance, "|", " | ".join(row))
tl.SupportChangeConfig = orig
