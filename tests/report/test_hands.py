"""The report's hand section (pushrec_cosim.report.hands) on stored stand-in runs: there for
a study whose runs brace with a hand, absent for a feet-only one; its numbers are the
stand-in's brace."""

from __future__ import annotations

import base64

import pandas as pd
import pytest
from report.runfns import HAND_FORCE_N, HAND_FRICTION_SHARE
from report.util import make_results, parse_report

from pushrec_cosim.cli import main
from pushrec_cosim.report import figures_sweep as fs
from pushrec_cosim.report.data import read_results
from pushrec_cosim.report.hands import hand_section

HAND_STUDY = """
[study]
name = "hand-standin"
[scenario]
environment = "env3"
duration = 1.0
[scenario.push]
magnitude = 500.0
direction_deg = 270.0
duration = 0.1
link = "thorax"
[method]
reaction = "contact_change"
limb = "auto"
[design]
type = "full_factorial"
factors = { "scenario.push.magnitude" = [400.0, 500.0], "scenario.environment" = ["env3"] }
"""


@pytest.fixture(scope="module")
def hand_results(tmp_path_factory):
    """Two runs of the hand stand-in (a right-hand brace on env3's wall)."""
    root = tmp_path_factory.mktemp("hands")
    study = root / "hands.toml"
    study.write_text(HAND_STUDY)
    mp = pytest.MonkeyPatch()
    try:
        return make_results(study, root / "r", "report.runfns:hand_stand_in", mp)
    finally:
        mp.undo()


@pytest.fixture(scope="module")
def hand_report(hand_results, tmp_path_factory):
    html = tmp_path_factory.mktemp("hand_rep") / "hands.html"
    assert main(["report", str(hand_results), "--html", str(html), "--no-keyframes",
                 "--no-landing-region"]) == 0
    return parse_report(html)


def _svg_text(fig) -> str:
    src = fig["imgs"][0]["src"]
    assert src.startswith("data:image/svg+xml;base64,")  # vector, like the others
    return base64.b64decode(src.split(",", 1)[1]).decode()


def test_the_hand_section_has_both_figures_per_hand_run(hand_report, hand_results):
    assert "hands" in hand_report.sections
    keys = set(read_results(hand_results).runs["key"])
    figs = [f for f in hand_report.figures if f.get("data-figure", "").startswith("hand-")]
    assert {(f["data-run"], f["data-figure"]) for f in figs} == {
        (k, name) for k in keys for name in ("hand-forces", "hand-regions")}
    for f in figs:
        assert f["imgs"], f["text"]
        _svg_text(f)
    regions = _svg_text(next(f for f in figs if f["data-figure"] == "hand-regions"))
    assert "static region without the hand" in regions
    assert "static region with the right hand" in regions


def test_the_hand_table_shows_the_brace_of_the_stand_in(hand_report):
    (table,) = [t for t in hand_report.tables if t.get("class") == "hands"]
    rows = table["rows"][1:]
    assert len(rows) == 2
    for r in rows:
        _, hand, recovered, surface, peak, mean, use = r
        assert (hand, recovered, surface) == ("right_hand", "yes", "wall.front")
        # the force along the wall's normal is the stand-in's, its friction use its share
        assert float(peak) == pytest.approx(HAND_FORCE_N, abs=0.5)
        assert float(mean) == pytest.approx(HAND_FORCE_N, abs=0.5)
        assert float(use) == pytest.approx(HAND_FRICTION_SHARE, abs=0.005)


def test_the_success_map_names_the_chosen_limb_per_cell(hand_report):
    (m,) = [f for f in hand_report.figures if f.get("data-figure") == "success-map"]
    assert _svg_text(m).count("R hand") == 2  # one per cell (2 levels x 1 level)


def test_no_hand_section_for_a_feet_only_study(paper_like):
    for d in paper_like:
        assert hand_section(read_results(d), detailed=True) is None


def test_cell_limbs_names_each_chosen_limb_once():
    df = pd.DataFrame({"limb": ["right_hand", "left_foot", "right_hand", None]})
    assert fs.cell_limbs(df) == "L foot, R hand"
    assert fs.cell_limbs(pd.DataFrame({"limb": [None]})) == "-"



def test_the_hand_figures_mark_the_hand_plans_times():
    """A run whose first plan was stable and whose hand plan came 0.1 s later: t_BR and
    t_E are the hand plan's, in run time."""
    from pushrec_cosim.report.hands import _events, hand_plan

    plans = [{"limb": None, "t_BR": 0.1, "t_E": None, "t_offset_s": 0.0},
             {"limb": "right_hand", "t_BR": 0.1, "t_E": 0.3, "t_offset_s": 0.1}]
    row = pd.Series({"plans": plans, "scenario.push.onset": 0.0,
                     "scenario.push.duration": 0.1, "t_BR": 0.1, "t_E": 0.4})
    plan = hand_plan(row)
    assert plan is plans[1]
    ev = _events(row, plan)
    assert ev["t_BR"] == pytest.approx(0.2) and ev["t_E"] == pytest.approx(0.4)
    assert hand_plan(pd.Series({"plans": plans[:1]})) is None
