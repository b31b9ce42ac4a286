"""Where generated files go: temporary and per-user cache folders.

One cache folder for the VH's URDF and the built FMUs (temporary), one per-user cache
folder for the compiled solvers and the contact wrench cones' faces.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

#: Name of the cache folder under the system's temporary directory. Not a valid Python
#: module name on purpose: a folder named like the package in the working directory
#: would shadow the installed package (``python`` started from /tmp).
CACHE_FOLDER = "pushrec-cosim-cache"


def cache_dir() -> Path:
    """The cache folder (not created here)."""
    return Path(tempfile.gettempdir()) / CACHE_FOLDER


def user_cache_dir() -> Path:
    """The per-user cache folder of what is costly to rebuild (compiled solvers).

    ``$PUSHREC_CACHE_DIR`` when set, else ``$XDG_CACHE_HOME/pushrec-cosim``, else
    ``~/.cache/pushrec-cosim`` (not created here; never inside the repository).
    """
    own = os.environ.get("PUSHREC_CACHE_DIR")
    if own:
        return Path(own)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "pushrec-cosim"


def user_cache_enabled() -> bool:
    """False when ``PUSHREC_CACHE`` is ``off`` (or ``0``/``no``/``false``): no reads, no writes."""
    return os.environ.get("PUSHREC_CACHE", "on").strip().lower() not in ("off", "0", "no",
                                                                          "false")
