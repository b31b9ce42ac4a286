"""Run a study into a results folder: skip finished runs, record every outcome.

:func:`run_study` checks the run function can be imported, takes the folder's lock, writes
the resolved study and the run index, sends the pending runs to an executor (made one at a
time: a large design is never held in memory) and stores each record atomically as it
arrives (see :mod:`pushrec_cosim.study.store`), then writes ``results.parquet``. Killing it
at any moment loses only the runs in flight; running it again resumes. Failed runs are
kept as results unless ``retry_failed``. A record the folder cannot take (disk full) is
kept in a rescue folder and the study stops with one line saying where.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pushrec_cosim.config.run import canonical_json
from pushrec_cosim.config.versions import RESULT_FORMAT, numerics_version
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.executors import Executor, make_executor
from pushrec_cosim.study.options import run_options
from pushrec_cosim.study.outdir import MADE_BY_STUDY, check_out_dir, rescue_dir
from pushrec_cosim.study.progress import StudyProgress
from pushrec_cosim.study.results import write_results
from pushrec_cosim.study.store import Store
from pushrec_cosim.study.study import Study
from pushrec_cosim.study.worker import Record, resolve_run_fn

INDEX_FORMAT = 2


def study_index(study: Study, run_fn: str, made_by: str = MADE_BY_STUDY) -> dict[str, Any]:
    """The ``study.json`` index of a study (see :mod:`pushrec_cosim.study.store`).

    Its ``runs`` entry is an iterator (``Store.write_index`` writes it one run at a time).
    """
    return {"format": INDEX_FORMAT, "name": study.name,
            "description": study.spec.study.description, "run_fn": run_fn,
            "made_by": made_by, "factors": study.factors, "reference": study.reference,
            "published": study.published,
            "n_runs": study.n_runs,
            "runs": ({"key": k, "point": p} for p, k in study.iter_keys())}


def _stale_results(store: Store, finished: set[str], study: Study,
                   todo: _Pending) -> dict[str, int]:
    """Results in the folder with the parameters of a run to do but another key.

    Made by another code version or result format, so the run is recomputed; counted by
    their reason.
    """
    foreign = finished - {k for _, k in study.iter_keys()}
    if not foreign:
        return {}
    wanted = {r.to_json() for _, r in study.iter_runs(keys=todo)}
    out: dict[str, int] = {}
    for key in foreign:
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
              retry_failed: bool = False, progress: bool = True, force: bool = False,
              options: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run every pending run of ``study`` into ``out``; return the counts.

    Everything is checked before anything is written or run: the run function, its
    options (``options``; default :func:`~pushrec_cosim.study.options.run_options`), the
    executor and the folder (:func:`~pushrec_cosim.study.outdir.check_out_dir`; ``force``
    takes over a folder of another study).

    Returns:
        ``{"dir", "study", "run_fn", "total", "ran", "skipped", "recomputed", "done",
        "failed", "pending", "outcomes", "results"}``.
    """
    run_fn = study.run_fn()
    resolve_run_fn(run_fn)  # fail early (exit 2) on a run function that cannot be imported
    opts = run_options(run_fn) if options is None else dict(options)
    root = check_out_dir(out, study=study.name, made_by=MADE_BY_STUDY, force=force)
    ex = make_executor(executor, workers=workers, scheduler=scheduler,
                       max_runs_per_worker=max_runs_per_worker)
    store = Store(root)
    ex.start()  # e.g. connect to the Dask scheduler: bad input fails before any write
    try:
        return _run(study, store, ex, run_fn, opts, retry_failed, progress)
    finally:
        ex.close()


def _run(study: Study, store: Store, ex: Executor, run_fn: str, opts: dict[str, Any],
         retry_failed: bool, progress: bool) -> dict[str, Any]:
    out = store.root
    with store.locked():
        index = study_index(study, run_fn)
        store.write_index(index, study.to_toml(), runs=index["runs"])
        finished = store.finished()
        todo = _Pending(store, finished, retry_failed)
        n_todo = sum(1 for _, k in study.iter_keys() if k in todo)
        stale = _stale_results(store, finished, study, todo)
        if n_todo:
            with StudyProgress(study.name, study.n_runs, study.n_runs - n_todo,
                               enabled=progress) as bar:
                runs = (r for _, r in study.iter_runs(keys=todo))
                for record in ex.run(run_fn, runs, opts):
                    _store(store, record, study.name)
                    bar.advance(record)
        try:
            results = write_results(out)
        except OSError as exc:
            raise StudySpecError(
                f"every run is stored, but results.parquet could not be written: "
                f"{exc.strerror or exc}", file=str(out),
                fix="free space or fix permissions, then run the study again (it writes "
                    "results.parquet without running anything)") from None
        counts = store.status()
    return {"dir": str(out), "study": study.name, "run_fn": run_fn, "total": study.n_runs,
            "ran": n_todo, "skipped": study.n_runs - n_todo, "recomputed": stale,
            "done": counts["done"], "failed": counts["failed"], "pending": counts["pending"],
            "outcomes": counts["outcomes"], "results": str(results)}


class _Pending:
    """The runs to do, as a container of keys (no set of a large design's keys is made)."""

    def __init__(self, store: Store, finished: set[str], retry_failed: bool) -> None:
        self.store, self.finished, self.retry_failed = store, finished, retry_failed

    def __contains__(self, key: object) -> bool:
        if key not in self.finished:
            return True
        return self.retry_failed and self.store.meta(str(key))["status"] == "failed"


def _store(store: Store, record: Record, study: str) -> None:
    """Store a record; if its folder cannot take it, keep it in the rescue folder."""
    try:
        store.write(record)
    except OSError as exc:
        try:
            Store(rescue_dir(study).parent).write(record)
            kept = f"this run's result is kept in {rescue_dir(study)}"
        except OSError:
            kept = "this run's result could not be kept anywhere"
        raise StudySpecError(
            f"cannot write a run's result: {exc.strerror or exc}; {kept}", file=str(store.root),
            fix="free space or fix permissions, then run the study again (finished runs are "
                "kept; copy the rescued files into runs/)") from None
