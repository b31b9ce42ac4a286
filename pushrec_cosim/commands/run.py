"""``pushrec run STUDY.toml [--out DIR] [--json]``: one push-recovery run of a study file.

The study's base run (its design, if any, is ignored: ``pushrec study run`` runs designs)
is simulated in process; the summary is printed (``--json``: the DESIGN.md ``run`` fields)
and, with ``--out``, the time series goes to ``DIR/<key>.parquet`` and the summary to
``DIR/<key>.json`` (each written to a temporary file first, then renamed).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="one push-recovery run of a study file")
    p.add_argument("study", help="a study TOML, e.g. studies/paper/table3.toml")
    p.add_argument("--out", type=Path, help="folder for the time series (Parquet) and summary")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pushrec_cosim.recovery import run_recovery
    from pushrec_cosim.study import load_study
    from pushrec_cosim.study.outcome import jsonable

    study = load_study(args.study)
    resolved = study.base_run()
    result = run_recovery(resolved)
    summary = jsonable(result.summary)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        _atomic_write(args.out / f"{resolved.key}.parquet",
                      lambda p: result.timeseries.to_parquet(p, index=False))
        record = {"study": study.name, "key": resolved.key, "summary": summary,
                  "plans": jsonable(result.plans), "parameters": resolved.to_dict()}
        _atomic_write(args.out / f"{resolved.key}.json",
                      lambda p: p.write_text(json.dumps(record, indent=2)))
    if args.json:
        print_json(summary)
        return 0
    print(f"{study.name}: {'recovered' if summary['recovered'] else 'NOT recovered'}"
          + (f" ({summary['fall_reason']})" if summary["fall_reason"] else ""))
    for k, v in summary.items():
        if k not in ("recovered", "fall_reason"):
            print(f"  {k:<20} {_fmt(v)}")
    return 0


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"
    return str(v)


def _atomic_write(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
