"""``pushrec bench`` without ``--json``: a table with each figure's breakdown."""

from __future__ import annotations

import argparse
import json

from rich.console import Console

from pushrec_cosim.bench.table import breakdown, render
from pushrec_cosim.commands import bench

WBC = {"name": "wbc_step_daqp", "median_s": 0.0025, "p90_s": 0.003, "n": 200,
       "dynamics_median_s": 0.0005, "build_median_s": 0.0004, "solve_median_s": 0.0012,
       "rest_median_s": 0.0004, "iterations_median": 25.0, "default": True}
PLANNER = [{"name": f"planner.table3.{k}", "median_s": 0.01, "p90_s": 0.02, "n": 20,
            "target_s": None, "P": [0.0, 0.7, 0.1]} for k in ("fall_indicator", "total")]


def test_wbc_breakdown_is_dynamics_build_solve_and_the_rest():
    text = breakdown(WBC)
    assert text == "dynamics 0.500 / build 0.400 / solve 1.200 / rest 0.400 ms"


def test_table_lists_every_figure_in_ms():
    console = Console(record=True, width=200)
    console.print(render({"cpu": "x86_64", "cores": 2, "python": "3.11"}, [WBC, *PLANNER]))
    out = console.export_text()
    for name in ("wbc_step_daqp", "planner.table3.fall_indicator", "planner.table3.total"):
        assert name in out
    assert "2.500" in out and "dynamics 0.500" in out and "10.000" in out


def _run(monkeypatch, capsys, json_flag):
    class Fake:
        @staticmethod
        def run(**kwargs):
            return [WBC]

    monkeypatch.setattr(bench.importlib, "import_module", lambda name: Fake)
    args = argparse.Namespace(target="wbc", repeats=None, json=json_flag)
    assert bench.run(args) == 0
    return capsys.readouterr().out


def test_json_is_one_object_and_the_table_is_not(monkeypatch, capsys):
    out = _run(monkeypatch, capsys, True)
    obj = json.loads(out)
    assert obj["figures"] == [WBC]
    out = _run(monkeypatch, capsys, False)
    assert "wbc_step_daqp" in out and "breakdown" in out
