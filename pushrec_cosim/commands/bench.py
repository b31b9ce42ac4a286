"""``pushrec bench [planner|wbc|cosim|study|all] [--json]``: medians and p90 of the hot paths.

Each figure is measured by ``pushrec_cosim.bench.<target>.run(repeats)`` which returns a
list of ``{"name", "median_s", "p90_s", "n", ...}`` objects (plus side-by-side comparisons).
Without ``--json`` the figures are a table with their breakdown (:mod:`pushrec_cosim.bench.table`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform

from pushrec_cosim.cli import print_json
from pushrec_cosim.errors import StudySpecError

TARGETS = ("planner", "wbc", "cosim", "study")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec bench`` to the sub-command parsers."""
    p = sub.add_parser("bench", help="benchmarks (medians, p90) of planner, controller, ...")
    p.add_argument("target", nargs="?", default="all", choices=(*TARGETS, "all"))
    p.add_argument("--repeats", type=int, default=None, help="samples per figure")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec bench``: run the chosen benchmarks and print their figures."""
    targets = TARGETS if args.target == "all" else (args.target,)
    figures: list[dict] = []
    for t in targets:
        try:
            module = importlib.import_module(f"pushrec_cosim.bench.{t}")
        except ModuleNotFoundError as exc:
            if args.target != "all" or exc.name != f"pushrec_cosim.bench.{t}":
                raise StudySpecError(f"benchmark {t!r} is not available yet", key="target") from exc
            continue
        kwargs = {} if args.repeats is None else {"repeats": args.repeats}
        figures.extend(module.run(**kwargs))
    machine = {"cpu": platform.processor() or platform.machine(),
               "python": platform.python_version(), "cores": os.cpu_count()}
    if args.json:
        print_json({"machine": machine, "figures": figures})
        return 0
    from rich.console import Console

    from pushrec_cosim.bench.table import render

    Console().print(render(machine, figures))
    return 0
