"""Python values to stable JSON: the form of run records (summary, planner records).

In ``config/`` (the ground floor) so that the FMUs, which must not import the study layer,
and the study layer share it (``pushrec_cosim.study.outcome`` re-exports it).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def jsonable(x: Any) -> Any:
    """Numpy scalars/arrays to Python; non-finite floats to ``None`` (valid, stable JSON)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, np.generic):
        return jsonable(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if x is None or isinstance(x, bool | int | float | str):
        return x
    raise TypeError(f"summary value of type {type(x).__name__} is not JSON serialisable")
