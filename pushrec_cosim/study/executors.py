"""Executors: send runs to worker processes, yield their records as they finish.

* :class:`LocalExecutor`: a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers``
  processes started by ``forkserver`` (``spawn`` where there is none; never ``fork``:
  pybullet and fork do not mix), each recycled after ``max_runs_per_worker`` runs. At most
  ``workers`` runs are in flight. When a worker dies (segfault, ``os._exit``, OOM kill) the
  pool breaks: the runs that were in flight are run again one by one, each in a fresh
  process, so that the one that kills its process is recorded as ``failed`` with
  ``"worker crashed: ..."`` and the others complete; then a new pool takes the rest.
* :class:`DaskExecutor`: a ``dask.distributed`` client on ``scheduler`` (``tcp://host:8786``)
  or on a :class:`distributed.LocalCluster` of ``workers`` single-threaded processes. A
  task whose worker dies is retried by Dask and recorded as crashed once Dask gives up
  (``KilledWorker``). The workers must be able to import ``pushrec_cosim`` and the run
  function; records travel back to the client, which alone writes the results folder (no
  shared file system needed). Dask workers are long-lived: recycle them with the
  ``dask worker --lifetime`` option on a cluster.

Both run :func:`pushrec_cosim.study.worker.execute`, so they give the same bytes.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
from collections import deque
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.resolved import ResolvedRun
from pushrec_cosim.study.worker import Record, execute, failed

_PRELOAD = ["pushrec_cosim.study.worker", "pandas", "pyarrow.parquet"]


class Executor(Protocol):
    def run(self, run_fn: str, runs: list[ResolvedRun]) -> Iterator[Record]: ...


def _context() -> mp.context.BaseContext:
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(_PRELOAD)
        return ctx
    return mp.get_context("spawn")


class LocalExecutor:
    """Worker processes on this machine (see the module docstring)."""

    def __init__(self, workers: int = 1, max_runs_per_worker: int = 20) -> None:
        if workers < 1:
            raise StudySpecError(f"must be >= 1, got {workers}", key="--workers")
        if max_runs_per_worker < 1:
            raise StudySpecError(f"must be >= 1, got {max_runs_per_worker}",
                                 key="--max-runs-per-worker")
        self.workers = workers
        self.max_runs_per_worker = max_runs_per_worker
        self.ctx = _context()

    def run(self, run_fn: str, runs: list[ResolvedRun]) -> Iterator[Record]:
        queue = deque(runs)
        while queue:
            suspects: list[ResolvedRun] = []
            pool = ProcessPoolExecutor(self.workers, mp_context=self.ctx,
                                       max_tasks_per_child=self.max_runs_per_worker,
                                       initializer=watch_parent, initargs=(os.getpid(),))
            inflight: dict = {}
            try:
                while queue or inflight:
                    env = _forwarded_env()
                    while queue and len(inflight) < self.workers:
                        run = queue[0]
                        try:
                            fut = pool.submit(execute, run_fn, run.to_json(), env)
                        except BrokenProcessPool:  # a worker died since the last wait
                            break
                        inflight[fut] = queue.popleft()
                    if not inflight:  # broken before anything ran: isolate the next run
                        suspects.append(queue.popleft())
                        break
                    done, _ = wait(inflight, return_when=FIRST_COMPLETED)
                    for fut in done:
                        run = inflight.pop(fut)
                        try:
                            record = fut.result()
                        except BrokenProcessPool:
                            suspects.append(run)
                        else:
                            yield record
                    if suspects:
                        suspects.extend(inflight.values())
                        inflight.clear()
                        break
            finally:
                pool.shutdown(wait=not suspects, cancel_futures=True)
            for run in suspects:
                yield run_isolated(self.ctx, run_fn, run)


def _forwarded_env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k.startswith("PUSHREC_")}


def watch_parent(parent_pid: int, period_s: float = 0.5) -> None:
    """Exit this worker when the study process is gone (killed with SIGKILL, say): a
    forkserver's children are not the study's children and would be left running."""
    import threading

    import psutil

    try:
        parent = psutil.Process(parent_pid)
    except psutil.NoSuchProcess:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(period_s)
            try:
                alive = parent.is_running() and parent.status() != psutil.STATUS_ZOMBIE
            except psutil.Error:
                alive = False
            if not alive:
                os._exit(1)

    threading.Thread(target=watch, name="pushrec-watch-parent", daemon=True).start()


def _isolated_main(conn, run_fn: str, run_json: str, env: dict[str, str],
                   parent_pid: int) -> None:
    watch_parent(parent_pid)
    conn.send(execute(run_fn, run_json, env))
    conn.close()


def run_isolated(ctx: mp.context.BaseContext, run_fn: str, run: ResolvedRun) -> Record:
    """Run one run in a fresh process; a dead process gives a ``worker crashed`` record."""
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_isolated_main, args=(child, run_fn, run.to_json(), _forwarded_env(),
                                                         os.getpid()))
    proc.start()
    child.close()
    try:
        while True:
            if parent.poll(0.05):
                try:
                    record = parent.recv()
                except EOFError:
                    break
                proc.join()
                return record
            if not proc.is_alive():
                if parent.poll(0):
                    continue
                break
        proc.join()
        return failed(run, f"worker crashed: {_exit_text(proc.exitcode)}")
    finally:
        parent.close()
        if proc.is_alive():
            proc.kill()
            proc.join()


def _exit_text(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"process exited with code {code}"


class DaskExecutor:
    """A ``dask.distributed`` cluster (see the module docstring)."""

    def __init__(self, scheduler: str | None = None, workers: int = 1) -> None:
        if workers < 1:
            raise StudySpecError(f"must be >= 1, got {workers}", key="--workers")
        self.scheduler = scheduler
        self.workers = workers

    def _client(self):
        import logging

        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is None:
            with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
                cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                       processes=True, dashboard_address=None,
                                       silence_logs=logging.CRITICAL)
            return Client(cluster), cluster
        try:
            return Client(self.scheduler, timeout="15s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise StudySpecError(f"cannot reach the Dask scheduler {self.scheduler!r}: {exc}",
                                 key="--scheduler",
                                 fix="give tcp://HOST:PORT of a running `dask scheduler`, "
                                     "or leave it out for a local cluster") from None

    def run(self, run_fn: str, runs: list[ResolvedRun]) -> Iterator[Record]:
        from distributed import as_completed

        client, cluster = self._client()
        try:
            futures = {client.submit(execute, run_fn, run.to_json(), pure=False,
                                     key=f"pushrec-run-{run.key}"): run for run in runs}
            for fut in as_completed(futures):
                run = futures[fut]
                try:
                    record = fut.result()
                except Exception as exc:  # KilledWorker, lost connection...
                    record = failed(run, f"worker crashed: {type(exc).__name__}: {exc}")
                fut.release()
                yield record
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def make_executor(kind: str, *, workers: int = 1, scheduler: str | None = None,
                  max_runs_per_worker: int = 20) -> Executor:
    if kind == "local":
        if scheduler is not None:
            raise StudySpecError("--scheduler is for --executor dask", key="--scheduler")
        return LocalExecutor(workers, max_runs_per_worker)
    if kind == "dask":
        return DaskExecutor(scheduler, workers)
    raise StudySpecError(f"unknown executor {kind!r}", key="--executor", fix="local or dask")
