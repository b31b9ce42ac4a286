"""The report's hand section (issue 18): the runs of a study that brace with a hand.

A run uses a hand when one of its plan records has a hand as its limb, or (for a study
whose time series are read anyway) a hand's contact column shows a touch. Per such run:
the hand's force along the normal of the surface it touches and its friction use (the
series layer's contacts, :mod:`.series`, the same path as a sole's), and the static
regions without and with the hand (the hand's plan record, :mod:`.geometry`). The
design's success map with the chosen limb per cell is the sweep's
(:func:`.figures_sweep.success_maps` with ``limbs``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pandas as pd

from pushrec_cosim.model.hand import HANDS
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.data import StudyResults, is_missing

#: At most this many hand runs of a study get the hand figures.
MAX_HAND_RUNS = 12


def _plans(row: pd.Series) -> list[dict]:
    plans = row.get("plans")
    if isinstance(plans, list | tuple | np.ndarray):
        return [p for p in plans if isinstance(p, dict)]
    return []


def hand_plan(row: pd.Series) -> dict | None:
    """The run's first plan record whose limb is a hand (None without one)."""
    return next((p for p in _plans(row) if p.get("limb") in HANDS), None)


def touching_hands(ts: pd.DataFrame) -> list[str]:
    """The hands whose contact column shows a touch in ``ts``."""
    return [h for h in HANDS if C.contact(h) in ts
            and bool((ts[C.contact(h)].to_numpy(float) > 0.5).any())]


def uses_hands(s: StudyResults, detailed: bool) -> bool:
    """Whether any run of ``s`` uses a hand (module docstring).

    Time series are read only when ``detailed`` (the per-run figures read them anyway).
    """
    if any(hand_plan(row) is not None for _, row in s.runs.iterrows()):
        return True
    return detailed and any(touching_hands(s.timeseries(str(k))) for k in s.runs["key"])


def hand_section(s: StudyResults, detailed: bool,
                 max_runs: int = MAX_HAND_RUNS) -> dict[str, Any] | None:
    """The section's data for study ``s`` (None when no run uses a hand)."""
    if not uses_hands(s, detailed):
        return None
    from pushrec_cosim.report import figures_run as fr
    from pushrec_cosim.report.figures import EVENT_LEGEND
    from pushrec_cosim.report.geometry import run_geometry
    from pushrec_cosim.report.series import run_series

    runs: list[dict[str, Any]] = []
    skipped = 0
    for _, row in s.runs.iterrows():
        key = str(row["key"])
        plan = hand_plan(row)
        if row.get("status") != "done":
            continue
        ts = s.timeseries(key)
        hands = touching_hands(ts)
        if plan is None and not hands:
            continue
        if len(runs) >= max_runs:
            skipped += 1
            continue
        hand = plan["limb"] if plan is not None else hands[0]
        env = s.environment(key)
        ser = run_series(ts, env)
        hand_ser = None if ser is None else dataclasses.replace(
            ser, contacts={k: c for k, c in ser.contacts.items() if k in HANDS})
        g = run_geometry(row, ts, env, landing=False, plan=plan)
        ff = row.get("method.controller.friction_fraction")
        ff = None if is_missing(ff) else float(ff)
        levels = ", ".join(f"{f.split('.')[-1]} {_level(row.get(f))}" for f in s.factors)
        title = f"run {int(row.get('point', 0))}" + (f" ({levels})" if levels else "")
        forces = fr.contact_forces(hand_ser, _events(row, plan), ff) \
            if hand_ser is not None and hand_ser.contacts else None
        regions = fr.hand_regions(g, hand, title)
        runs.append({
            "key": key, "title": title, "hand": hand, "summary": _numbers(row, hand_ser),
            "figures": [
                {"id": "hand-forces", "uri": forces, "caption":
                 f"{title}: the hand's force along the normal of the surface it touches and "
                 f"its friction use |f_t| / (mu f_n), mu the surface's (0-1.5 s; "
                 f"{EVENT_LEGEND}; t_BR and t_E those of the hand's plan, t_E planned: the hand "
                 "touches down at its first touch)"},
                {"id": "hand-regions", "uri": regions, "caption":
                 f"{title}: static regions without the hand (the feet at t_BR) and with it "
                 "(the feet and the palm at P), from the hand's plan; the COM's projection "
                 "planned and actual"}]})
    return {"runs": runs, "skipped": skipped,
            "n_hand": len(runs) + skipped}


def _events(row: pd.Series, plan: dict | None) -> dict[str, float]:
    """The run's events, t_BR and t_E those of the hand's plan.

    In run time: the record's times are from its own t_I, ``t_offset_s`` later.
    """
    from pushrec_cosim.report.figures_run import event_times

    out = event_times(row)
    if plan is not None:
        off = float(plan.get("t_offset_s") or 0.0)
        for k in ("t_BR", "t_E"):
            if not is_missing(plan.get(k)):
                out[k] = float(plan[k]) + off
    return out


def _level(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _numbers(row: pd.Series, ser) -> dict[str, str]:
    """The table row of one hand run: outcome, peak and mean force, largest friction use."""
    out = {"recovered": "yes" if row.get("recovered") is True or (
        not is_missing(row.get("recovered")) and bool(row.get("recovered"))) else "no",
        "surface": "-", "peak_N": "-", "mean_N": "-", "max_use": "-"}
    if ser is None or not ser.contacts:
        return out
    c = next(iter(ser.contacts.values()))
    fn, use = c.normal_force_N, c.friction_use
    out["surface"] = ", ".join(sorted({x for x in c.surface if x})) or "-"
    if np.isfinite(fn).any():
        out["peak_N"], out["mean_N"] = f"{np.nanmax(fn):.0f}", f"{np.nanmean(fn):.0f}"
    if np.isfinite(use).any():
        out["max_use"] = f"{np.nanmax(use):.2f}"
    return out
