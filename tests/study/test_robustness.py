"""The push grid's summary on a constructed grid: bounds, breaks, shares, agreement."""

import pandas as pd
import pytest

from pushrec_cosim.study.robustness import agreement, robustness_summary, robustness_table


def _grid(outcomes: dict[tuple[str, float], str]) -> pd.DataFrame:
    """One run per (link, direction) x impulse: ``outcomes`` gives a string per impulse
    (r recovered, f fell, d diverged, i infeasible, x failed) from 10 N s up."""
    code = {"r": "recovered", "f": "fell", "d": "diverged", "i": "infeasible", "x": None}
    rows = []
    for (link, direction), word in outcomes.items():
        for k, c in enumerate(word):
            rows.append({"status": "failed" if c == "x" else "done", "outcome": code[c],
                         "support_change": c in "rfd", "scenario.push.link": link,
                         "scenario.push.direction_deg": direction,
                         "scenario.push.magnitude": 100.0 * (k + 1),
                         "scenario.push.duration": 0.1})
    return pd.DataFrame(rows)


def test_bound_breaks_and_ratio_per_direction():
    df = _grid({("pelvis", 0.0): "rrrfii", ("pelvis", 90.0): "rfrrfi",
                ("thorax", 0.0): "rrdx"})
    t = robustness_table(df).set_index(["link", "direction_deg"])
    row = t.loc[("pelvis", 0.0)]
    assert row["recovered_Ns"] == [10.0, 20.0, 30.0] and row["largest_recovered_Ns"] == 30.0
    assert row["bound_Ns"] == 40.0 and row["ratio"] == pytest.approx(0.75)
    assert row["violations"] == 0
    row = t.loc[("pelvis", 90.0)]
    assert row["violations"] == 1 and row["failed_below"] == ["20 (fell)"]
    assert t.loc[("thorax", 0.0)]["bound_Ns"] == 30.0  # a failed run is no feasible plan


def test_counts_share_and_checks():
    s = robustness_summary(_grid({("pelvis", 0.0): "rrrfii", ("thorax", 0.0): "rrdx"}))
    assert s["outcomes"] == {"recovered": 5, "fell": 1, "not_stopped": 0, "diverged": 1,
                             "infeasible": 2, "controller_failed": 0, "failed": 1}
    assert s["feasible_runs"] == 7 and s["feasible_recovered"] == 5
    assert s["checks"] == {"no_diverged": False, "monotonic": True,
                           "recovered_share": False, "bound_ratio": False}
    s = robustness_summary(_grid({("pelvis", 0.0): "rrrrri"}))
    assert all(s["checks"].values()) and s["min_bound_ratio"] == 1.0


def test_agreement_counts_the_points_whose_class_differs():
    a = _grid({("pelvis", 0.0): "rrrf"})
    b = _grid({("pelvis", 0.0): "rrff"})
    g = agreement(a, b)
    assert (g["points"], g["agree"], g["share"]) == (4, 3, 0.75)
    assert [(d["impulse_Ns"], d["recovered"], d["recovered_ref"]) for d in g["differ"]] == [
        (30.0, True, False)]


def test_agreement_per_posture():
    ref = _grid({("pelvis", 0.0): "rrrf"})
    a = _grid({("pelvis", 0.0): "rrrf"}).assign(**{"scenario.initial_com_ahead_m": 0.055})
    b = _grid({("pelvis", 0.0): "rfff"}).assign(**{"scenario.initial_com_ahead_m": 0.065})
    g = agreement(pd.concat([a, b], ignore_index=True), ref)
    assert (g["points"], g["agree"]) == (8, 6)
    assert [(p["initial_com_ahead_m"], p["agree"], p["share"]) for p in g["per_posture"]] == [
        (0.055, 4, 1.0), (0.065, 2, 0.5)]
