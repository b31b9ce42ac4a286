"""``pushrec bench study``: figures are produced (the scaling target is checked by the
benchmark itself on a quiet 2-core machine, not here: a shared CI box is too noisy)."""

from __future__ import annotations

from pushrec_cosim.bench.study import STAND_IN, run


def test_bench_study_figures(monkeypatch):
    monkeypatch.delenv("PUSHREC_RUN_FN", raising=False)
    figs = run(repeats=1, n_runs=4)
    assert [f["name"] for f in figs] == ["study.4_runs.1_worker", "study.4_runs.2_workers"]
    for f in figs:
        assert f["median_s"] > 0 and f["runs_per_minute"] > 0 and f["n"] == 1
        assert f["run_fn"] == STAND_IN and f["stand_in"] is True
    assert figs[1]["scaling_ratio"] > 0 and figs[1]["target_scaling_ratio"] == 1.8
