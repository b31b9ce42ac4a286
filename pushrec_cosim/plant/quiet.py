"""Import pybullet without its "pybullet build time: ..." banner.

The banner is a C ``printf`` to stderr at module initialisation; the CLI promises one line
on stderr for bad input, so the banner is sent to /dev/null: stderr's file descriptor
points there during the import and the C stdio buffers are flushed before it is restored.
"""

from __future__ import annotations

import ctypes
import os
import sys
from types import ModuleType


def import_pybullet_quietly() -> ModuleType:
    """The pybullet module, imported with its build-time banner sent to /dev/null."""
    sys.stderr.flush()
    saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet

        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet
