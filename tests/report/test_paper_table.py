"""The paper-layout table (pushrec_cosim.report.paper_table): verdicts and reachability."""

from __future__ import annotations

import numpy as np

from pushrec_cosim.report.paper_table import paper_rows, reachability
from pushrec_cosim.simple_model.landing_region import LandingRegion

PUBLISHED = {"scenario.push.force": {"value": [0.0, 600.0, 0.0], "check": False},
             "com_vel_after_push": {"value": [0.01, 0.83, 0.0], "tol": 0.15, "check": True},
             "P": {"value": [-0.17, 0.73, 0.13], "tol": 0.15, "check": True},
             "offline_time_s": {"value": 0.71, "check": False}}


def test_rows_follow_the_paper_order_and_verdicts():
    run = {"scenario.push.force": [0.0, 600.0, 0.0], "com_vel_after_push": [0.0, 0.6, 0.0],
           "P": [-0.13, 0.74, 0.13], "offline_time_s": 0.2}
    rows = {r["key"]: r for r in paper_rows(run, PUBLISHED)}
    assert list(rows) == ["scenario.push.force", "com_vel_after_push", "P", "offline_time_s"]
    assert rows["scenario.push.force"]["verdict"] == "same"
    assert rows["com_vel_after_push"]["verdict"] == "MISS"  # 0.23 m/s off along y
    assert rows["com_vel_after_push"]["diff"] == "(-0.010, -0.230, +0.000)"
    assert rows["P"]["verdict"] == "ok"
    assert rows["offline_time_s"]["ok"] is None
    assert rows["offline_time_s"]["verdict"].startswith("3.5x faster")


def test_a_changed_input_differs_and_a_missing_value_is_a_miss():
    run = {"scenario.push.force": [0.0, 500.0, 0.0], "P": None}
    rows = {r["key"]: r for r in paper_rows(run, PUBLISHED)}
    assert rows["scenario.push.force"]["verdict"] == "differs"
    assert rows["P"]["verdict"] == "MISS" and rows["P"]["ours"] == "-"


def _grid(feasible_fn, spacing=0.05):
    xs, ys = np.meshgrid(np.arange(-0.3, 0.0 + 1e-9, spacing), np.arange(0.5, 0.9 + 1e-9,
                                                                         spacing))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    return LandingRegion({"ground": pts}, {"ground": feasible_fn(pts)}, np.zeros(3),
                         np.zeros(3), spacing)


def test_published_P_inside_and_outside_the_feasible_region():
    region = _grid(lambda p: p[:, 1] >= 0.649)
    assert "lies inside" in reachability(region, [-0.17, 0.71, 0.0])
    out = reachability(region, [-0.15, 0.61, 0.0])
    assert "lies outside" in out and "on an infeasible sample" in out
    assert "0.040 m away" in out  # from y = 0.61 to the feasible row at 0.65
    far = reachability(region, [-0.17, 1.2, 0.0])
    assert "beyond the sampled candidate region" in far
    assert reachability(None, [0, 0, 0]) is None
