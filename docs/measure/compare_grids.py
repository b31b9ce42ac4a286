"""Compare two results folders of the same study run by two trees, run by run.

    python docs/measure/compare_grids.py DIR_A DIR_B

Runs are matched by their resolved parameters. For every pair: the summary (outcome,
limb, every plan's P, margins, limb choice, reasons...) without its wall-clock fields
(:data:`WALL_CLOCK`), compared for equality to the bit, and every numeric time-series
column (largest absolute difference). Prints one line per differing run, a total and the
medians of the runs' ``offline_time_s`` (``runs/<key>.timing.json``) in both folders;
exit code 1 if any run differs or is missing.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq


def _runs(folder: Path) -> dict[str, tuple[dict, object]]:
    out = {}
    for f in sorted((folder / "runs").glob("*.parquet")):
        t = pq.read_table(f)
        meta = json.loads(t.schema.metadata[b"pushrec.run"])
        timing = f.with_name(f.name.removesuffix(".parquet") + ".timing.json")
        meta["_offline"] = (json.loads(timing.read_text()).get("offline_time_s")
                            if timing.is_file() else None)
        out[json.dumps(meta["params"], sort_keys=True)] = (meta, t)
    return out


#: Summary keys that hold wall-clock measurements, not results.
WALL_CLOCK = ("timings", "solve_time", "solve_time_s", "offline_time_s", "wall_time_s",
              "real_time_factor")


def _strip(x):
    """The summary without wall-clock fields."""
    if isinstance(x, dict):
        return {k: _strip(v) for k, v in x.items() if k not in WALL_CLOCK}
    if isinstance(x, list):
        return [_strip(v) for v in x]
    return x


def _first_diff(a, b, path=""):
    if type(a) is not type(b):
        return f"{path}: {a!r} != {b!r}"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{path}.{k}: only in one"
            d = _first_diff(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} != {len(b)}"
        for i, (u, v) in enumerate(zip(a, b, strict=True)):
            d = _first_diff(u, v, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def main(a_dir: str, b_dir: str) -> int:
    """Compare the folders (module docstring); the exit code."""
    a, b = _runs(Path(a_dir)), _runs(Path(b_dir))
    common = sorted(set(a) & set(b))
    bad, worst = 0, 0.0
    for k in common:
        (ma, ta), (mb, tb) = a[k], b[k]
        d = _first_diff(_strip(ma["summary"]), _strip(mb["summary"]))
        cols = ta.column_names
        if ta.num_rows != tb.num_rows or cols != tb.column_names:
            d = d or f"series shape {ta.num_rows} != {tb.num_rows}"
            series = np.inf
        else:
            series = max((float(np.nanmax(np.abs(
                np.asarray(ta[c].to_numpy(zero_copy_only=False), float)
                - np.asarray(tb[c].to_numpy(zero_copy_only=False), float)), initial=0.0))
                for c in cols if ta[c].type.num_fields == 0
                and str(ta[c].type) in ("double", "float", "int64", "int32", "bool")),
                default=0.0)
        worst = max(worst, series)
        if d or series > 0.0:
            bad += 1
            print(f"{ma['key']} / {mb['key']}: {d or ''} series max |diff| {series:.3g}")
    print(f"{len(common)} runs matched ({len(a)} / {len(b)} in the folders), {bad} differ; "
          f"largest time-series difference {worst:.3g}")
    for name, runs in ((a_dir, a), (b_dir, b)):
        off = [m["_offline"] for m, _ in runs.values() if m["_offline"] is not None]
        if off:
            print(f"{name}: offline_time_s median {np.median(off) * 1e3:.1f} ms, "
                  f"p90 {np.quantile(off, 0.9) * 1e3:.1f} ms over {len(off)} runs")
    return 1 if bad or len(common) != len(a) or len(a) != len(b) else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
