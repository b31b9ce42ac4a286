"""``pushrec report DIR [DIR ...] --html FILE [--pdf FILE]``: HTML/PDF report of results.

Each DIR is a results folder (``pushrec study run --out DIR`` or ``pushrec run --out DIR``);
several folders give one report (the paper report: the three paper studies). The HTML is
self-contained (figures embedded as PNG); the PDF is WeasyPrint's rendering of the same
HTML. Exit 0 when written (whatever the comparison with the paper says: ``pushrec check``
is the regression gate), 2 for a missing or empty folder (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec report`` to the sub-command parsers."""
    p = sub.add_parser("report", help="HTML/PDF report of one or more results folders")
    add_report_options(p, required_html=False)
    p.add_argument("dirs", nargs="+", type=Path, metavar="DIR", help="results folders")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def add_report_options(p: argparse.ArgumentParser, required_html: bool) -> None:
    """Add the report's options (``--html``, ``--pdf``, ``--title``, ``--no-...``) to ``p``."""
    p.add_argument("--html", type=Path, required=required_html, metavar="FILE",
                   help="write the HTML report here (e.g. reports/paper.html)")
    p.add_argument("--pdf", type=Path, metavar="FILE", help="also write the PDF here")
    p.add_argument("--title", help="report title")
    p.add_argument("--no-keyframes", action="store_true",
                   help="do not render the VH keyframes (faster)")
    p.add_argument("--no-landing-region", action="store_true",
                   help="do not sample the feasible landing region (faster)")
    p.add_argument("--replays", action="store_true",
                   help="also write each run's 3D replay beside the HTML and link it")


def check_report_files(args: argparse.Namespace) -> None:
    """Refuse ``--html``/``--pdf`` paths that cannot be written, before any work."""
    from pushrec_cosim.study.outdir import check_out_file

    for flag in ("html", "pdf"):
        if getattr(args, flag) is not None:
            check_out_file(getattr(args, flag), key=f"--{flag}")


def report_options(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`~pushrec_cosim.report.write_report` set by the options."""
    return {"keyframes": not args.no_keyframes, "landing": not args.no_landing_region,
            "title": args.title, "replays": args.replays}


def run(args: argparse.Namespace) -> int:
    """``pushrec report``: write the HTML and/or PDF report of the results folders."""
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.report import write_report

    if args.html is None and args.pdf is None:
        raise StudySpecError("nothing to write", key="--html",
                             fix="give --html FILE and/or --pdf FILE")
    check_report_files(args)
    out = write_report(args.dirs, html=args.html, pdf=args.pdf, **report_options(args))
    if args.json:
        print_json(out)
    else:
        for k in ("html", "pdf"):
            if out[k]:
                sys.stderr.write(f"wrote {out[k]}\n")
        sys.stderr.write(f"report of {', '.join(out['studies'])} in "
                         f"{out['timings']['total_s']:.1f} s\n")
    return 0
