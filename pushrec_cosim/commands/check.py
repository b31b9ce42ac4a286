"""``pushrec check [STUDY.toml ...] [--json]``: the published results as a regression gate.

For each study file with a ``[reference]`` (default: ``studies/paper/table*.toml``), run
it into ``RESULTS/<study name>/`` (default ``results/``, git-ignored), reusing finished
runs (:func:`pushrec_cosim.study.run_study` skips them; ``--rerun`` runs them again, e.g.
after the code changed), compare every referenced quantity with its tolerance
(:mod:`pushrec_cosim.report.comparison`: vectors per axis, absolute tolerance), print the
table and the runs' outcomes (recovered, fell, ..., failed), and exit **1 on any miss**, 0
when every value is within tolerance, 2 for bad input (a study without ``[reference]`` is
bad input). ``--json`` gives per study ``outcomes`` and ``failed_runs`` too.
``--html/--pdf`` also write the report of the checked studies (the main job: ``pushrec
check --html reports/paper.html --pdf reports/paper.pdf``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pushrec_cosim.cli import print_json
from pushrec_cosim.commands.report import add_report_options, check_report_files, report_options

PAPER_DIR = Path(__file__).resolve().parents[2] / "studies" / "paper"


def default_studies() -> list[Path]:
    """The paper's study files checked when none is given (``studies/paper/table*.toml``)."""
    return sorted(PAPER_DIR.glob("table*.toml"))


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec check`` to the sub-command parsers."""
    p = sub.add_parser("check", help="compare the studies with their [reference] (exit 1 on "
                                     "a miss)")
    p.add_argument("studies", nargs="*", type=Path, metavar="STUDY.toml",
                   help="study files with a [reference] (default: studies/paper/table*.toml)")
    p.add_argument("--results", type=Path, default=Path("results"), metavar="DIR",
                   help="where the studies' results are kept, one folder per study name "
                        "(default: results/)")
    p.add_argument("--rerun", action="store_true",
                   help="run every run again instead of reusing finished ones")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    add_report_options(p, required_html=False)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec check``: run the studies, compare with their references; 1 on any miss."""
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.report.comparison import all_ok, compare_results, format_table
    from pushrec_cosim.report.data import read_results
    from pushrec_cosim.study import load_study, run_study
    from pushrec_cosim.study.outdir import MADE_BY_STUDY, check_out_dir
    from pushrec_cosim.study.summary import format_counts

    files = args.studies or default_studies()
    if not files:
        raise StudySpecError("no study to check", file=str(PAPER_DIR),
                             fix="give study files with a [reference] section")
    studies = [load_study(f) for f in files]
    for f, s in zip(files, studies, strict=True):
        if not s.reference:
            raise StudySpecError("the study has no [reference] section", file=str(f),
                                 key="reference", fix="add published values and tolerances "
                                 "or leave this study out of `pushrec check`")
    check_report_files(args)
    for s in studies:  # every folder checked before the first study runs
        check_out_dir(args.results / s.name, study=s.name, made_by=MADE_BY_STUDY,
                      key="--results")
    dirs: list[Path] = []
    results: list[dict[str, Any]] = []
    for s in studies:
        out = args.results / s.name
        if args.rerun:
            _forget(s, out)
        ran = run_study(s, out, workers=args.workers, progress=not args.json)
        dirs.append(out)
        results.append({"study": s.name, "file": str(s.file), "dir": str(out),
                        "outcomes": ran["outcomes"], "failed_runs": ran["failed"],
                        "rows": compare_results(read_results(out))})
    rows = [r for x in results for r in x["rows"]]
    ok = all_ok(rows)
    report = None
    if args.html is not None or args.pdf is not None:
        from pushrec_cosim.report import write_report

        report = write_report(dirs, html=args.html, pdf=args.pdf, **report_options(args))
    if args.json:
        print_json({"ok": ok, "n_checked": len(rows), "n_miss": sum(not r.ok for r in rows),
                    "studies": [{"study": x["study"], "file": x["file"], "dir": x["dir"],
                                 "ok": all_ok(x["rows"]), "outcomes": x["outcomes"],
                                 "failed_runs": x["failed_runs"],
                                 "rows": [r.to_json() for r in x["rows"]]} for x in results],
                    "report": report})
    else:
        print(format_table(rows))
        for x in results:
            print(f"{x['study']}: {format_counts(x['outcomes'])}")
        n_miss = sum(not r.ok for r in rows)
        print(f"\n{len(rows) - n_miss} of {len(rows)} referenced values within tolerance: "
              + ("OK" if ok else f"{n_miss} MISS"))
        if report:
            for k in ("html", "pdf"):
                if report[k]:
                    sys.stderr.write(f"wrote {report[k]}\n")
    return 0 if ok else 1


def _forget(study, out: Path) -> None:
    """Remove this study's finished runs from ``out`` (``--rerun``), nothing else."""
    runs = out / "runs"
    for _, key in study.iter_keys():
        for p in (runs / f"{key}.parquet", runs / f"{key}.timing.json"):
            p.unlink(missing_ok=True)
