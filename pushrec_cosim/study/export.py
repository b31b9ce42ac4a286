"""Export a results folder's runs to CSV or MATLAB files (``pushrec export``).

The source is a results folder (``pushrec run --out`` or ``pushrec study run --out``) or
one run's file (``runs/<key>.parquet``). Every input is read and checked before anything
is written; each output file is written atomically, so a refused export writes nothing.

* CSV (``--csv DIR``): ``DIR/<key>.csv`` per run with a time series, its header the
  column names with units (``q.left_knee [rad]``, :mod:`pushrec_cosim.recovery.columns`),
  and ``DIR/runs.csv``: one row per run (key, status, outcome, factors, summary; vectors
  and records as JSON text; the planner's ``plans`` are left out, they stay in the
  Parquet metadata and :func:`pushrec_cosim.study.load`).
* MAT (``--mat FILE``, MATLAB 5, ``scipy.io.savemat``): ``study`` (the name) and
  ``runs``, a cell array with one struct per run: ``key``, ``status``, ``outcome``,
  ``reason``, ``summary_json`` and ``params_json`` (the full summary and resolved
  parameters as JSON text), ``columns`` (cell of the column names), ``data`` (rows x
  columns, double), ``ts`` (the same columns as nested fields of column vectors:
  ``ts.q.left_knee``, ``ts.com.x``, ``ts.force.left_foot.z``) and ``units`` (the same
  nesting with each column's unit: ``units.q.left_knee = 'rad'``).
"""

from __future__ import annotations

import io
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.study.store import write_atomic

#: Summary fields left out of ``runs.csv`` (large records; see the module docstring).
CSV_LEFT_OUT = ("plans",)


@dataclass
class ExportRun:
    """One run to export: its summary fields and time series (empty for a failed run)."""

    key: str
    status: str
    reason: str | None
    row: dict[str, Any]
    frame: pd.DataFrame
    meta: dict[str, Any] = field(default_factory=dict)


def collect(source: str | Path, run: str | None = None) -> tuple[str, list[ExportRun]]:
    """(study name, runs) of a results folder or a run file; ``run``: a key or its prefix.

    Raises:
        StudySpecError: no such folder or file, not a results folder, no finished run,
            no run matching ``run``, or an unreadable run file.
    """
    from pushrec_cosim.report.data import read_results
    from pushrec_cosim.study.results import load_timeseries
    from pushrec_cosim.study.worker import read_meta

    p = Path(source)
    if p.is_file() and p.suffix == ".parquet" and p.parent.name == "runs":
        root, keys = p.parent.parent, {p.stem}
    elif p.is_file():
        raise StudySpecError("not a results folder or a run file", file=str(p),
                             fix="give a results folder or its runs/<key>.parquet")
    else:
        root, keys = p, None
    res = read_results(root)
    rows = [r for r in res.runs.to_dict("records") if keys is None or r["key"] in keys]
    if run is not None:
        rows = [r for r in rows if str(r["key"]).startswith(run)]
        if not rows:
            raise StudySpecError(f"no finished run whose key starts with {run!r}",
                                 file=str(root), key="--run",
                                 fix=f"pick a key from `pushrec study status {root}`")
    if not rows:
        raise StudySpecError("this run is not in the folder's index", file=str(p),
                             fix="give the results folder instead")
    out = []
    for r in rows:
        key = str(r["key"])
        try:
            frame = load_timeseries(root, key)
            meta = read_meta(res.root / "runs" / f"{key}.parquet")
        except (OSError, ValueError, KeyError) as exc:
            raise StudySpecError(f"cannot read run {key}: {exc}",
                                 file=str(root / "runs" / f"{key}.parquet"),
                                 fix="re-run the study to rewrite it") from None
        reason = None if pd.isna(r.get("reason")) else str(r.get("reason"))
        out.append(ExportRun(key, str(r["status"]), reason, r, frame, meta))
    return res.name, out


def _json_cell(x: Any) -> Any:
    if isinstance(x, list | dict | tuple | np.ndarray):
        return json.dumps(x.tolist() if isinstance(x, np.ndarray) else x,
                          default=_json_default)
    return x


def _json_default(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def csv_files(runs: list[ExportRun]) -> dict[str, bytes]:
    """File name -> CSV bytes: ``<key>.csv`` per run with samples, and ``runs.csv``."""
    files = {f"{r.key}.csv": r.frame.to_csv(index=False).encode()
             for r in runs if len(r.frame.columns) and len(r.frame)}
    table = pd.DataFrame([{k: _json_cell(v) for k, v in r.row.items() if k not in CSV_LEFT_OUT}
                          for r in runs])
    files["runs.csv"] = table.to_csv(index=False).encode()
    return files


_FIELD = re.compile(r"\W")


def _field(part: str) -> str:
    """A MATLAB field name for one part of a label (letters, digits, _; a letter first)."""
    f = _FIELD.sub("_", part)
    return f if f[:1].isalpha() else f"x{f}"


def _nest(columns: list[str], values: list[Any]) -> dict[str, Any]:
    """``{"q": {"left_knee": v}}`` from labels ``q.left_knee``.

    A label that would replace a branch (or the reverse) is left out of the tree (it stays
    in ``columns`` and ``data``).
    """
    tree: dict[str, Any] = {}
    for c, v in zip(columns, values, strict=True):
        *path, leaf = (_field(x) for x in C.split(c)[0].split("."))
        node = tree
        for part in path:
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                break
            node = nxt
        else:
            if leaf not in node:
                node[leaf] = v
    return tree


def mat_struct(r: ExportRun) -> dict[str, Any]:
    """The MAT struct of one run (module docstring)."""
    cols = [str(c) for c in r.frame.columns]
    data = r.frame.to_numpy(dtype=float) if cols else np.zeros((0, 0))
    units = [C.split(c)[1] or "" for c in cols]
    return {"key": r.key, "status": r.status, "outcome": str(r.row.get("outcome") or ""),
            "reason": r.reason or "",
            "summary_json": json.dumps(r.meta.get("summary", {}), default=_json_default),
            "params_json": json.dumps(r.meta.get("params", {}), default=_json_default),
            "columns": np.array(cols, dtype=object).reshape(1, -1),
            "data": data,
            "ts": _nest(cols, [data[:, i].reshape(-1, 1) for i in range(len(cols))]),
            "units": _nest(cols, units)}


def mat_bytes(study: str, runs: list[ExportRun]) -> bytes:
    """The MAT file (MATLAB 5, compressed) of ``runs`` (module docstring)."""
    from scipy.io import savemat

    cell = np.empty((1, len(runs)), dtype=object)
    for i, r in enumerate(runs):
        cell[0, i] = mat_struct(r)
    buf = io.BytesIO()
    savemat(buf, {"study": study, "runs": cell}, do_compression=True,
            long_field_names=True, oned_as="column")
    return buf.getvalue()


def export(source: str | Path, *, csv_dir: str | Path | None = None,
           mat: str | Path | None = None, run: str | None = None) -> dict[str, Any]:
    """Export ``source`` (module docstring); returns ``{study, runs, files}``."""
    study, runs = collect(source, run)
    written: list[str] = []
    outputs: list[tuple[Path, bytes]] = []
    if csv_dir is not None:
        d = Path(csv_dir)
        outputs += [(d / name, data) for name, data in csv_files(runs).items()]
    if mat is not None:
        outputs.append((Path(mat), mat_bytes(study, runs)))
    for path, data in outputs:  # everything computed: now write
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, data)
        written.append(str(path))
    return {"study": study, "runs": len(runs),
            "with_time_series": sum(1 for r in runs if len(r.frame)), "files": written}
