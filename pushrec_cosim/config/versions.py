"""Versions that enter every run's key, so that results from other code are never reused.

* :data:`RESULT_FORMAT`: the layout of a stored result (columns, metadata); bump it by hand
  when the store's format changes.
* :func:`numerics_version`: a digest of the source of every package that computes a run
  (configuration, model, planner, controller, plant, closed loop, FMUs), so that any change
  of that code gives new keys. Reports and the study layer's bookkeeping are left out: they
  do not change what a run computes.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

RESULT_FORMAT = 5  # 3: summaries on the controller clock, without float noise; 4: time-series
#                    columns named by quantity, joint and unit (`q.left_knee [rad]`); 5: the
#                    hands' contact columns (`force.right_hand.x [N]`, `contact.right_hand`)

_PACKAGE_DIR = Path(__file__).resolve().parents[1]
#: The subpackages whose code decides a run's outcome.
NUMERICS_PACKAGES = ("config", "geometry", "model", "simple_model", "wbc", "plant",
                     "recovery", "cosim")


def tree_digest(roots: list[Path], base: Path, pattern: str = "*",
                seed: bytes = b"") -> str:
    """Sha256 (hex) of ``seed`` and the files matching ``pattern`` under ``roots``.

    A root may be a file. Hashed: paths relative to ``base`` and contents, sorted,
    ``__pycache__`` left out.
    """
    h = hashlib.sha256(seed)
    for root in roots:
        files = [root] if root.is_file() else sorted(
            p for p in root.rglob(pattern) if p.is_file() and "__pycache__" not in p.parts)
        for p in files:
            h.update(str(p.relative_to(base)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


@cache
def numerics_version() -> str:
    """First 12 hex digits of the digest of :data:`NUMERICS_PACKAGES`' ``*.py`` sources."""
    roots = [_PACKAGE_DIR / name for name in NUMERICS_PACKAGES
             if (_PACKAGE_DIR / name).is_dir()]
    return tree_digest(roots, _PACKAGE_DIR, "*.py")[:12]
