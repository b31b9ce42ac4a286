"""Seeded plans of two trees, compared (any tree).

    PYTHONPATH=. python docs/measure/plan_compare.py dump N OUT.pkl
    python docs/measure/plan_compare.py compare A.pkl B.pkl

``dump`` plans ``N`` seeded COM states per environment (env1-env4, ``limb = "auto"``; the
states of session 9's identity check) and stores each plan's status, limb, kind of support
change, P and planned COM. ``compare`` prints how many plans differ in status, limb or kind
and the largest differences of P and of the COM between two dumps: what a change of the
planner's numerics moves.
"""

from __future__ import annotations

import pickle
import sys
import time

import numpy as np


def dump(n: int, out: str) -> None:
    """Plan the seeded states and write them to ``out`` (module docstring)."""
    from pushrec_cosim.errors import PushRecError
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.simple_model.api import plan

    rng = np.random.default_rng(7)
    rows = []
    cpu = time.process_time()
    for env_name in ("env1", "env2", "env3", "env4"):
        env = load_environment(env_name)
        for k in range(n):
            ang, sp = rng.uniform(0, 2 * np.pi), rng.uniform(0.2, 1.4)
            com = [rng.uniform(-0.02, 0.02), rng.uniform(0.04, 0.11), rng.uniform(0.83, 0.86)]
            vel = [sp * np.cos(ang), sp * np.sin(ang), rng.uniform(-0.05, 0.02)]
            try:
                p = plan(env, com, vel, limb="auto")
                rows.append((env_name, k, p.status, str(p.limb), str(p.support_change),
                             None if p.P is None else np.array(p.P), np.array(p.com_world)))
            except PushRecError as e:
                rows.append((env_name, k, "error", type(e).__name__, str(e), None, None))
    print(f"{len(rows)} plans, CPU {time.process_time() - cpu:.1f} s")
    with open(out, "wb") as f:
        pickle.dump(rows, f)


def compare(a_path: str, b_path: str) -> None:
    """Print the differences of two dumps (module docstring)."""
    with open(a_path, "rb") as f:
        a = pickle.load(f)
    with open(b_path, "rb") as f:
        b = pickle.load(f)
    d_p = d_com = 0.0
    differ = 0
    for ra, rb in zip(a, b, strict=True):
        if ra[2:5] != rb[2:5] or (ra[6] is None) != (rb[6] is None) or (
                ra[6] is not None and ra[6].shape != rb[6].shape):
            differ += 1
            print("differs:", ra[:5], rb[:5])
            continue
        if ra[5] is not None:
            d_p = max(d_p, float(np.max(np.abs(ra[5] - rb[5]))))
        if ra[6] is not None:
            d_com = max(d_com, float(np.max(np.abs(ra[6] - rb[6]))))
    print(f"{len(a)} plans, {differ} differ in status, limb or kind; "
          f"max |dP| {d_p:.2e} m, max |dCOM| {d_com:.2e} m")


if __name__ == "__main__":
    if sys.argv[1] == "dump":
        dump(int(sys.argv[2]), sys.argv[3])
    else:
        compare(sys.argv[2], sys.argv[3])
