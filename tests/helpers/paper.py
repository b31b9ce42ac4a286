"""The paper's published values (Tables III-V), read from the shipped study files.

The published values live only in ``studies/paper/table{3,4,5}.toml``'s ``[reference]``;
tests read them from there (:func:`pushrec_cosim.study.load_study`), never copy them.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
PAPER_DIR = REPO / "studies" / "paper"
TABLES = (3, 4, 5)
ROMAN = {3: "III", 4: "IV", 5: "V"}


def study_file(table: int) -> Path:
    return PAPER_DIR / f"table{table}.toml"


@functools.cache
def _study(table: int):
    return load_study(study_file(table))


def reference(table: int) -> dict[str, dict]:
    """``{quantity: {"value": ..., "tol": ...}}`` of the table's study file."""
    return _study(table).reference


def published(table: int, quantity: str) -> np.ndarray:
    """The published value of ``quantity`` (a vector as an array)."""
    return np.asarray(reference(table)[quantity]["value"], dtype=float)


def tolerance(table: int, quantity: str) -> float:
    return float(reference(table)[quantity]["tol"])


def environment(table: int) -> str:
    """The table's environment name (``env1``, ``env2``)."""
    return _study(table).base_run().scenario.environment


def state_after_push(table: int) -> tuple[str, tuple, tuple]:
    """``(environment, COM position (m), COM velocity (m/s))`` published after the push:
    the planner's input in the paper's tables."""
    return (environment(table), tuple(published(table, "com_after_push").tolist()),
            tuple(published(table, "com_vel_after_push").tolist()))
