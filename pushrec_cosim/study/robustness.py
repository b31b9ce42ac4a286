"""The robustness benchmark's summary (``studies/benchmarks/push_grid.toml``).

Per push link and direction, over the impulses of the grid (magnitude x duration, N s):

* ``recovered``: the impulses that recovered; ``largest_recovered_Ns``;
* ``bound_Ns``: the planner's own one-step bound, the largest impulse whose run had a
  feasible plan at t_BR (a support change was commanded, or none was needed);
* ``violations``: impulses that did not recover below the largest recovered one (0: the
  recovered impulses form an unbroken range from the smallest);
* ``ratio``: ``largest_recovered_Ns / bound_Ns``.

Overall: the count of each outcome (:data:`~pushrec_cosim.config.outcomes.ALL_OUTCOMES`),
the share of feasible runs that recovered, and the acceptance checks of issue 13.
:func:`agreement` compares the outcomes of two grids (e.g. from another initial posture).
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from pushrec_cosim.config.outcomes import ALL_OUTCOMES, FAILED

LINK, DIRECTION = "scenario.push.link", "scenario.push.direction_deg"
POSTURE = "scenario.initial_com_ahead_m"
#: Acceptance (issue 13): share of feasible runs that recover, and of the bound reached.
MIN_RECOVERED_SHARE = 0.95
MIN_BOUND_RATIO = 0.9


def _prepared(df: pd.DataFrame) -> pd.DataFrame:
    d = df.copy()
    d["impulse_Ns"] = (d["scenario.push.magnitude"] * d["scenario.push.duration"]).round(6)
    if LINK not in d:
        d[LINK] = "thorax"
    if POSTURE not in d:
        d[POSTURE] = float("nan")
    d["outcome"] = [FAILED if s != "done" else (o or FAILED)
                    for s, o in zip(d["status"], d.get("outcome", [None] * len(d)),
                                    strict=True)]
    d["ok"] = d["outcome"] == "recovered"
    d["feasible"] = (d["outcome"] != "infeasible") & (d["outcome"] != FAILED) \
        | (d["support_change"] == True)  # noqa: E712 (None-safe)
    return d


def robustness_table(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (push link, direction): the module docstring's columns."""
    d = _prepared(df)
    rows = []
    for (link, direction), g in d.groupby([LINK, DIRECTION], sort=True):
        g = g.sort_values("impulse_Ns")
        rec = g.loc[g["ok"], "impulse_Ns"].tolist()
        best = max(rec) if rec else 0.0
        feas = g.loc[g["feasible"], "impulse_Ns"]
        bound = float(feas.max()) if len(feas) else 0.0
        below = g[(g["impulse_Ns"] < best) & ~g["ok"]]
        rows.append({
            "link": link, "direction_deg": float(direction), "recovered_Ns": rec,
            "largest_recovered_Ns": best, "bound_Ns": bound,
            "ratio": best / bound if bound > 0 else float("nan"),
            "violations": len(below),
            "failed_below": [f"{i:g} ({o})" for i, o in zip(below["impulse_Ns"],
                                                           below["outcome"], strict=True)],
            "runs": len(g)})
    return pd.DataFrame(rows)


def robustness_summary(df: pd.DataFrame) -> dict[str, Any]:
    """The counts, shares and acceptance checks of a grid (module docstring)."""
    d = _prepared(df)
    table = robustness_table(df)
    counts = {o: int((d["outcome"] == o).sum()) for o in ALL_OUTCOMES}
    feasible = d[d["feasible"]]
    share = float(feasible["ok"].mean()) if len(feasible) else float("nan")
    ratios = table["ratio"].dropna()
    checks = {
        "no_diverged": counts["diverged"] == 0,
        "monotonic": int(table["violations"].sum()) == 0,
        "recovered_share": bool(share >= MIN_RECOVERED_SHARE),
        "bound_ratio": bool(len(ratios) and (ratios >= MIN_BOUND_RATIO).all()),
    }
    return {"runs": len(d), "outcomes": counts, "feasible_runs": len(feasible),
            "feasible_recovered": int(feasible["ok"].sum()),
            "recovered_share_of_feasible": share,
            "violations": int(table["violations"].sum()),
            "min_bound_ratio": float(ratios.min()) if len(ratios) else float("nan"),
            "checks": checks, "table": table.to_dict(orient="records")}


def agreement(df: pd.DataFrame, reference: pd.DataFrame) -> dict[str, Any]:
    """Agreement of two grids: the share of points whose outcome agrees, and those that differ.

    A point is (link, direction, impulse); its outcome class is recovered or not. When
    ``df`` varies the initial posture (``scenario.initial_com_ahead_m``), each posture's
    grid is compared with ``reference`` (``per_posture``) and the totals are over all.
    """
    a, b = _prepared(df), _prepared(reference)
    cols = [LINK, DIRECTION, "impulse_Ns"]
    m = a[[*cols, POSTURE, "ok"]].merge(b[[*cols, "ok"]], on=cols, suffixes=("", "_ref"))
    m["same"] = m["ok"] == m["ok_ref"]
    diff = m[~m["same"]]
    return {"points": len(m), "agree": int(m["same"].sum()),
            "share": float(m["same"].mean()) if len(m) else float("nan"),
            "per_posture": [{"initial_com_ahead_m": float(p), "points": len(g),
                             "agree": int(g["same"].sum()), "share": float(g["same"].mean())}
                            for p, g in m.groupby(POSTURE, sort=True)],
            "differ": [{"link": r[LINK], "direction_deg": float(r[DIRECTION]),
                        "impulse_Ns": float(r["impulse_Ns"]),
                        "initial_com_ahead_m": float(r[POSTURE]), "recovered": bool(r["ok"]),
                        "recovered_ref": bool(r["ok_ref"])} for _, r in diff.iterrows()]}
