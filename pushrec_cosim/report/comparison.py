"""Compare a study's runs with its ``[reference]`` (the paper's published values).

Each referenced quantity is a run summary field (``com_after_push``, ``com_vel_after_push``,
``P``, ``touchdown_position``...). Vectors are compared **per axis** with the absolute
tolerance ``tol`` (the same for every axis, in the field's unit): one row per axis
(``x``, ``y``, ``z``), verdict ``ok`` when ``|ours - paper| <= tol``. Scalars give one
row (axis ``""``) compared the same way; a boolean reference (e.g. ``recovered``) must be
equal. A value the run does not have (no support change: ``P`` is None; a failed run) is
a **miss** with a note saying why. Every run of the study is compared (a paper study has
one).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import pandas as pd

from pushrec_cosim.report.data import StudyResults, is_missing

AXES = ("x", "y", "z")
#: Slack added to the tolerance so that a value printed at the limit is not a miss.
EPS = 1e-9


@dataclass(frozen=True)
class ComparisonRow:
    """One referenced quantity (one axis of it) of one run."""

    study: str
    run: int  # design point index
    key: str
    quantity: str
    axis: str
    paper: float | None
    ours: float | None
    diff: float | None  # ours - paper
    tol: float
    ok: bool
    note: str = ""
    boolean: bool = False  # a yes/no quantity: paper and ours are 1.0 / 0.0, shown true/false

    @property
    def verdict(self) -> str:
        """``"ok"`` within tolerance, else ``"MISS"``."""
        return "ok" if self.ok else "MISS"

    def to_json(self) -> dict[str, Any]:
        """The row as a JSON-compatible mapping, with its verdict."""
        return {**asdict(self), "verdict": self.verdict}


def compare_results(results: StudyResults) -> list[ComparisonRow]:
    """The comparison rows of every run of a results folder with its reference."""
    ref = results.reference
    if not ref:
        return []
    rows: list[ComparisonRow] = []
    for _, run in results.runs.iterrows():
        rows.extend(compare_run(results.name, run, ref))
    return rows


def compare_run(study: str, run: pd.Series | dict, reference: dict[str, dict[str, Any]]
                ) -> list[ComparisonRow]:
    """Rows for one run (``run``: a row of :func:`pushrec_cosim.study.load`)."""
    out: list[ComparisonRow] = []
    get = run.get
    point, key = int(get("point", 0) or 0), str(get("key", ""))
    failed = get("status") == "failed"
    for name, spec in reference.items():
        paper, tol = spec["value"], float(spec["tol"])
        ours = get(name)
        paper_v = list(paper) if isinstance(paper, list | tuple) else [paper]
        axes = AXES[:len(paper_v)] if len(paper_v) > 1 else ("",)
        if failed:
            note = f"run failed: {get('reason')}"
            ours_v: list = [None] * len(paper_v)
        elif not hasattr(ours, "__len__") and is_missing(ours):
            note = _why_missing(name, run)
            ours_v = [None] * len(paper_v)
        else:
            ours_v = list(ours) if ours is not None and hasattr(ours, "__len__") \
                and not isinstance(ours, str) else [ours]
            note = ""
            if len(ours_v) != len(paper_v):
                note = f"has {len(ours_v)} components, the reference {len(paper_v)}"
                ours_v = [None] * len(paper_v)
        for ax, p, o in zip(axes, paper_v, ours_v, strict=True):
            if o is None or is_missing(o):
                out.append(ComparisonRow(study, point, key, name, ax, _f(p), None, None, tol,
                                         False, note or "not available"))
                continue
            if isinstance(p, bool) or isinstance(o, bool):
                ok = bool(p) == bool(o)
                out.append(ComparisonRow(study, point, key, name, ax, float(p), float(o),
                                         float(o) - float(p), tol, ok, note, boolean=True))
                continue
            d = float(o) - float(p)
            ok = math.isfinite(d) and abs(d) <= tol + EPS
            out.append(ComparisonRow(study, point, key, name, ax, float(p), float(o), d, tol,
                                     ok, note))
    return out


def _f(x: Any) -> float | None:
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def _why_missing(name: str, run) -> str:
    fr = run.get("fall_reason")
    if name in ("P", "touchdown_position", "t_E") and not fr \
            and not bool(run.get("support_change")):
        return "no support change in this run"
    if fr:
        fr = " ".join(str(fr).split())
        return f"not reached, the run ended: {fr[:90]}{'...' if len(fr) > 90 else ''}"
    if name in ("P", "touchdown_position", "t_E"):
        return "no support change in this run"
    return "not in the run's summary"


def all_ok(rows: list[ComparisonRow]) -> bool:
    """True if every row is within its tolerance."""
    return all(r.ok for r in rows)


def format_table(rows: list[ComparisonRow]) -> str:
    """The comparison as a plain-text table (for ``pushrec check``)."""
    head = ("study", "run", "quantity", "axis", "paper", "ours", "diff", "tol", "verdict")
    body = [(r.study, str(r.run), r.quantity, r.axis or "-", _val(r, r.paper), _val(r, r.ours),
             "-" if r.boolean else _num(r.diff, signed=True), "-" if r.boolean else _num(r.tol),
             r.verdict + (f" ({r.note})" if r.note and not r.ok else ""))
            for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h)
              for i, h in enumerate(head)]
    widths[-1] = len(head[-1])
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)) for b in body]
    return "\n".join(lines)


def _val(row: ComparisonRow, x: float | None) -> str:
    if row.boolean and x is not None:
        return "true" if x else "false"
    return _num(x)


def _num(x: float | None, signed: bool = False) -> str:
    if x is None:
        return "-"
    return f"{x:+.3f}" if signed else f"{x:.3f}"
