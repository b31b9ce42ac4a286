"""What a worker process does with one run: call the run function, encode the result.

:func:`execute` is the task every executor sends to a worker (a module-level function, so
``spawn``ed processes and Dask workers can import it). It imports the run function once
per process (:func:`import_run_fn`, cached: FMUs or models a run function builds at import
or caches at module level are made once per worker), runs it, and returns a
:class:`Record` whose ``parquet`` bytes are the run's result file. Exceptions become
``failed`` records; nothing escapes.

If the run function's module defines ``init_worker()``, it is called once per worker
process before the first run (e.g. to extract FMUs into a per-process folder).
"""

from __future__ import annotations

import importlib
import io
import json
import os
import time
import traceback
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from pushrec_cosim.config.run import ResolvedRun, canonical_json
from pushrec_cosim.config.versions import RESULT_FORMAT, numerics_version
from pushrec_cosim.errors import PushRecError, StudySpecError
from pushrec_cosim.study.outcome import RunOutcome, split_summary
from pushrec_cosim.study.summary import clean, on_clock, outcome_of

#: Key of the run record in the Parquet file's key-value metadata.
META_KEY = b"pushrec.run"
#: Key of the schema metadata that maps each column to its unit.
UNITS_KEY = b"pushrec.units"
FORMAT = RESULT_FORMAT


@dataclass
class Record:
    """One run's result, ready to store: ``parquet`` (deterministic bytes) + ``measured``."""

    key: str
    status: str  # "done" | "failed"
    reason: str | None
    parquet: bytes
    measured: dict[str, Any] = field(default_factory=dict)
    outcome: str = "failed"  # :func:`pushrec_cosim.study.summary.outcome_of`


def resolve_run_fn(path: str) -> tuple[Any, Any]:
    """``"module:function"`` -> (module, function); StudySpecError if it cannot be imported.

    Does not call the module's ``init_worker`` (the parent process checks the function
    this way before it starts workers).
    """
    module_name, _, attr = path.partition(":")
    if not module_name or not attr:
        raise StudySpecError(f"run function {path!r} is not 'module:function'",
                             key="PUSHREC_RUN_FN", fix="e.g. pushrec_cosim.study.standin:run")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise StudySpecError(f"cannot import the run function {path!r}: {exc}",
                             key="PUSHREC_RUN_FN",
                             fix="set PUSHREC_RUN_FN=module:function (the closed-loop run "
                                 "pushrec_cosim.run:run may not be built yet)") from None
    fn = getattr(module, attr, None)
    if not callable(fn):
        raise StudySpecError(f"{module_name} has no function {attr!r}", key="PUSHREC_RUN_FN",
                             fix="set PUSHREC_RUN_FN=module:function")
    return module, fn


@cache
def import_run_fn(path: str) -> Any:
    """The run function, imported once per process; calls ``init_worker()`` if defined."""
    module, fn = resolve_run_fn(path)
    init = getattr(module, "init_worker", None)
    if callable(init):
        init()
    return fn


def execute(run_fn_path: str, run_json: str, env: dict[str, str] | None = None,
            expected_key: str | None = None, options: dict[str, Any] | None = None) -> Record:
    """Run one resolved run (JSON): ``run_fn(run, **options)`` at ``run_fn_path``.

    ``options``: resolved by the parent (:mod:`pushrec_cosim.study.options`), recorded in
    the result. ``env``: test hooks' variables to set first (the local executor forwards
    the parent's other ``PUSHREC_*`` variables; no option is read from the environment).
    ``expected_key``: the run's key in the study; a worker
    whose code gives another key (another numerics version: a remote worker with other
    code, or the package edited while the study runs) does not run it and returns a
    failed record under the study's key, saying why.
    """
    if env:
        os.environ.update(env)
    run = ResolvedRun.from_json(run_json)
    if expected_key is not None and run.key != expected_key:
        return failed(run, "worker code differs from the study's: this worker's numerics "
                      f"version {numerics_version()} gives run key {run.key}, not "
                      f"{expected_key}; run the study with the same code on every worker",
                      key=expected_key)
    t0 = time.perf_counter()
    try:
        fn = import_run_fn(run_fn_path)
        outcome = fn(run, **(options or {}))
        if not isinstance(outcome, RunOutcome):
            raise TypeError(f"{run_fn_path} returned {type(outcome).__name__}, "
                            "not a RunOutcome")
        return encode(run, "done", None, outcome.summary, outcome.timeseries,
                      wall_s=time.perf_counter() - t0, options=options)
    except PushRecError as exc:
        reason = f"{type(exc).__name__}: {getattr(exc, 'reason', None) or 'error'}: {exc}"
        return failed(run, reason, wall_s=time.perf_counter() - t0, options=options)
    except Exception as exc:  # a bug in the run function: record it, keep the study going
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {tb[-1].filename}:{tb[-1].lineno}" if tb else ""
        return failed(run, f"worker crashed: {type(exc).__name__}: {exc}{where}",
                      wall_s=time.perf_counter() - t0, options=options)


def failed(run: ResolvedRun, reason: str, *, wall_s: float | None = None,
           key: str | None = None, options: dict[str, Any] | None = None) -> Record:
    """A failed record: every run field ``None``, no time series."""
    return encode(run, "failed", " ".join(reason.split()), {}, None, wall_s=wall_s, key=key,
                  options=options)


def encode(run: ResolvedRun, status: str, reason: str | None, summary: dict[str, Any],
           timeseries: Any, *, wall_s: float | None = None, key: str | None = None,
           options: dict[str, Any] | None = None) -> Record:
    """The Parquet bytes of a run.

    Its time series, and in the file's key-value metadata (``pushrec.run``) the canonical
    JSON of key, parameters, status, reason, the run function's options (if any) and the
    deterministic summary (times on the controller clock, floats without noise:
    :mod:`pushrec_cosim.study.summary`). Measured times go to ``Record.measured``.
    """
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    det, measured = split_summary(summary)
    det = clean(on_clock(det, run.method.controller_period))
    measured = clean(measured)
    if measured.get("wall_time_s") is None and wall_s is not None and status == "failed":
        measured["wall_time_s"] = clean(wall_s)
    ts = timeseries if timeseries is not None else pd.DataFrame({"t [s]": []}, dtype=float)
    if not isinstance(ts, pd.DataFrame):
        raise TypeError("RunOutcome.timeseries must be a pandas DataFrame")
    table = with_units(pa.Table.from_pandas(ts.reset_index(drop=True), preserve_index=False))
    key = run.key if key is None else key
    meta = {"format": FORMAT, "numerics": numerics_version(), "key": key,
            "status": status, "reason": reason,
            "summary": det, "params": run.to_dict()}
    if options:
        meta["options"] = options
    table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                           META_KEY: canonical_json(meta).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf, compression="zstd")
    return Record(key, status, reason, buf.getvalue(), measured, outcome_of(status, det))


def with_units(table: Any) -> Any:
    """``table`` with the units of its ``name [unit]`` columns in its metadata.

    Each such field has ``unit`` in its own metadata, and the schema has the map column ->
    unit under ``pushrec.units``.
    """
    import pyarrow as pa

    from pushrec_cosim.recovery.columns import units_of

    units = units_of(table.column_names)
    if not units:
        return table
    fields = [f.with_metadata({"unit": units[f.name]}) if f.name in units else f
              for f in table.schema]
    meta = {**(table.schema.metadata or {}), UNITS_KEY: canonical_json(units).encode()}
    return table.cast(pa.schema(fields, metadata=meta))


def read_meta(path: Any) -> dict[str, Any]:
    """The ``pushrec.run`` metadata of a result file (reads the footer only)."""
    import pyarrow.parquet as pq

    return json.loads(pq.read_schema(path).metadata[META_KEY])
