"""Benchmark of the study runner: runs per minute with 1 and 2 workers, and the scaling.

``run(repeats)`` runs a 16-run study (a list design over ``method.w_omega``) into a fresh
temporary folder ``repeats`` times per worker count, timing the whole ``run_study`` (pool
start, runs, atomic writes, ``results.parquet``), after an untimed 1-run warm-up that
starts the process's forkserver. The run function is ``PUSHREC_RUN_FN``
if set, else the stand-in ``pushrec_cosim.study.standin:run_busy`` (a point mass plus
about 0.2 s of fixed CPU work per run: **not** the closed-loop run), so that the figure
measures the executor's overhead and scaling. Targets: 2 workers >= 1.9x 1 worker; <= 3 %
of the wall time (times the workers) outside the run function (``outside_runs_pct``: from
the runs' ``wall_time_s``, which the stand-in measures over its whole call).
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time

N_RUNS = 16
STAND_IN = "pushrec_cosim.study.standin:run_busy"
TARGET_SCALING = 1.9
TARGET_OUTSIDE_PCT = 3.0


def bench_study(n_runs: int = N_RUNS):
    """The benchmark's study: ``n_runs`` runs of a list design over ``method.w_omega``."""
    from pushrec_cosim.study import parse_study

    return parse_study({
        "study": {"name": "bench-study"},
        "scenario": {"environment": "env1",
                     "push": {"force": [0.0, 400.0, 0.0], "duration": 0.1}},
        "design": {"type": "list",
                   "factors": {"method.w_omega": [1.0 + 0.25 * i for i in range(n_runs)]}}})


def _time_once(study, workers: int, run_fn: str) -> tuple[float, float]:
    """(the study's wall time, the sum of its runs' ``wall_time_s``), s."""
    import json
    from pathlib import Path

    from pushrec_cosim.study.runner import run_study

    with tempfile.TemporaryDirectory(prefix="pushrec-bench-") as out:
        t0 = time.perf_counter()
        result = run_study(study, out, workers=workers, progress=False)
        elapsed = time.perf_counter() - t0
        runs_s = sum(float(json.loads(p.read_text()).get("wall_time_s") or 0.0)
                     for p in Path(out).glob("runs/*.timing.json"))
    if result["done"] + result["failed"] != result["total"]:
        raise RuntimeError(f"bench study incomplete: {result}")
    return elapsed, runs_s


def _quantile(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, max(0, round(q * (len(s) - 1))))]


def run(repeats: int = 3, n_runs: int = N_RUNS) -> list[dict]:
    """Runs per minute of the bench study with 1 and 2 workers, and their ratio."""
    run_fn = os.environ.get("PUSHREC_RUN_FN") or STAND_IN
    old = os.environ.get("PUSHREC_RUN_FN")
    os.environ["PUSHREC_RUN_FN"] = run_fn
    try:
        study = bench_study(n_runs)
        _time_once(bench_study(1), 1, run_fn)  # warm-up: start the forkserver, not timed
        samples = {w: [_time_once(study, w, run_fn) for _ in range(max(1, repeats))]
                   for w in (1, 2)}
    finally:
        if old is None:
            os.environ.pop("PUSHREC_RUN_FN", None)
        else:
            os.environ["PUSHREC_RUN_FN"] = old
    times = {w: [e for e, _ in s] for w, s in samples.items()}
    # the share of the study's wall time (times its workers) spent outside the run
    # function: pool start, dispatch, result encoding and writes, results.parquet
    outside = {w: statistics.median(100.0 * (1.0 - r / (w * e)) for e, r in s)
               for w, s in samples.items()}
    rpm = {w: n_runs * 60.0 / statistics.median(t) for w, t in times.items()}
    out = []
    for w, t in times.items():
        fig = {"name": f"study.{n_runs}_runs.{w}_worker{'s' if w > 1 else ''}",
               "median_s": statistics.median(t), "p90_s": _quantile(t, 0.9), "n": len(t),
               "runs": n_runs, "workers": w, "runs_per_minute": rpm[w], "run_fn": run_fn,
               "stand_in": run_fn == STAND_IN, "outside_runs_pct": outside[w],
               "target_outside_runs_pct": TARGET_OUTSIDE_PCT}
        if w == 2:
            fig["scaling_ratio"] = rpm[2] / rpm[1]
            fig["target_scaling_ratio"] = TARGET_SCALING
            fig["cores"] = os.cpu_count()
        out.append(fig)
    return out
