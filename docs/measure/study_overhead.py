"""A study's wall time outside its run function, with 1 and 2 local workers.

Usage (repository root, PYTHONPATH=.:docs/measure): ``python docs/measure/study_overhead.py
[N]``. The 16-run study of ``pushrec bench study`` with the busy stand-in wrapped in a timer
(``run_timed`` below, so that any tree measures its runs the same way), N times per worker
count after an untimed warm-up; prints the study wall times, the share outside the runs
(``1 - sum of the runs' wall_time_s / (workers x wall time)``, %) and the scaling.
"""

import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path


def run_timed(run):
    """The busy stand-in, its ``wall_time_s`` over the whole call."""
    from pushrec_cosim.study.standin import run_busy

    t0 = time.perf_counter()
    out = run_busy(run)
    out.summary["wall_time_s"] = time.perf_counter() - t0
    return out


def once(study, workers: int) -> tuple[float, float]:
    """(the study's wall time, the sum of its runs' wall_time_s), s."""
    from pushrec_cosim.study.runner import run_study

    with tempfile.TemporaryDirectory(prefix="pushrec-overhead-") as out:
        t0 = time.perf_counter()
        run_study(study, out, workers=workers, progress=False)
        elapsed = time.perf_counter() - t0
        runs = sum(float(json.loads(p.read_text()).get("wall_time_s") or 0)
                   for p in Path(out).glob("runs/*.timing.json"))
    return elapsed, runs


def main(n: int = 3) -> dict:
    """The figures (see the module docstring)."""
    from pushrec_cosim.bench.study import bench_study

    os.environ["PUSHREC_RUN_FN"] = "study_overhead:run_timed"
    study = bench_study(16)
    once(bench_study(1), 1)
    res: dict = {}
    for w in (1, 2):
        xs = [once(study, w) for _ in range(n)]
        res[w] = {"elapsed": [round(e, 3) for e, _ in xs],
                  "outside_pct": [round(100 * (1 - r / (w * e)), 2) for e, r in xs]}
    res["scaling"] = round(statistics.median(res[1]["elapsed"])
                           / statistics.median(res[2]["elapsed"]), 3)
    res["median_outside_pct"] = {w: statistics.median(res[w]["outside_pct"]) for w in (1, 2)}
    return res


if __name__ == "__main__":
    print(json.dumps(main(*(int(x) for x in sys.argv[1:]))))
