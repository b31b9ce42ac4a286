"""The run function of the study layer: ``run(ResolvedRun) -> RunOutcome``.

``pushrec_cosim.run:run`` is the default ``run_fn`` of every study (see
:mod:`pushrec_cosim.study`). A fall, an infeasible plan or a failed QP is part of the
outcome (``recovered: false`` with a ``fall_reason``), never an exception.
"""

from __future__ import annotations

from pushrec_cosim.study.outcome import RunOutcome
from pushrec_cosim.study.resolved import ResolvedRun


def run(resolved: ResolvedRun) -> RunOutcome:
    """One push-recovery run, in process (plant, controller and planner in one loop)."""
    from pushrec_cosim.recovery import run_recovery

    result = run_recovery(resolved)
    return RunOutcome(summary={**result.summary, "plans": result.plans},
                      timeseries=result.timeseries)
