"""Where and with what a report was made: platform, software versions."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

PACKAGES = ("pushrec-cosim", "numpy", "scipy", "pandas", "pyarrow", "matplotlib", "pybullet",
            "pin", "casadi", "cvxpy", "clarabel", "proxsuite", "daqp", "fmpy", "pythonfmu",
            "pydantic", "jinja2", "weasyprint", "pypdf")


def software_versions() -> dict[str, str]:
    out = {"python": sys.version.split()[0]}
    for p in PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def platform_info() -> dict[str, str]:
    import os

    return {"system": f"{platform.system()} {platform.release()}",
            "machine": platform.machine(), "processor": platform.processor() or "-",
            "cpus": str(os.cpu_count())}
