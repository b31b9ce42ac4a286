"""``pushrec fmu build [--out DIR]``: Plant.fmu, Controller.fmu, Planner.fmu, PushRecovery.ssp.

Each FMU (FMI 2.0 co-simulation, pythonfmu) bundles the ``pushrec_cosim`` code it needs and
passes ``fmpy validate``; the importing tool needs a Python 3.11 with the FMU's
requirements (``resources/requirements.txt``); building needs a C compiler (docs/fmu.md).
The command prints the environment lines a non-Python tool needs (LD_PRELOAD of libpython,
PYTHONPATH with the site-packages of this Python).
"""

from __future__ import annotations

import argparse
import sys
import sysconfig
from pathlib import Path

from pushrec_cosim.cli import print_json

DEFAULT_OUT = Path("build/fmus")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec fmu build`` to the sub-command parsers."""
    p = sub.add_parser("fmu", help="the FMI 2.0 co-simulation FMUs and their SSP system")
    fsub = p.add_subparsers(dest="fmu_command", metavar="ACTION", required=True)
    b = fsub.add_parser("build", help="write Plant.fmu, Controller.fmu, Planner.fmu and "
                                      "PushRecovery.ssp")
    b.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help=f"output folder (default {DEFAULT_OUT})")
    b.add_argument("--json", action="store_true", help="one JSON object on stdout")
    b.set_defaults(func=run_build)


def host_environment() -> dict[str, str]:
    """What a non-Python importer needs to load the FMUs with this Python."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    ldlib = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    libpython = str(Path(libdir) / ldlib) if libdir and ldlib else ""
    paths = [p for p in sys.path if p.endswith("site-packages")]
    return {"LD_PRELOAD": libpython, "PYTHONPATH": ":".join(paths),
            "PYTHONHOME": sys.base_prefix}


def run_build(args: argparse.Namespace) -> int:
    """``pushrec fmu build``: write and validate the FMUs and the SSP system."""
    from pushrec_cosim.cosim.fmu_build import build_all, validate_all
    from pushrec_cosim.study.outdir import check_plain_dir

    check_plain_dir(args.out, key="--out")
    paths = build_all(args.out)
    validate_all(paths)
    env = host_environment()
    if args.json:
        print_json({"files": {k: str(v) for k, v in paths.items()}, "environment": env})
        return 0
    for v in paths.values():
        print(f"wrote {v}")
    print("all three FMUs pass `fmpy validate`")
    print("\nTo load them from a tool that is not Python (e.g. OSP cosim, a C master):")
    if env["LD_PRELOAD"]:
        print(f"  export LD_PRELOAD={env['LD_PRELOAD']}")
    print(f"  export PYTHONHOME={env['PYTHONHOME']}")
    print(f"  export PYTHONPATH={env['PYTHONPATH']}")
    return 0
