"""Where generated files go: one cache folder for the VH's URDF and the built FMUs."""

from __future__ import annotations

import tempfile
from pathlib import Path

#: Name of the cache folder under the system's temporary directory. Not a valid Python
#: module name on purpose: a folder named like the package in the working directory
#: would shadow the installed package (``python`` started from /tmp).
CACHE_FOLDER = "pushrec-cosim-cache"


def cache_dir() -> Path:
    """The cache folder (not created here)."""
    return Path(tempfile.gettempdir()) / CACHE_FOLDER
