"""Polygon comparisons shared by the tests."""

from __future__ import annotations

import numpy as np


def assert_same_polygon(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    """Same vertices up to ``tol`` (m), in any starting order."""
    assert len(a) == len(b), (a, b)
    for p in a:
        assert np.min(np.linalg.norm(b - p, axis=1)) <= tol, (p, b)
