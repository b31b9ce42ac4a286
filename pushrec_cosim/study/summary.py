"""Counting runs by outcome, and the clean numbers a stored summary carries.

A run's outcome is its summary's ``outcome`` (one of
:data:`pushrec_cosim.config.outcomes.OUTCOMES`); a record with status ``failed`` (an
exception, a crashed worker) counts as ``failed``. A summary of older code without
``outcome`` is counted from ``recovered`` and ``fall_reason``
(:func:`pushrec_cosim.config.outcomes.outcome_of`). Summaries are stored with
times on the controller clock (``t_BR``, ``t_E``: whole periods, no ``0.30000000000000004``)
and every float at 12 significant digits, far below any physical resolution.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

from pushrec_cosim.config import outcomes as O
from pushrec_cosim.config.outcomes import FAILED, OUTCOMES

#: What runs are counted as, in display order: every outcome, then failed records.
COUNTED: tuple[str, ...] = O.ALL_OUTCOMES
#: Summary fields that are instants of the controller clock, s.
CLOCK_FIELDS = ("t_BR", "t_E")
_DIGITS = 12


def outcome_of(status: str | None, summary: Mapping[str, Any] | None) -> str:
    """The outcome a run is counted as (see the module docstring)."""
    if status != "done" or summary is None:
        return FAILED
    outcome = summary.get("outcome")
    if outcome in OUTCOMES:
        return str(outcome)
    return O.outcome_of(summary.get("recovered") is True, summary.get("fall_reason"))


def count(outcomes: Iterable[str]) -> dict[str, int]:
    """``{outcome: n}`` for every counted outcome (zeros included), in display order."""
    out = dict.fromkeys(COUNTED, 0)
    for o in outcomes:
        out[o if o in out else FAILED] += 1
    return out


def format_counts(counts: Mapping[str, int]) -> str:
    """``"13 recovered, 23 fell, 0 failed"``: the outcomes that occur, and failed always."""
    parts = [f"{n} {k}" for k, n in counts.items() if n and k != "failed"]
    parts.append(f"{counts.get('failed', 0)} failed")
    return ", ".join(parts)


def clean_number(x: float) -> float:
    """``x`` at 12 significant digits (``0.30000000000000004`` -> ``0.3``)."""
    if not math.isfinite(x) or x == 0.0:
        return x
    return float(f"{x:.{_DIGITS}g}")


def clean(x: Any) -> Any:
    """Every float of a JSON-like value through :func:`clean_number`."""
    if isinstance(x, bool) or x is None:
        return x
    if isinstance(x, float):
        return clean_number(x)
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean(v) for v in x]
    return x


def on_clock(summary: dict[str, Any], period_s: float) -> dict[str, Any]:
    """``summary`` with :data:`CLOCK_FIELDS` put on the controller clock (whole periods).

    A time more than 1e-9 s away from a whole period is left as it is.
    """
    out = dict(summary)
    for k in CLOCK_FIELDS:
        t = out.get(k)
        if isinstance(t, float) and math.isfinite(t) and period_s > 0:
            n = round(t / period_s)
            if abs(t - n * period_s) <= 1e-9:
                out[k] = round(n * period_s, 12)
    return out
