"""FMU overhead in CPU time: Table III in process and through the FMUs, interleaved.

Usage (repository root, PYTHONPATH=.): ``python docs/measure/cosim_cpu.py [N]``. After one
warm-up of each, N pairs of runs (in process, then FMU); prints one JSON object with every
sample (CPU time of this process, which counts the FMUs' work too: pythonfmu runs them in
this interpreter; and wall time), the medians, the overheads in % and the largest
difference between the two runs' time series. Runs on any tree with ``run_fmu`` and
``run_recovery`` (used to compare branches side by side).
"""

import json
import sys
import time

import numpy as np

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.cosim.fmu_build import DEFAULT_STUDY, ensure_fmus
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study


def main(n: int = 3) -> dict:
    """The samples and medians (see the module docstring)."""
    run = load_study(DEFAULT_STUDY).base_run()
    fmu_dir = ensure_fmus()
    a, b = run_recovery(run), run_fmu(run, fmu_dir=fmu_dir)
    res: dict[str, list[float]] = {"in_cpu": [], "fmu_cpu": [], "in_wall": [], "fmu_wall": []}
    for _ in range(n):
        for k, f in (("in", lambda: run_recovery(run)),
                     ("fmu", lambda: run_fmu(run, fmu_dir=fmu_dir))):
            c0, w0 = time.process_time(), time.perf_counter()
            f()
            res[k + "_cpu"].append(time.process_time() - c0)
            res[k + "_wall"].append(time.perf_counter() - w0)
    med = {k: float(np.median(v)) for k, v in res.items()}
    med["cpu_overhead_pct"] = 100 * (med["fmu_cpu"] / med["in_cpu"] - 1)
    med["wall_overhead_pct"] = 100 * (med["fmu_wall"] / med["in_wall"] - 1)
    ta, tb = a.timeseries, b.timeseries
    cols = [c for c in ta.columns if c in tb.columns]
    med["max_abs_diff_timeseries"] = (float(np.nanmax(np.abs(
        ta[cols].to_numpy(float) - tb[cols].to_numpy(float)))) if len(ta) == len(tb) else None)
    return {"samples": res, "median": med}


if __name__ == "__main__":
    print(json.dumps(main(*(int(x) for x in sys.argv[1:]))))
