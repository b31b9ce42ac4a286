"""What a run function returns (:class:`RunOutcome`) and how a result is recorded.

A run function is ``run_fn(run: ResolvedRun) -> RunOutcome``. Its ``summary`` holds the
DESIGN.md ``run`` fields (:data:`RUN_FIELDS`; a missing field is stored as ``None``, extra
fields are kept as extra columns) and ``timeseries`` a :class:`pandas.DataFrame` (one row
per logged sample, numeric columns, no wall-clock times so that it is deterministic).

A run whose function raises a :class:`~pushrec_cosim.errors.PushRecError` (infeasible plan,
failed QP, diverged plant, FMU error) is recorded with ``status = "failed"`` and that
reason; any other exception, or a worker process that dies, gives ``status = "failed"``
with ``reason = "worker crashed: ..."``. A fall is not a failure: the run function returns
``recovered = False`` with a ``fall_reason`` and the status is ``"done"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pushrec_cosim.config.jsonable import jsonable

#: The ``pushrec run`` summary fields (DESIGN.md), in display order.
RUN_FIELDS = ("recovered", "outcome", "fall_reason", "support_change", "limb", "P",
              "touchdown_position", "com_after_push", "com_vel_after_push", "t_BR", "t_E",
              "final_com", "time_to_stop_s", "offline_time_s", "wall_time_s",
              "real_time_factor")

#: Measured (non-deterministic) fields: stored beside the result, not inside it, so that
#: result files of two runs of the same study are identical byte for byte.
MEASURED_FIELDS = ("offline_time_s", "wall_time_s", "real_time_factor")

STATUSES = ("done", "failed")


@dataclass
class RunOutcome:
    """The result of one run: ``summary`` (the run fields) and its ``timeseries``.

    ``extra`` is for in-process callers (e.g. ``pushrec run``); the study store does not
    keep it (put what must be kept in the summary, JSON-serialisable).
    """

    summary: dict[str, Any]
    timeseries: Any = None  # pandas.DataFrame (or None: no samples)
    extra: dict[str, Any] = field(default_factory=dict)


def split_summary(summary: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(deterministic part with every run field present, measured part)."""
    clean = jsonable(dict(summary))
    det = {k: clean.get(k) for k in RUN_FIELDS if k not in MEASURED_FIELDS}
    det.update({k: v for k, v in clean.items() if k not in RUN_FIELDS})
    measured = {k: clean.get(k) for k in MEASURED_FIELDS}
    return det, measured
