"""The combined results of a study folder as one :class:`pandas.DataFrame`.

``load(DIR)`` has one row per finished run, in design order, with the columns ``key``,
``point`` (design point index), ``status`` ("done" | "failed"), ``reason``, the design's
factors (dotted keys, e.g. ``method.step_time``), the run fields (``recovered`` ... vectors
as lists, ``None`` where not applicable), any extra summary fields of the run function,
and every other resolved parameter (dotted keys). ``df.attrs["factors"]`` lists the
factors. ``load_timeseries(DIR, key)`` is one run's time series (columns named by quantity,
joint and unit: ``q.left_knee [rad]``, ``com.x [m]``). ``outcome`` is the run's
outcome class (``failed`` for a failed run).
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from pushrec_cosim.study.store import Store, write_atomic


def load(root: str | Path) -> pd.DataFrame:
    """All finished runs of the study in ``root`` (see the module docstring)."""
    store = Store(root)
    index = store.read_index()
    df = pd.DataFrame(store.rows())
    if df.empty:
        df = pd.DataFrame(columns=["key", "point", "status", "reason", *index["factors"]])
    df.attrs["factors"] = list(index["factors"])
    df.attrs["study"] = index["name"]
    return df


def load_timeseries(root: str | Path, key: str) -> pd.DataFrame:
    """The time series of run ``key`` (empty for a failed run).

    Columns ``<quantity>.<joint or axis> [unit]`` (:mod:`pushrec_cosim.recovery.columns`);
    a file of result format 3 (``q_0``, ``com_x`` ...) is read under the same names.
    """
    frame = read_parquet(Store(root).path(key))
    if "q_0" in frame.columns:
        from pushrec_cosim.model.vh import build_vh
        from pushrec_cosim.recovery.columns import upgrade_legacy

        frame = upgrade_legacy(frame, build_vh().joint_names)
    return frame


def read_parquet(path: str | Path) -> pd.DataFrame:
    """A Parquet file as a DataFrame, read by pyarrow from the path.

    Not ``pd.read_parquet(path)``: pandas opens a local path as a Python file object,
    which pyarrow reads in its IO threads; one of them can still hold the file when the
    interpreter exits and aborts it ("terminate called without an active exception",
    exit 134; apache/arrow#34314). ``docs/results.md`` says how to read with pandas.
    """
    import pyarrow.parquet as pq

    return pq.read_table(str(path)).to_pandas()


def write_results(root: str | Path) -> Path:
    """Write ``root/results.parquet`` (the rows of :func:`load`) atomically."""
    import io

    df = load(root)
    df.attrs = {}
    buf = io.BytesIO()
    try:
        df.to_parquet(buf, index=False)
    except (TypeError, ValueError):  # an extra summary field of mixed types (ArrowInvalid is
        buf = io.BytesIO()           # a ValueError): store such columns as JSON text
        df = df.copy()
        for col in [c for c in df.columns if df[c].dtype.kind == "O" and not _arrow_ok(df[c])]:
            df[col] = [None if v is None else json.dumps(v) for v in df[col]]
        df.to_parquet(buf, index=False)
    path = Path(root) / "results.parquet"
    write_atomic(path, buf.getvalue())
    return path


def _arrow_ok(column: pd.Series) -> bool:
    import pyarrow as pa

    try:
        pa.array(column, from_pandas=True)
    except (TypeError, ValueError):
        return False
    return True
