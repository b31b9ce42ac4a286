"""The report's figures: event markers, vector output, sweep figures chosen by the design,
the parameters that differ, and a report built from a stored fake run (no simulator)."""

from __future__ import annotations

import base64
import itertools

import numpy as np
import pandas as pd
import pytest

from pushrec_cosim.report import figures as F
from pushrec_cosim.report import figures_sweep as fs

PAPER_EVENTS = {"t_I": 0.0, "t_B": 0.1, "t_BR": 0.1, "t_E": 0.3, "stop": 0.61}


def _svg(uri: str) -> str:
    head, data = uri.split(",", 1)
    assert head == "data:image/svg+xml;base64"
    return base64.b64decode(data).decode()


def test_coinciding_events_share_one_label():
    labels = [lb for lb, _, _ in F.merge_events(PAPER_EVENTS, 0.01)]
    assert labels == ["t_I", "t_B = t_BR", "t_E", "stop"]


@pytest.mark.parametrize("events", [PAPER_EVENTS, {"t_I": 0.0, "t_B": 0.05, "t_BR": 0.1,
                                                   "t_E": 0.12, "stop": 0.14}])
def test_event_labels_never_overlap(events):
    fig, ax = F.new_figure(6.4, 2.0)
    ax.plot([0, 1.5], [0, 1])
    ax.set_xlim(*F.DETAIL_WINDOW_S)
    F.mark_events(ax, events)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(r) for t in ax.texts]
    assert len(boxes) == len(F.merge_events(events, 0.012 * 1.5))
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)
    axes_top = ax.get_window_extent(r).y1
    assert all(b.y0 >= axes_top for b in boxes)  # along the top, above the data


def _sweep_frame(factors: dict[str, list]) -> pd.DataFrame:
    rows = []
    for i, levels in enumerate(itertools.product(*factors.values())):
        row = dict(zip(factors, levels, strict=True))
        row.update({"status": "done", "recovered": bool(i % 3), "time_to_stop_s": 0.5 + 0.01 * i,
                    "scenario.push.direction_deg": row.get("scenario.push.direction_deg", 0.0),
                    "scenario.push.magnitude": row.get("scenario.push.magnitude", 40.0),
                    "scenario.push.duration": 0.1, "key": f"k{i}", "point": i})
        rows.append(row)
    return pd.DataFrame(rows)


def test_no_impulse_polar_for_a_design_that_keeps_the_impulse():
    factors = {"method.step_time": [0.15, 0.2, 0.25], "method.w_omega": [1.0, 2.0]}
    assert fs.impulse_polar(_sweep_frame(factors), list(factors)) is None


def test_response_curve_has_a_legend_for_both_axes():
    factors = {"method.step_time": [0.15, 0.2, 0.25]}
    (_, uri), = fs.response_curves(_sweep_frame(factors), list(factors))
    svg = _svg(uri)
    assert "share recovered" in svg and "time to stop (recovered)" in svg
    assert svg.count('id="legend_') == 1


def test_only_the_differing_parameters_are_listed():
    from pushrec_cosim.report.assemble import differing_parameters

    class S:
        def __init__(self, df):
            self.runs = df

    a = S(pd.DataFrame({"scenario.push.force": [[0.0, 600.0, 0.0]], "method.w_v": [1.0],
                        "method.w_omega": [1.0], "plant.time_step": [0.001]}))
    b = S(pd.DataFrame({"scenario.push.force": [[0.0, -400.0, 0.0]] * 3,
                        "method.w_v": [1.0] * 3, "method.w_omega": [1.0, 2.0, 3.0],
                        "plant.time_step": [0.001] * 3}))
    rows, same = differing_parameters([a, b])
    got = {r["key"]: r["values"] for r in rows}
    assert same == 2
    assert got == {"method.w_omega": ["1", "3 levels: 1 .. 3"],
                   "scenario.push.force": ["(0.000, 600.000, 0.000)",
                                           "(0.000, -400.000, 0.000)"]}


def test_report_of_a_stored_fake_run_has_the_vector_figures(fake_table3):
    from pushrec_cosim.report.assemble import build_context
    from pushrec_cosim.report.data import read_results

    ctx = build_context([read_results(fake_table3)], keyframes=False, landing=False)
    (study,) = ctx["studies"]
    (run,) = study["runs"]
    figs = {f["id"]: f for f in run["figures"]}
    assert set(figs) == {"top-view", "com-motion", "energies", "momentum", "contact-forces",
                         "cop", "joints"}
    for f in figs.values():
        assert f["uri"], f"{f['id']}: {f['note']}"
        svg = _svg(f["uri"])
        assert "<image" not in svg  # vector, no raster inside
    assert "t_B = t_BR" in _svg(figs["momentum"]["uri"])
    assert "left foot (on ground)" in _svg(figs["contact-forces"]["uri"])
    (paper,) = study["paper"]
    keys = [r["key"] for r in paper["rows"]]
    assert keys == ["scenario.push.force", "scenario.push.duration", "com_after_push",
                    "com_vel_after_push", "method.w_omega", "method.w_v", "P",
                    "offline_time_s"]
    assert {r["verdict"] for r in paper["rows"][:2]} == {"same"}
    assert paper["reach"] is None  # no landing region sampled here
    assert np.isfinite(run["timings"]["figures_s"])
