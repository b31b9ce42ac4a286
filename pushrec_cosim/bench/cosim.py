"""Benchmark of a whole run (Table III) in process and through the FMUs.

``run(repeats)`` returns ``{name, median_s, p90_s, n, ...}`` objects:

* ``cosim.table3.inprocess``: wall time of the in-process loop (``run_recovery``);
* ``cosim.table3.fmu``: wall time of the same run through Plant/Controller/Planner.fmu
  (FMPy master: instantiation, initialisation and the run; FMU files already built and
  unzipped), with its real-time factor (simulated time / wall time, target >= 3) and the
  FMU layer's overhead against the in-process median (target <= 5 %), in wall time and in
  this process's CPU time (``cpu_*``: the FMUs run in this process; on a shared machine the
  CPU time is the steadier figure).

The two are interleaved (in-process, FMU, in-process, ...) after one warm-up each, so
that both see the same machine state. The simulated time is the run's own (it ends at a
fall or a failed QP as the result says).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd


def _stats(name: str, samples: list[float], **extra) -> dict:
    a = np.asarray(samples)
    return {"name": name, "median_s": float(np.median(a)), "p90_s": float(np.quantile(a, 0.9)),
            "n": len(a), **extra}


def run(repeats: int = 5, study: str | None = None) -> list[dict]:
    """Time Table III in process and through the FMUs, ``repeats`` interleaved samples each."""
    from pushrec_cosim.cosim import run_fmu
    from pushrec_cosim.cosim.fmu_build import DEFAULT_STUDY, ensure_fmus
    from pushrec_cosim.recovery import run_recovery
    from pushrec_cosim.study import load_study

    resolved = load_study(study or DEFAULT_STUDY).base_run()
    fmu_dir = ensure_fmus()
    ref = run_recovery(resolved)  # warm-ups (imports, caches, FMU extraction)
    run_fmu(resolved, fmu_dir=fmu_dir)
    ts: pd.DataFrame = ref.timeseries
    sim_s = float(ts["t [s]"].iloc[-1]) if len(ts) else 0.0
    inproc, fmu, cpu_in, cpu_fmu = [], [], [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        run_recovery(resolved)
        c1, t1 = time.process_time(), time.perf_counter()
        run_fmu(resolved, fmu_dir=fmu_dir)
        c2, t2 = time.process_time(), time.perf_counter()
        inproc.append(t1 - t0)
        fmu.append(t2 - t1)
        cpu_in.append(c1 - c0)
        cpu_fmu.append(c2 - c1)
    m_in, m_fmu = float(np.median(inproc)), float(np.median(fmu))
    c_in, c_fmu = float(np.median(cpu_in)), float(np.median(cpu_fmu))
    common = {"simulated_s": sim_s, "recovered": ref.summary["recovered"],
              "fall_reason": ref.summary["fall_reason"]}
    return [
        _stats("cosim.table3.inprocess", inproc, real_time_factor=sim_s / m_in,
               cpu_median_s=c_in, **common),
        _stats("cosim.table3.fmu", fmu, real_time_factor=sim_s / m_fmu,
               target_real_time_factor=3.0, overhead_pct=100.0 * (m_fmu - m_in) / m_in,
               target_overhead_pct=5.0, cpu_median_s=c_fmu,
               cpu_overhead_pct=100.0 * (c_fmu - c_in) / c_in, **common),
    ]
