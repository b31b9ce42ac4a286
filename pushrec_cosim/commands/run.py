"""``pushrec run STUDY.toml [--out DIR] [--json]``: one push-recovery run of a study file.

The study's base run is simulated through the FMUs (``--backend fmu``, the default, or
``$PUSHREC_BACKEND``; ``--fmu-dir`` or ``$PUSHREC_FMU_DIR`` gives the FMUs, else they are
built once into a cache) or in process (``--backend inprocess``, the same trajectories); the
summary is printed (``--json``: the DESIGN.md ``run`` fields and ``outcome``) and, with
``--out``, recorded in the study layer's results format (``DIR/runs/<key>.parquet``,
written atomically) so that ``pushrec report DIR`` and ``pushrec study status DIR`` read it.
A study file with a ``[design]`` is refused (``pushrec study run`` runs designs), and so is
an ``--out`` that is a file, not writable, or a folder of another study or of ``pushrec
study run`` (``--force`` takes it over), all before anything is simulated. If the folder
cannot take the result after the run, the summary is still printed and the result kept in a
rescue folder (exit 2, one line saying where).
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
    p.add_argument("--force", action="store_true",
                   help="write into a folder that holds another study's results")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--backend", choices=("fmu", "inprocess"), default=None,
                   help="fmu (default, or $PUSHREC_BACKEND): through the FMUs; inprocess: "
                        "the plain loop")
    p.add_argument("--fmu-dir", type=Path, default=None,
                   help="folder with Plant.fmu, Controller.fmu, Planner.fmu "
                        "(default $PUSHREC_FMU_DIR, else built on first use into a cache)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec run``: simulate the study's base run, print (and with ``--out`` record) it."""
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.run import run as run_fn
    from pushrec_cosim.study import load_study
    from pushrec_cosim.study.designs import design_size
    from pushrec_cosim.study.options import DEFAULT_RUN_FN, run_options
    from pushrec_cosim.study.outcome import jsonable
    from pushrec_cosim.study.outdir import MADE_BY_RUN, check_out_dir
    from pushrec_cosim.study.summary import clean, on_clock, outcome_of

    study = load_study(args.study, base_only=True)
    if study.spec.design is not None:
        n = design_size(study.spec.design, file=str(args.study))
        raise StudySpecError(
            f"the study has a design of {n} runs; `pushrec run` runs one run", file=str(args.study),
            key="design", fix=f"run the design with `pushrec study run {args.study}`, or "
                              "remove [design] to run the base study alone")
    options = run_options(DEFAULT_RUN_FN, backend=args.backend, fmu_dir=args.fmu_dir)
    if args.out is not None:
        check_out_dir(args.out, study=study.name, made_by=MADE_BY_RUN, force=args.force)
    resolved = study.base_run()
    outcome = run_fn(resolved, **options)
    error = _record(study, resolved, outcome, args.out, options) if args.out else None
    summary = {k: v for k, v in jsonable(outcome.summary).items() if k != "plans"}
    summary = clean(on_clock(summary, resolved.method.controller_period))
    summary.setdefault("outcome", outcome_of("done", summary))
    if args.json:
        print_json(summary)
    else:
        print(f"{study.name}: {summary['outcome']}"
              + (f" ({summary['fall_reason']})" if summary["fall_reason"] else ""))
        for k, v in summary.items():
            if k not in ("recovered", "fall_reason", "outcome"):
                print(f"  {k:<20} {_fmt(v)}")
    if error is not None:
        raise error
    return 0


def _record(study, resolved, outcome, out: Path, options: dict):
    """Write the run as a one-run study into ``out``: the result first, then the index.

    Returns the error to raise (after the summary is printed) if the folder cannot take
    it; the result is then kept in the rescue folder.
    """
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.study.outdir import MADE_BY_RUN, rescue_dir
    from pushrec_cosim.study.runner import study_index
    from pushrec_cosim.study.store import Store
    from pushrec_cosim.study.worker import encode

    record = encode(resolved, "done", None, outcome.summary, outcome.timeseries,
                    options=options)
    store = Store(out)
    try:
        with store.locked():
            store.write(record)
            index = study_index(study, "pushrec_cosim.run:run", made_by=MADE_BY_RUN)
            store.write_index(index, study.to_toml(),
                              runs=[{"key": resolved.key, "point": {}}])
        return None
    except (OSError, StudySpecError) as exc:  # disk full, permissions, the folder's lock
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        try:
            Store(rescue_dir(study.name).parent).write(record)
            kept = f"the result is kept in {rescue_dir(study.name)}"
        except OSError:
            kept = "the result could not be kept anywhere (the summary is printed)"
        return StudySpecError(f"cannot write the result: {why}; {kept}", file=str(out),
                              key="--out", fix="fix the folder and run it again")


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list) and all(isinstance(x, int | float) for x in v):
        return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"
    return str(v)
