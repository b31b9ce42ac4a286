"""Where and with what a report was made: platform, software versions."""

from __future__ import annotations

import platform
import sys
from importlib import metadata

PACKAGES = ("pushrec-cosim", "numpy", "scipy", "pandas", "pyarrow", "matplotlib", "pybullet",
            "pin", "casadi", "cvxpy", "clarabel", "proxsuite", "daqp", "fmpy", "pythonfmu",
            "pydantic", "jinja2", "weasyprint", "pypdf")


def software_versions() -> dict[str, str]:
    """Versions of Python and of the packages the results depend on."""
    out = {"python": sys.version.split()[0]}
    for p in PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def platform_info() -> dict[str, str]:
    """Operating system, machine, processor and CPU count of this computer."""
    import os

    return {"system": f"{platform.system()} {platform.release()}",
            "machine": platform.machine(), "processor": platform.processor() or "-",
            "cpus": str(os.cpu_count())}
