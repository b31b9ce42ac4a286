"""Run a study into a results folder: skip finished runs, record every outcome.

:func:`run_study` checks the run function can be imported, takes the folder's lock, writes
the resolved study and the run index, sends the pending runs to an executor and stores
each record atomically as it arrives (see :mod:`pushrec_cosim.study.store`), then writes
``results.parquet``. Killing it at any moment loses only the runs in flight; running it
again resumes. Failed runs are kept as results unless ``retry_failed``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pushrec_cosim.config.run import canonical_json
from pushrec_cosim.config.versions import RESULT_FORMAT, numerics_version
from pushrec_cosim.study.executors import Executor, make_executor
from pushrec_cosim.study.progress import StudyProgress
from pushrec_cosim.study.results import write_results
from pushrec_cosim.study.store import Store
from pushrec_cosim.study.study import Study
from pushrec_cosim.study.worker import resolve_run_fn

INDEX_FORMAT = 1


def study_index(study: Study, run_fn: str) -> dict[str, Any]:
    """The ``study.json`` index of a study (see :mod:`pushrec_cosim.study.store`)."""
    return {"format": INDEX_FORMAT, "name": study.name,
            "description": study.spec.study.description, "run_fn": run_fn,
            "factors": study.factors, "reference": study.reference,
            "runs": [{"key": r.key, "point": p, "params": r.flat()}
                     for r, p in zip(study.runs(), study.points, strict=True)]}


def _stale_results(store: Store, finished: set[str], todo: list) -> dict[str, int]:
    """Results in the folder with the parameters of a run to do but another key.

    Made by another code version or result format, so the run is recomputed; counted by
    their reason.
    """
    wanted = {r.to_json(): r.key for r in todo}
    out: dict[str, int] = {}
    for key in finished - set(wanted.values()):
        try:
            meta = store.meta(key)
        except (OSError, KeyError, ValueError):
            continue
        params = meta.get("params")
        if params is None or canonical_json(params) not in wanted:
            continue
        if meta.get("format") != RESULT_FORMAT:
            why = f"result format {meta.get('format')} -> {RESULT_FORMAT}"
        else:
            why = f"code version {meta.get('numerics', 'unknown')} -> {numerics_version()}"
        out[why] = out.get(why, 0) + 1
    return out


def run_study(study: Study, out: str | Path, *, executor: str = "local", workers: int = 1,
              scheduler: str | None = None, max_runs_per_worker: int = 20,
              retry_failed: bool = False, progress: bool = True) -> dict[str, Any]:
    """Run every pending run of ``study`` into ``out``; return the counts.

    Returns:
        ``{"dir", "study", "run_fn", "total", "ran", "skipped", "done", "failed",
        "pending", "results"}``.
    """
    run_fn = study.run_fn()
    resolve_run_fn(run_fn)  # fail early (exit 2) on a run function that cannot be imported
    ex = make_executor(executor, workers=workers, scheduler=scheduler,
                       max_runs_per_worker=max_runs_per_worker)
    store = Store(out)
    runs = study.runs()
    ex.start()  # e.g. connect to the Dask scheduler: bad input fails before any write
    try:
        return _run(study, store, ex, run_fn, runs, retry_failed, progress)
    finally:
        ex.close()


def _run(study: Study, store: Store, ex: Executor, run_fn: str, runs: list,
         retry_failed: bool, progress: bool) -> dict[str, Any]:
    out = store.root
    with store.locked():
        store.write_index(study_index(study, run_fn), study.to_toml())
        finished = store.finished()
        todo = [r for r in runs if r.key not in finished
                or (retry_failed and store.meta(r.key)["status"] == "failed")]
        stale = _stale_results(store, finished, todo)
        if todo:
            with StudyProgress(study.name, len(runs), len(runs) - len(todo),
                               enabled=progress) as bar:
                for record in ex.run(run_fn, todo):
                    store.write(record)
                    bar.advance(record)
        results = write_results(out)
        counts = store.status()
    return {"dir": str(out), "study": study.name, "run_fn": run_fn, "total": len(runs),
            "ran": len(todo), "skipped": len(runs) - len(todo), "recomputed": stale,
            "done": counts["done"],
            "failed": counts["failed"], "pending": counts["pending"],
            "results": str(results)}
