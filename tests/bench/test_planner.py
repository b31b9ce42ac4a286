"""``pushrec bench planner``: its inputs are the paper studies' published states after the
push, read from ``studies/paper/table*.toml`` (not a copy), and its figures follow."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest
from helpers.paper import PAPER_DIR, TABLES, environment, published

from pushrec_cosim.bench import planner


def test_paper_cases_are_the_study_files_reference():
    cases = planner.paper_cases()
    assert [c[0] for c in cases] == [f"table{t}" for t in TABLES]
    for (_, env, com, vel, P), t in zip(cases, TABLES, strict=True):
        assert env == environment(t)
        np.testing.assert_array_equal(com, published(t, "com_after_push"))
        np.testing.assert_array_equal(vel, published(t, "com_vel_after_push"))
        np.testing.assert_array_equal(P, published(t, "P"))


def test_paper_cases_follow_an_edited_study_file(tmp_path, monkeypatch):
    for t in TABLES:
        shutil.copy(PAPER_DIR / f"table{t}.toml", tmp_path)
    f = tmp_path / "table4.toml"
    f.write_text(re.sub(r"^P = \{ value = \[[^\]]*\]", "P = { value = [1.0, 2.0, 3.0]",
                        f.read_text(), flags=re.M))
    monkeypatch.setattr("pushrec_cosim.commands.check.PAPER_DIR", tmp_path)
    cases = {c[0]: c for c in planner.paper_cases()}
    np.testing.assert_array_equal(cases["table4"][4], [1.0, 2.0, 3.0])


def test_planner_figures():
    figs = planner.run(repeats=2)
    assert len(figs) == 4 * 4  # 4 cases x (fall indicator, support change, regions, total)
    for t in TABLES:
        (total,) = [f for f in figs if f["name"] == f"planner.table{t}.total"]
        assert total["n"] == 2 and 0 < total["median_s"] <= total["p90_s"]
        assert total["distance_to_published_P_m"] == pytest.approx(
            np.linalg.norm(np.subtract(total["P"], published(t, "P"))))
    (hand,) = [f for f in figs if f["name"] == "planner.env3_hand.total"]
    # the hand case: a push towards env3's wall, both feet and the right hand planned
    assert hand["limb"] == "right_hand" and hand["candidates"] == 3
    assert hand["target_s"] == planner.TARGET_HAND_TOTAL_S
    assert 0 < hand["median_s"] <= hand["p90_s"]
