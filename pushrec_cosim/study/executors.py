"""Executors: send runs to worker processes, yield their records as they finish.

* :class:`LocalExecutor`: a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers``
  processes started by ``forkserver`` (``spawn`` where there is none; never ``fork``:
  pybullet and fork do not mix), each recycled after ``max_runs_per_worker`` runs. At most
  ``2 workers`` runs are in flight (one queued behind each running one, so that a worker
  starts its next run without waiting for this process to store the last one and send
  another). When a worker dies (segfault, ``os._exit``, OOM kill) the
  pool breaks: the runs that were in flight are run again one by one, each in a fresh
  process, so that the one that kills its process is recorded as ``failed`` with
  ``"worker crashed: ..."`` and the others complete; then a new pool takes the rest.
* :class:`DaskExecutor`: a ``dask.distributed`` client on ``scheduler`` (``tcp://host:8786``)
  or on a :class:`distributed.LocalCluster` of ``workers`` single-threaded processes. A
  task whose worker dies is retried by Dask and recorded as crashed once Dask gives up
  (``KilledWorker``; a task only queued on the dead worker may be suspected too, so a
  ``KilledWorker`` task is submitted once more before it is recorded). The workers must
  be able to import ``pushrec_cosim`` and the run function; records travel back to the
  client, which alone writes the results folder (no shared file system needed). Dask
  workers are long-lived: recycle them with ``dask worker --lifetime`` on a cluster; run
  them with ``--nthreads 1`` and ``distributed.scheduler.worker-saturation: 1.0`` (as the
  local cluster does) so that a dying worker takes no queued run down with it. Dask is
  optional (``pip install 'pushrec-cosim[dask]'``; without it the executor raises
  :class:`~pushrec_cosim.errors.MissingExtra`).

Both run :func:`pushrec_cosim.study.worker.execute`, so they give the same bytes.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import time
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any, Protocol

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.worker import Record, execute, failed

if TYPE_CHECKING:
    #: The start methods used (never ``fork``); unlike BaseContext, they have ``Process``.
    _Context = mp.context.ForkServerContext | mp.context.SpawnContext

#: runs in flight per local worker: the running one and the next, queued
IN_FLIGHT_PER_WORKER = 2
_PRELOAD = ["pushrec_cosim.study.worker", "pandas", "pyarrow.parquet"]


class Executor(Protocol):
    """What the study runner needs of an executor: :class:`LocalExecutor`, :class:`DaskExecutor`."""

    def start(self) -> None:
        """Connect / check resources (before anything is written)."""

    def run(self, run_fn: str, runs: Iterable[ResolvedRun],
            options: dict[str, Any] | None = None) -> Iterator[Record]:
        """Run ``runs`` with ``run_fn(run, **options)``; yield records as they finish."""

    def close(self) -> None:
        """Release what :meth:`start` acquired."""


def _context() -> _Context:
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

    def start(self) -> None:
        """Nothing to set up: the pool starts in :meth:`run`."""
        pass

    def close(self) -> None:
        """Nothing to release: :meth:`run` shuts its pools down."""
        pass

    def run(self, run_fn: str, runs: Iterable[ResolvedRun],
            options: dict[str, Any] | None = None) -> Iterator[Record]:
        """Run ``runs`` in pools of worker processes; yields each record as it finishes.

        ``runs`` is consumed as workers free up (a large design is never held in memory).
        """
        queue = _Queue(runs)
        task = (run_fn, dict(options or {}))
        while queue:
            suspects: list[ResolvedRun] = []
            pool = ProcessPoolExecutor(self.workers, mp_context=self.ctx,
                                       max_tasks_per_child=self.max_runs_per_worker,
                                       initializer=worker_init, initargs=(os.getpid(),))
            inflight: dict = {}
            try:
                self._fill(pool, queue, inflight, task)
                if not inflight:  # broken before anything ran: isolate the next run
                    suspects.append(queue.popleft())
                while inflight:
                    done, _ = wait(inflight, return_when=FIRST_COMPLETED)
                    records = []
                    for fut in done:
                        run = inflight.pop(fut)
                        try:
                            records.append(fut.result())
                        except BrokenProcessPool:
                            suspects.append(run)
                    if not suspects:  # refill idle workers before the caller stores records
                        self._fill(pool, queue, inflight, task)
                    yield from records
                    if suspects:
                        suspects.extend(inflight.values())
                        inflight.clear()
            finally:
                pool.shutdown(wait=not suspects, cancel_futures=True)
            for run in suspects:
                yield run_isolated(self.ctx, run_fn, run, task[1])

    def _fill(self, pool: ProcessPoolExecutor, queue: _Queue, inflight: dict,
              task: tuple[str, dict[str, Any]]) -> None:
        """Submit queued runs until ``2 workers`` are in flight (stop if the pool broke)."""
        env = _forwarded_env()
        run_fn, options = task
        while queue and len(inflight) < IN_FLIGHT_PER_WORKER * self.workers:
            run = queue.peek()
            try:
                fut = pool.submit(execute, run_fn, run.to_json(), env, run.key, options)
            except BrokenProcessPool:  # a worker died since the last wait
                return
            inflight[fut] = queue.pop()


class _Queue:
    """The runs still to submit: an iterator with one run of look-ahead."""

    def __init__(self, runs: Iterable[ResolvedRun]) -> None:
        self._it = iter(runs)
        self._next: deque[ResolvedRun] = deque()

    def __bool__(self) -> bool:
        if not self._next:
            nxt = next(self._it, None)
            if nxt is None:
                return False
            self._next.append(nxt)
        return True

    def peek(self) -> ResolvedRun:
        assert self
        return self._next[0]

    def pop(self) -> ResolvedRun:
        assert self
        return self._next.popleft()

    def popleft(self) -> ResolvedRun:
        return self.pop()


#: Variables the parent resolves into the run's options: not forwarded to workers.
_RESOLVED_ENV = ("PUSHREC_BACKEND", "PUSHREC_FMU_DIR", "PUSHREC_RUN_FN")


def _forwarded_env() -> dict[str, str]:
    """The parent's ``PUSHREC_*`` variables (test hooks) but those resolved into options."""
    return {k: v for k, v in os.environ.items()
            if k.startswith("PUSHREC_") and k not in _RESOLVED_ENV}


def worker_init(parent_pid: int) -> None:
    """Set up a local worker: stdout to stderr, and it dies with the study process.

    The study's ``--json`` stdout stays one JSON object whatever a simulator prints.
    """
    sys.stdout.flush()
    os.dup2(2, 1)
    watch_parent(parent_pid)


def watch_parent(parent_pid: int, period_s: float = 0.5) -> None:
    """Exit this worker when the study process is gone (killed with SIGKILL, say).

    A forkserver's children are not the study's children and would be left running.
    """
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
                   parent_pid: int, key: str, options: dict[str, Any]) -> None:
    worker_init(parent_pid)
    conn.send(execute(run_fn, run_json, env, key, options))
    conn.close()


def run_isolated(ctx: _Context, run_fn: str, run: ResolvedRun,
                 options: dict[str, Any] | None = None) -> Record:
    """Run one run in a fresh process; a dead process gives a ``worker crashed`` record."""
    parent, child = ctx.Pipe(duplex=False)
    args = (child, run_fn, run.to_json(), _forwarded_env(), os.getpid(), run.key,
            dict(options or {}))
    proc = ctx.Process(target=_isolated_main, args=args)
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


#: The one line ``--executor dask`` gets without Dask (the ``dask`` extra installs it).
DASK_NEEDS = "the Dask executor needs dask.distributed"


class DaskExecutor:
    """A ``dask.distributed`` cluster (see the module docstring)."""

    def __init__(self, scheduler: str | None = None, workers: int = 1, *,
                 connect_timeout_s: float = 10.0) -> None:
        import importlib.util

        from pushrec_cosim.errors import MissingExtra

        if any(importlib.util.find_spec(m) is None for m in ("dask", "distributed")):
            raise MissingExtra(DASK_NEEDS, extra="dask")
        if workers < 1:
            raise StudySpecError(f"must be >= 1, got {workers}", key="--workers")
        self.scheduler = scheduler
        self.workers = workers
        self.retries_after_kill = 1
        self.connect_timeout_s = connect_timeout_s
        self._session: tuple | None = None

    def start(self) -> None:
        """Connect to the scheduler (or start a local cluster) once."""
        if self._session is None:
            self._session = self._client()

    def close(self) -> None:
        """Close the client and the local cluster, if any."""
        if self._session is not None:
            client, cluster = self._session
            self._session = None
            client.close()
            if cluster is not None:
                cluster.close()

    def _client(self):
        import logging

        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is None:
            # one task at a time per single-threaded worker: a worker that dies takes no
            # queued (innocent) task down with it
            with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                                  "distributed.scheduler.worker-saturation": 1.0}):
                cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                       processes=True, dashboard_address=":0",
                                       silence_logs=logging.CRITICAL)
            return Client(cluster), cluster
        try:
            return Client(self.scheduler, timeout=f"{self.connect_timeout_s}s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise StudySpecError(f"cannot reach the Dask scheduler {self.scheduler!r}: {exc}",
                                 key="--scheduler",
                                 fix="give tcp://HOST:PORT of a running `dask scheduler`, "
                                     "or leave it out for a local cluster") from None

    def run(self, run_fn: str, runs: Iterable[ResolvedRun],
            options: dict[str, Any] | None = None) -> Iterator[Record]:
        """Submit ``runs`` to the Dask cluster; yields each record as it finishes.

        The options travel with each task (the workers' environment is not read).
        """
        opts = dict(options or {})
        from distributed import KilledWorker, as_completed

        self.start()
        client, _ = self._session  # type: ignore[misc]
        try:
            def submit(run: ResolvedRun, attempt: int):
                key = f"pushrec-run-{run.key}" + (f"-retry{attempt}" if attempt else "")
                return client.submit(execute, run_fn, run.to_json(), None, run.key, opts,
                                     pure=False, key=key)

            futures = {submit(run, 0): (run, 0) for run in runs}
            pending = as_completed(list(futures))
            for fut in pending:
                run, attempt = futures.pop(fut)
                try:
                    record = fut.result()
                except KilledWorker as exc:
                    # A task queued on a worker that another task killed is suspected too:
                    # give it one more chance before recording it as the crash.
                    if attempt < self.retries_after_kill:
                        retry = submit(run, attempt + 1)
                        futures[retry] = (run, attempt + 1)
                        pending.add(retry)
                        fut.release()
                        continue
                    record = failed(run, f"worker crashed: KilledWorker: {exc}")
                except Exception as exc:  # lost connection, cancelled...
                    record = failed(run, f"worker crashed: {type(exc).__name__}: {exc}")
                fut.release()
                yield record
        finally:
            self.close()


def make_executor(kind: str, *, workers: int = 1, scheduler: str | None = None,
                  max_runs_per_worker: int = 20) -> Executor:
    """The executor of ``--executor kind`` (``local`` or ``dask``)."""
    if kind == "local":
        if scheduler is not None:
            raise StudySpecError("--scheduler is for --executor dask", key="--scheduler")
        return LocalExecutor(workers, max_runs_per_worker)
    if kind == "dask":
        return DaskExecutor(scheduler, workers)
    raise StudySpecError(f"unknown executor {kind!r}", key="--executor", fix="local or dask")
