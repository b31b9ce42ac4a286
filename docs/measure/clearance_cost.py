# ruff: noqa  (a measurement script for docs/)
"""docs/performance.md: the wall time of one run in process with and without the arm-body
clearance (method.controller.arm_clearance_m = 0.05 / 0), N interleaved runs each, and the
controller's own time per step (median of the ControlOutput step times). With ``full`` the
runs go to their end (as ``bench cosim``) instead of stopping at the full stop, and the CPU
time of this process is printed beside the wall time.

Run: PYTHONPATH=. python docs/measure/clearance_cost.py [STUDY] [N] [full]  (default Table III, 3)
"""
import sys, time
import numpy as np
import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.study import load_study
from pushrec_cosim.recovery.loop import run_recovery

study = sys.argv[1] if len(sys.argv) > 1 else "studies/paper/table3.toml"
n = int(sys.argv[2]) if len(sys.argv) > 2 else 3
stop_early = not (len(sys.argv) > 3 and sys.argv[3] == "full")
base = load_study(study).base_run()


def with_clearance(m):
    c = base.method.controller.model_copy(update={"arm_clearance_m": m})
    return base.model_copy(update={"method": base.method.model_copy(update={"controller": c})})


walls, cpus = {0.05: [], 0.0: []}, {0.05: [], 0.0: []}
for _ in range(n):
    for m in walls:
        t0, c0 = time.perf_counter(), time.process_time()
        s = run_recovery(with_clearance(m), stop_early=stop_early).summary
        walls[m].append(time.perf_counter() - t0)
        cpus[m].append(time.process_time() - c0)
        print(f"arm_clearance_m={m}: {s['outcome']}, stop {s['time_to_stop_s']} s, "
              f"wall {walls[m][-1]:.3f} s, CPU {cpus[m][-1]:.3f} s", flush=True)
for m, w in walls.items():
    print(f"arm_clearance_m={m}: median wall {np.median(w):.3f} s, CPU {np.median(cpus[m]):.3f} s "
          f"over {n}")
