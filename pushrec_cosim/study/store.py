"""The results folder: one atomic file per run, keyed by the run's hash.

Layout of ``DIR``::

    study.toml            the resolved study (every default written out), for people
    study.json            the run index: study name, run function, what made it
                          (``made_by``), factors, and each design point's key and factor
                          values (a run's parameters are in its result file)
    runs/<key>.parquet    one run: time series; key, parameters, status, reason and the
                          deterministic summary as JSON in the key-value metadata
                          ("pushrec.run"). Identical bytes for identical runs.
    runs/<key>.timing.json  the measured times of that run (offline_time_s, wall_time_s,
                          real_time_factor): not deterministic, so kept apart
    results.parquet       all finished runs' rows (:func:`load`), written at the end
    .lock                 held (flock) while a `study run` writes here

Every file is written to a temporary name in the same folder, flushed, fsynced and
``os.replace``d; the timing sidecar is written before the Parquet file, and a run is
*finished* exactly when ``runs/<key>.parquet`` exists. A killed study leaves at most
``*.tmp`` files, which the next run deletes.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal, overload

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.outcome import MEASURED_FIELDS, RUN_FIELDS
from pushrec_cosim.study.summary import count, outcome_of
from pushrec_cosim.study.worker import Record, read_meta

INDEX = "study.json"


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the whole new one."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Store:
    """A results folder (see the module docstring)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.runs_dir = self.root / "runs"

    # -- writing --------------------------------------------------------------------
    @contextmanager
    def locked(self) -> Iterator[None]:
        """Create the folder and hold its lock (StudySpecError if another run holds it)."""
        try:
            self.runs_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StudySpecError(f"cannot create the results folder: {exc.strerror or exc}",
                                 file=str(self.root), fix="give a folder you can write"
                                 ) from None
        with open(self.root / ".lock", "w") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise StudySpecError("another `pushrec study run` is writing here",
                                     file=str(self.root),
                                     fix="wait for it or use another --out") from None
            for tmp in self.runs_dir.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)
            for tmp in self.root.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)
            yield

    def write_index(self, index: dict[str, Any], study_toml: str,
                    runs: Iterable[dict[str, Any]] | None = None) -> None:
        """Write ``study.json`` and ``study.toml`` (refused over another run function's results).

        ``runs``: the index's run entries, written one by one (a large design is never held
        in memory); default ``index["runs"]``.
        """
        old = self.read_index(missing_ok=True)
        if old is not None and old.get("run_fn") != index["run_fn"]:
            raise StudySpecError(
                f"results made by run function {old.get('run_fn')!r}, this study uses "
                f"{index['run_fn']!r}", file=str(self.root / INDEX),
                fix="use another --out folder (results of different run functions must "
                    "not mix)")
        write_atomic(self.root / "study.toml", study_toml.encode())
        header = {k: v for k, v in index.items() if k != "runs"}
        entries = index.get("runs", []) if runs is None else runs
        path = self.root / INDEX
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with open(tmp, "w") as f:
            f.write(json.dumps(header, indent=1)[:-2] + ',\n "runs": [')
            for i, entry in enumerate(entries):
                f.write(("\n  " if i == 0 else ",\n  ") + json.dumps(entry))
            f.write("\n ]\n}\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)

    def write(self, record: Record) -> None:
        """Store one run: timing sidecar first, then the Parquet file (the commit)."""
        write_atomic(self.runs_dir / f"{record.key}.timing.json",
                     (json.dumps(record.measured, sort_keys=True) + "\n").encode())
        write_atomic(self.runs_dir / f"{record.key}.parquet", record.parquet)

    # -- reading --------------------------------------------------------------------
    @overload
    def read_index(self, *, missing_ok: Literal[False] = ...) -> dict[str, Any]: ...

    @overload
    def read_index(self, *, missing_ok: bool) -> dict[str, Any] | None: ...

    def read_index(self, *, missing_ok: bool = False) -> dict[str, Any] | None:
        """The folder's ``study.json`` (None if missing and ``missing_ok``)."""
        p = self.root / INDEX
        if not p.is_file():
            if missing_ok:
                return None
            raise StudySpecError("not a study results folder (no study.json)",
                                 file=str(self.root),
                                 fix="give the --out folder of a `pushrec study run`")
        try:
            index = json.loads(p.read_text())
            if not isinstance(index, dict) or not isinstance(index.get("runs"), list):
                raise ValueError("no run list")
        except (OSError, ValueError) as exc:
            raise StudySpecError(f"study.json cannot be read: {exc}", file=str(p),
                                 fix="run the study again into this folder with --force, "
                                     "or give another folder") from None
        return index

    def path(self, key: str) -> Path:
        """The result file of run ``key``."""
        return self.runs_dir / f"{key}.parquet"

    def finished(self) -> set[str]:
        """Keys of the runs with a result file."""
        return {p.stem for p in self.runs_dir.glob("*.parquet")} if self.runs_dir.is_dir() \
            else set()

    def meta(self, key: str) -> dict[str, Any]:
        """The ``pushrec.run`` metadata of run ``key``'s result file."""
        return read_meta(self.path(key))

    def measured(self, key: str) -> dict[str, Any]:
        """The measured times of run ``key`` (None each if not recorded)."""
        p = self.runs_dir / f"{key}.timing.json"
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return dict.fromkeys(MEASURED_FIELDS)

    def status(self) -> dict[str, Any]:
        """Counts of done / failed / pending runs and of outcomes, of this folder's study.

        ``outcomes``: ``{outcome: n}`` over the finished runs
        (:mod:`pushrec_cosim.study.summary`; a failed record counts as ``failed``).
        """
        index = self.read_index()
        finished = self.finished()
        counts = {"done": 0, "failed": 0, "pending": 0}
        failed: list[dict[str, Any]] = []
        outcomes: list[str] = []
        for entry in index["runs"]:
            key = entry["key"]
            if key not in finished:
                counts["pending"] += 1
                continue
            meta = self.meta(key)
            counts[meta["status"]] += 1
            outcomes.append(outcome_of(meta["status"], meta.get("summary")))
            if meta["status"] == "failed":
                failed.append({"key": key, "point": entry["point"], "reason": meta["reason"]})
        return {"study": index["name"], "dir": str(self.root), "total": len(index["runs"]),
                **counts, "outcomes": count(outcomes), "failed_runs": failed}

    def rows(self) -> list[dict[str, Any]]:
        """One row per finished run of the index (see :func:`pushrec_cosim.study.load`)."""
        index = self.read_index()
        finished = self.finished()
        rows = []
        for i, entry in enumerate(index["runs"]):
            key = entry["key"]
            if key not in finished:
                continue
            meta = self.meta(key)
            row: dict[str, Any] = {"key": key, "point": i, "status": meta["status"],
                                   "reason": meta["reason"]}
            params = entry.get("params") or flat_params(meta.get("params") or {})
            row.update({f: params.get(f) for f in index["factors"]})
            summary = meta["summary"]
            measured = self.measured(key)
            for f in RUN_FIELDS:
                row[f] = measured.get(f) if f in MEASURED_FIELDS else summary.get(f)
            row["outcome"] = outcome_of(meta["status"], summary)  # "failed" for a failed run
            row.update({k: v for k, v in summary.items() if k not in RUN_FIELDS and k not in row})
            row.update({k: v for k, v in params.items() if k not in row})
            rows.append(row)
        return rows


def flat_params(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A run's nested parameters as ``{dotted key: value}`` (the environment spec left out)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        if k == "environment_spec":
            continue
        if isinstance(v, dict):
            out.update(flat_params(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out
