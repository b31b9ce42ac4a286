"""The run function of the study layer: ``run(ResolvedRun) -> RunOutcome``.

``pushrec_cosim.run:run`` is the default ``run_fn`` of every study (see
:mod:`pushrec_cosim.study`). A fall, an infeasible plan or a failed QP is part of the
outcome (``recovered: false`` with a ``fall_reason``), never an exception.

The backend is ``fmu`` (default: the FMPy master over the three FMUs,
:func:`pushrec_cosim.cosim.run_fmu`) or ``inprocess`` (the plain loop,
:func:`pushrec_cosim.recovery.run_recovery`); both give the same trajectories. A study
resolves it once in the parent process (``$PUSHREC_BACKEND``,
:mod:`pushrec_cosim.study.options`) and passes it with every run: this function reads no
environment variable.
"""

from __future__ import annotations

import os

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.study.outcome import RunOutcome


def run(resolved: ResolvedRun, *, backend: str | None = None,
        fmu_dir: str | os.PathLike | None = None) -> RunOutcome:
    """One push-recovery run (plant, controller and planner; backend: module docstring).

    ``backend`` (default ``fmu``) and ``fmu_dir`` (the FMUs' folder, default a cache built
    on first use).
    """
    backend = backend or "fmu"
    if backend == "inprocess":
        from pushrec_cosim.recovery import run_recovery

        result = run_recovery(resolved)
    elif backend == "fmu":
        from pushrec_cosim.cosim import run_fmu

        result = run_fmu(resolved, fmu_dir=fmu_dir)
    else:
        from pushrec_cosim.errors import StudySpecError

        raise StudySpecError(f"unknown backend {backend!r}", key="backend",
                             fix="use fmu or inprocess")
    return RunOutcome(summary={**result.summary, "plans": result.plans},
                      timeseries=result.timeseries)
