"""``pushrec export SOURCE --csv DIR | --mat FILE [--run KEY]``: a run's data for other tools.

SOURCE is a results folder (``pushrec run --out`` or ``pushrec study run --out``) or one
run's ``runs/<key>.parquet``. The layouts are in :mod:`pushrec_cosim.study.export`. Exit 0
when written, 2 for bad input (one line on stderr, nothing written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec export`` to the sub-command parsers."""
    p = sub.add_parser("export", help="a results folder's runs as CSV files or a MAT file")
    p.add_argument("source", type=Path, metavar="SOURCE",
                   help="results folder, or one run's runs/<key>.parquet")
    p.add_argument("--csv", type=Path, metavar="DIR",
                   help="write <key>.csv per run and runs.csv here")
    p.add_argument("--mat", type=Path, metavar="FILE", help="write a MATLAB 5 file here")
    p.add_argument("--run", metavar="KEY", help="only the run whose key starts with KEY")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec export``: write the CSV files and/or the MAT file."""
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.study.export import export
    from pushrec_cosim.study.outdir import check_out_file, check_plain_dir

    if args.csv is None and args.mat is None:
        raise StudySpecError("nothing to write", key="--csv",
                             fix="give --csv DIR and/or --mat FILE")
    if args.csv is not None:
        check_plain_dir(args.csv, key="--csv")
    if args.mat is not None:
        check_out_file(args.mat, key="--mat")
    out = export(args.source, csv_dir=args.csv, mat=args.mat, run=args.run)
    if args.json:
        print_json(out)
    else:
        sys.stderr.write(f"exported {out['runs']} run(s) of {out['study']} "
                         f"({out['with_time_series']} with a time series): "
                         f"{len(out['files'])} file(s)\n")
        for f in out["files"]:
            sys.stderr.write(f"  {f}\n")
    return 0
