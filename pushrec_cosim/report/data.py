"""What a report reads from a results folder (:class:`StudyResults`, one per folder).

A folder is what ``pushrec study run`` or ``pushrec run --out`` writes (see
:mod:`pushrec_cosim.study.store`): ``study.json`` (name, factors, reference, the runs'
parameters), ``study.toml`` (the resolved study: environments and method parameters) and
``runs/<key>.parquet`` (time series + summary). A missing folder, a folder without
``study.json`` or one without any finished run is bad input (:class:`StudySpecError`,
exit 2).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from pushrec_cosim.errors import PushRecError, StudySpecError


@dataclass
class StudyResults:
    """One results folder: its index, its runs (one row each) and lazy time series."""

    root: Path
    index: dict[str, Any]
    runs: pd.DataFrame
    _study: Any = field(default=None, repr=False)
    _study_loaded: bool = field(default=False, repr=False)

    @property
    def name(self) -> str:
        """The study's name (the folder's name if the index has none)."""
        return str(self.index.get("name", self.root.name))

    @property
    def description(self) -> str:
        """The study's description ("" if none)."""
        return str(self.index.get("description") or "")

    @property
    def factors(self) -> list[str]:
        """The design's factors, dotted keys ([] without a design)."""
        return list(self.index.get("factors") or [])

    @property
    def reference(self) -> dict[str, dict[str, Any]]:
        """The study's ``[reference]``: field -> ``{value, tol}``."""
        return dict(self.index.get("reference") or {})

    @property
    def published(self) -> dict[str, dict[str, Any]]:
        """Every ``[reference]`` value, checked or not: key -> ``{value, tol, check}``."""
        return dict(self.index.get("published") or self.reference)

    @property
    def run_fn(self) -> str:
        """The run function that made the results (``module:function``)."""
        return str(self.index.get("run_fn", ""))

    def timeseries(self, key: str) -> pd.DataFrame:
        """The time series of run ``key`` (empty if it cannot be read)."""
        from pushrec_cosim.study import load_timeseries

        try:
            return load_timeseries(self.root, key)
        except (OSError, ValueError):
            return pd.DataFrame()

    def study(self):
        """The resolved :class:`~pushrec_cosim.study.Study` of ``study.toml`` (or None)."""
        if not self._study_loaded:
            self._study_loaded = True
            from pushrec_cosim.study import load_study

            try:
                self._study = load_study(self.root / "study.toml", max_runs=None)
            except PushRecError:
                self._study = None
        return self._study

    def resolved_run(self, key: str):
        """The :class:`~pushrec_cosim.study.ResolvedRun` of run ``key`` (or None)."""
        study = self.study()
        if study is None:
            return None
        for _, r in study.iter_runs(keys={key}):
            return r
        return None

    def environment(self, key: str):
        """The environment of run ``key`` (or None when it cannot be loaded)."""
        run = self.resolved_run(key)
        try:
            if run is not None:
                return run.environment()
            from pushrec_cosim.model.environment import load_environment

            row = self.runs.loc[self.runs["key"] == key].iloc[0]
            return load_environment(row["scenario.environment"])
        except (PushRecError, KeyError, IndexError):
            return None


def read_results(root: str | Path) -> StudyResults:
    """Read one results folder (see the module docstring)."""
    from pushrec_cosim.study import load

    p = Path(root)
    if not p.is_dir():
        raise StudySpecError("results folder not found", file=str(p),
                             fix="give the --out folder of `pushrec study run` or "
                                 "`pushrec run`")
    if not (p / "study.json").is_file():
        raise StudySpecError("not a study results folder (no study.json)", file=str(p),
                             fix="give the --out folder of `pushrec study run` or "
                                 "`pushrec run`")
    try:
        index = json.loads((p / "study.json").read_text())
    except ValueError as exc:
        raise StudySpecError(f"study.json is not valid JSON: {exc}", file=str(p)) from None
    df = load(p)
    if df.empty:
        raise StudySpecError("no finished run in this results folder", file=str(p),
                             fix="run the study first (`pushrec study run STUDY.toml "
                                 f"--out {p}`)")
    return StudyResults(p, index, df.reset_index(drop=True))


def is_missing(x: Any) -> bool:
    """None or NaN (how a missing summary value comes back from Parquet/pandas)."""
    if x is None:
        return True
    try:
        return bool(pd.isna(x)) if not isinstance(x, list | tuple | dict) else False
    except (TypeError, ValueError):
        return False


def first_plan(row: pd.Series) -> dict | None:
    """The first planner decision of a run (``plans[0]`` of its summary), or None."""
    plans = row.get("plans") if hasattr(row, "get") else None
    if isinstance(plans, str):
        try:
            plans = json.loads(plans)
        except ValueError:
            return None
    if isinstance(plans, list | tuple) and plans and isinstance(plans[0], dict):
        return plans[0]
    return None
