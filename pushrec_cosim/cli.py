"""The ``pushrec`` command line.

Each sub-command lives in :mod:`pushrec_cosim.commands` as a module with
``register(subparsers)`` (adds its parser and sets ``func``) and a ``run(args) -> int``.
Contract (see DESIGN.md): exit 0 done, 1 a check failed, 2 bad input with one line on
stderr; ``--json`` prints exactly one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence
from typing import NoReturn

from pushrec_cosim import __version__
from pushrec_cosim.errors import PushRecError

#: Sub-command modules, in the order ``pushrec --help`` lists them.
COMMANDS = ("model", "plan", "run", "fmu", "study", "report", "view", "export", "check",
            "bench")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's usage errors: one line, exit 2
        sys.stderr.write(f"pushrec: {message} (see `{self.prog} --help`)\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The ``pushrec`` parser with every available sub-command registered."""
    parser = _Parser(prog="pushrec", description="pushrec-cosim: humanoid push recovery with "
                     "multiple non-coplanar contacts (planner, whole-body controller, "
                     "PyBullet plant, FMUs, studies, reports).")
    parser.add_argument("--version", action="version", version=f"pushrec-cosim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"pushrec_cosim.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"pushrec_cosim.commands.{name}":
                raise
            continue  # not built yet
        module.register(sub)
    return parser


def print_json(obj: object) -> None:
    """The one JSON object a ``--json`` command prints on stdout."""
    sys.stdout.write(json.dumps(obj, indent=2, default=_json_default) + "\n")


def _json_default(x: object) -> object:
    import numpy as np

    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pushrec`` on ``argv``; returns the exit code (2 for a PushRecError, one line)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except PushRecError as exc:
        sys.stderr.write(f"pushrec: {' '.join(str(exc).split())}\n")
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
