"""Assemble the report of one or more results folders: the data the template shows.

:func:`build_context` reads each folder (:func:`~pushrec_cosim.report.data.read_results`),
compares with the reference, draws the figures and returns a plain dict for
:mod:`~pushrec_cosim.report.html`. Per-run figures (top view, velocities, energies,
forces, torques, keyframes) are drawn for studies of at most ``max_detailed_runs`` runs
(the paper studies have one); designed studies get success maps and response curves;
studies whose runs brace with a hand get the hand section (:mod:`.hands`).
A failed run shows its reason where its figures would be.
"""

from __future__ import annotations

import datetime as _dt
import time
from typing import Any

import numpy as np
import pandas as pd

from pushrec_cosim import __version__
from pushrec_cosim.report import figures_run as fr
from pushrec_cosim.report import figures_sweep as fs
from pushrec_cosim.report.comparison import compare_results
from pushrec_cosim.report.data import StudyResults, is_missing
from pushrec_cosim.report.environment_info import platform_info, software_versions
from pushrec_cosim.study.robustness import robustness_summary
from pushrec_cosim.study.summary import count, format_counts

#: Studies with at most this many runs get the per-run figures.
MAX_DETAILED_RUNS = 4
#: Summary columns (run field, header).
SUMMARY_FIELDS = (("recovered", "recovered"), ("support_change", "support change"),
                  ("P", "P (m)"), ("time_to_stop_s", "time to stop (s)"),
                  ("offline_time_s", "offline time (s)"))


def build_context(studies: list[StudyResults], *, keyframes: bool = True,
                  landing: bool = True, max_detailed_runs: int = MAX_DETAILED_RUNS,
                  title: str | None = None) -> dict[str, Any]:
    """The template context of the report of ``studies`` (figures, tables, comparison)."""
    t0 = time.perf_counter()
    out = [_study(s, keyframes=keyframes, landing=landing, max_detailed=max_detailed_runs)
           for s in studies]
    comparisons = [r for s in out for r in s["comparison"]]
    differing, n_same = differing_parameters(studies)
    return {
        "title": title or "pushrec-cosim report: " + ", ".join(s["name"] for s in out),
        "generated": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "version": __version__,
        "studies": out,
        "has_comparison": bool(comparisons),
        "comparison_ok": all(r["ok"] for r in comparisons) if comparisons else None,
        "n_miss": sum(not r["ok"] for r in comparisons),
        "has_sweeps": any(s["sweep_figures"] for s in out),
        "has_hands": any(s["hands"] for s in out),
        "differing": differing, "n_same_parameters": n_same,
        "software": software_versions(),
        "platform": platform_info(),
        "report_time_s": time.perf_counter() - t0,
    }


def _study(s: StudyResults, *, keyframes: bool, landing: bool, max_detailed: int) -> dict:
    t0 = time.perf_counter()
    df = s.runs
    rows = compare_results(s)
    detailed = len(df) <= max_detailed
    runs = [_run(s, row, keyframes=keyframes, landing=landing)
            for _, row in df.iterrows()] if detailed else []
    landings = {r["key"]: r.pop("_landing") for r in runs}
    paper = []
    if s.published and len(df) <= max_detailed:
        from pushrec_cosim.report.paper_table import paper_rows, reachability

        P = (s.published.get("P") or {}).get("value")
        paper = [{"run": int(row.get("point", 0)), "key": str(row["key"]),
                  "rows": paper_rows(row, s.published),
                  "reach": reachability(landings.get(str(row["key"])), P)}
                 for _, row in df.iterrows()]
    from pushrec_cosim.report.hands import hand_section

    hands = hand_section(s, detailed)
    sweep, impulse = [], None
    if s.factors and len(df) > 1:
        pol = fs.impulse_polar(df, s.factors)
        if pol is not None:
            sweep.append({"id": "impulse-polar", "caption": pol[0], "uri": pol[1]})
            impulse = pol[2].to_dict("records")
        sweep += [{"id": "success-map", "caption": c, "uri": u}
                  for c, u in fs.success_maps(df, s.factors, limbs=hands is not None)]
        sweep += [{"id": "response-curve", "caption": c, "uri": u}
                  for c, u in fs.response_curves(df, s.factors)]
    robustness = None
    if {"scenario.push.direction_deg", "scenario.push.magnitude"} <= set(s.factors):
        robustness = robustness_summary(df)
    status = df["status"].value_counts().to_dict()
    outcomes = count(df["outcome"]) if "outcome" in df else count([])
    return {
        "name": s.name, "description": s.description, "dir": str(s.root), "run_fn": s.run_fn,
        "factors": s.factors, "n_runs": len(df), "n_total": len(s.index.get("runs", [])),
        "n_done": int(status.get("done", 0)), "n_failed": int(status.get("failed", 0)),
        "n_recovered": int(fs.recovered_mask(df).sum()),
        "outcomes": outcomes, "outcome_text": format_counts(outcomes),
        "summary": [_summary_row(row, s.factors) for _, row in df.iterrows()],
        "summary_headers": [h for _, h in SUMMARY_FIELDS],
        "reference": s.reference,
        "comparison": [r.to_json() for r in rows], "paper": paper,
        "comparison_ok": all(r.ok for r in rows) if rows else None,
        "detailed": detailed, "runs": runs,
        "sweep_figures": sweep, "impulse_table": impulse, "robustness": robustness,
        "hands": hands,
        "timings": _timings(df, time.perf_counter() - t0),
    }


PARAMETER_PREFIXES = ("scenario.", "method.", "plant.")


def differing_parameters(studies: list[StudyResults]) -> tuple[list[dict], int]:
    """The run parameters that differ between runs of the report, and how many do not.

    Rows ``{"key", "values": [text per study]}``; a study whose runs vary a parameter
    shows its levels (``"3 levels: 0.15 .. 0.25"``).
    """
    per: list[dict[str, list[str]]] = []
    keys: set[str] = set()
    for s in studies:
        cols = [c for c in s.runs.columns if str(c).startswith(PARAMETER_PREFIXES)]
        per.append({c: [_fmt(v) for v in s.runs[c]] for c in cols})
        keys |= set(cols)
    rows, same = [], 0
    for k in sorted(keys):
        vals = [sorted(set(p[k]), key=_level_key) if k in p else ["-"] for p in per]
        if len({v for vs in vals for v in vs}) <= 1:
            same += 1
            continue
        rows.append({"key": k, "values": [
            vs[0] if len(vs) == 1 else f"{len(vs)} levels: {vs[0]} .. {vs[-1]}"
            for vs in vals]})
    return rows, same


def _level_key(v: str):
    try:
        return (0, float(v), "")
    except ValueError:
        return (1, 0.0, v)


def _summary_row(row: pd.Series, factors: list[str]) -> dict:
    reason = row.get("reason") if row.get("status") == "failed" else row.get("fall_reason")
    return {"point": int(row.get("point", 0)), "key": row.get("key"),
            "status": row.get("status"),
            "factors": [_fmt(row.get(f)) for f in factors],
            "cells": [_fmt(row.get(f)) for f, _ in SUMMARY_FIELDS],
            "recovered": bool(row.get("recovered")) if row.get("status") == "done"
            and not is_missing(row.get("recovered")) else False,
            "reason": None if is_missing(reason) else " ".join(str(reason).split())}


def _run(s: StudyResults, row: pd.Series, *, keyframes: bool, landing: bool) -> dict:
    from pushrec_cosim.report.geometry import run_geometry

    key = str(row["key"])
    title = f"{s.name}, run {int(row.get('point', 0))}"
    base = {"key": key, "point": int(row.get("point", 0)), "title": title,
            "status": row.get("status"), "figures": [], "keyframes": [],
            "keyframes_note": None, "landing_source": "", "notes": [], "timings": {},
            "replay": None, "replay_note": None}
    reason = row.get("reason") if row.get("status") == "failed" else row.get("fall_reason")
    base["reason"] = None if is_missing(reason) else " ".join(str(reason).split())
    ts = s.timeseries(key)
    env = s.environment(key)
    events = fr.event_times(row)
    t0 = time.perf_counter()
    g = run_geometry(row, ts, env, s.resolved_run(key), s.reference, landing=landing)
    base["timings"]["geometry_s"] = time.perf_counter() - t0
    if g.landing is not None:
        base["timings"]["landing_region_s"] = g.landing.solve_time
        base["landing_source"] = (f"feasible landing region sampled every "
                                  f"{g.landing.spacing_m:g} m ({g.landing.n_tested} samples) "
                                  f"from {g.landing_source}")
    base["notes"] = list(g.notes)
    base["_landing"] = g.landing
    na = "no time series for this run" + (f" (failed: {base['reason']})"
                                           if row.get("status") == "failed" else "")
    t0 = time.perf_counter()
    from pushrec_cosim.report.figures import EVENT_LEGEND
    from pushrec_cosim.report.series import run_series

    ser = run_series(ts, env)
    ff = row.get("method.controller.friction_fraction")
    ff = None if is_missing(ff) else float(ff)
    win = "0-1.5 s; " + EVENT_LEGEND
    figs = [("top-view", "top view: soles, static regions, X_bd, COM paths, P, landing region",
             fr.top_view(g, title)),
            ("com-motion", f"COM position and velocity, world axes ({win})",
             fr.com_motion(ts, events)),
            ("energies", f"kinetic energies E_KCOM and E_KINT ({win})", fr.energies(ts, events)),
            ("momentum", "centroidal linear momentum and angular momentum about the COM, "
             f"world axes, from the stored q, v (Pinocchio) ({win})", fr.momentum(ser, events)),
            ("contact-forces", "per contact: the force along the normal of the surface under "
             "the sole (the slope's on the slope) and the friction use |f_t| / (mu f_n), mu "
             f"the surface's ({win})", fr.contact_forces(ser, events, ff)),
            ("cop", "centre of pressure paths in the soles (sole frame, outline drawn), "
             "one colour per surface", fr.cop_paths(ser, events)),
            ("joints", "torque and speed of the four joints nearest their torque limits, as "
             f"a share of the limits ({win})", fr.joints(ser, events))]
    base["timings"]["figures_s"] = time.perf_counter() - t0
    base["figures"] = [{"id": i, "caption": c, "uri": u, "note": None if u else na}
                       for i, c, u in figs]
    if keyframes:
        t0 = time.perf_counter()
        base["keyframes"], base["keyframes_note"] = _keyframes(ts, env, events, row)
        base["timings"]["keyframes_s"] = time.perf_counter() - t0
    else:
        base["keyframes_note"] = "keyframes not rendered (--no-keyframes)"
    return base


def _keyframes(ts, env, events, row):
    from pushrec_cosim.report.keyframes import Marks, keyframes

    return keyframes(ts, env, events, Marks.of_row(row))


def _timings(df: pd.DataFrame, report_s: float) -> dict:
    def total(c):
        return float(df[c].dropna().sum()) if c in df and df[c].notna().any() else None

    return {"runs_wall_time_s": total("wall_time_s"), "offline_time_s": total("offline_time_s"),
            "report_s": report_s}


def _fmt(v: Any) -> str:
    if v is None or (not hasattr(v, "__len__") and is_missing(v)):
        return "-"
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    if isinstance(v, float | np.floating):
        return f"{float(v):.4g}"
    if isinstance(v, list | tuple | np.ndarray):
        try:
            return "(" + ", ".join(f"{float(x):.3f}" for x in v) + ")"
        except (TypeError, ValueError):
            return str(list(v))
    return str(v)
