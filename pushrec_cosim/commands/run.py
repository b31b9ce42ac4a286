"""``pushrec run STUDY.toml [--out DIR] [--json]``: one push-recovery run of a study file.

The study's base run (its design, if any, is ignored: ``pushrec study run`` runs designs)
is simulated through the FMUs (``--backend fmu``, the default; ``--fmu-dir`` gives the
FMUs, else they are built once into a cache) or in process (``--backend inprocess``, the
same trajectories); the summary is printed (``--json``: the DESIGN.md ``run`` fields) and, with
``--out``, recorded in the study layer's results format (``DIR/runs/<key>.parquet``,
written atomically) so that ``pushrec report DIR`` and ``pushrec study status DIR`` read it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec run`` to the sub-command parsers."""
    p = sub.add_parser("run", help="one push-recovery run of a study file")
    p.add_argument("study", help="a study TOML, e.g. studies/paper/table3.toml")
    p.add_argument("--out", type=Path, help="folder for the time series (Parquet) and summary")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--backend", choices=("fmu", "inprocess"), default="fmu",
                   help="fmu (default): through the FMUs; inprocess: the plain loop")
    p.add_argument("--fmu-dir", type=Path, default=None,
                   help="folder with Plant.fmu, Controller.fmu, Planner.fmu "
                        "(default: built on first use into a cache)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec run``: simulate the study's base run, print (and with ``--out`` record) it."""
    from pushrec_cosim.run import run as run_fn
    from pushrec_cosim.study import load_study
    from pushrec_cosim.study.outcome import jsonable

    study = load_study(args.study)
    resolved = study.base_run()
    outcome = run_fn(resolved, backend=args.backend, fmu_dir=args.fmu_dir)
    if args.out is not None:
        _record(study, resolved, outcome, args.out)
    summary = {k: v for k, v in jsonable(outcome.summary).items() if k != "plans"}
    if args.json:
        print_json(summary)
        return 0
    print(f"{study.name}: {'recovered' if summary['recovered'] else 'NOT recovered'}"
          + (f" ({summary['fall_reason']})" if summary["fall_reason"] else ""))
    for k, v in summary.items():
        if k not in ("recovered", "fall_reason"):
            print(f"  {k:<20} {_fmt(v)}")
    return 0


def _record(study, resolved, outcome, out: Path) -> None:
    """Write the run as a one-run study into ``out`` (same files as ``pushrec study run``)."""
    from pushrec_cosim.study.runner import study_index
    from pushrec_cosim.study.store import Store
    from pushrec_cosim.study.worker import encode

    store = Store(out)
    with store.locked():
        index = study_index(study, study.run_fn())
        index["runs"] = [r for r in index["runs"] if r["key"] == resolved.key][:1] or [
            {"key": resolved.key, "point": {}, "params": resolved.flat()}]
        store.write_index(index, study.to_toml())
        store.write(encode(resolved, "done", None, outcome.summary, outcome.timeseries))


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"
    return str(v)
