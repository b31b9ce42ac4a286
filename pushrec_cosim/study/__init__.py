"""The study layer: declarative study files, designs, runners (local, Dask) and a store.

Public API::

    study = load_study("studies/sweeps/times.toml")   # validated; StudySpecError if not
    study.base_run(), study.runs(), study.reference   # ResolvedRun objects, references
    run_study(study, "results/times", workers=2)      # run (skips finished runs)
    status("results/times")                            # {"done", "failed", "pending", ...}
    df = load("results/times")                         # one row per finished run
    ts = load_timeseries("results/times", key)         # one run's time series

A run function ``run_fn(run: ResolvedRun) -> RunOutcome`` is found by an import string:
``PUSHREC_RUN_FN`` (environment variable), else ``[study] run_fn``, else
``pushrec_cosim.run:run``.
"""

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.study.outcome import MEASURED_FIELDS, RUN_FIELDS, RunOutcome
from pushrec_cosim.study.study import DEFAULT_RUN_FN, RUN_FN_ENV, Study, load_study, parse_study


def __getattr__(name: str):
    # Lazy: loading/validating a study must not import pandas, pyarrow or dask.
    if name in ("load", "load_timeseries", "write_results"):
        from pushrec_cosim.study import results

        return getattr(results, name)
    if name == "run_study":
        from pushrec_cosim.study.runner import run_study

        return run_study
    if name == "status":
        from pushrec_cosim.study.store import Store

        return lambda root: Store(root).status()
    raise AttributeError(f"module 'pushrec_cosim.study' has no attribute {name!r}")


__all__ = ["DEFAULT_RUN_FN", "MEASURED_FIELDS", "RUN_FIELDS", "RUN_FN_ENV", "ResolvedRun",
           "RunOutcome", "Study", "load", "load_study", "load_timeseries", "parse_study",
           "run_study", "status", "write_results"]
