"""``pushrec bench study``: figures are produced and follow from the timings (the scaling
target is checked by the benchmark itself on a quiet 2-core machine, not here: a shared CI
box is too noisy)."""

from __future__ import annotations

import os

import pytest

from pushrec_cosim.bench.study import STAND_IN, run


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_bench_study_figures(monkeypatch):
    monkeypatch.delenv("PUSHREC_RUN_FN", raising=False)
    figs = run(repeats=1, n_runs=4)
    assert [f["name"] for f in figs] == ["study.4_runs.1_worker", "study.4_runs.2_workers"]
    one, two = figs
    for f, workers in zip(figs, (1, 2), strict=True):
        assert f["workers"] == workers and f["runs"] == 4 and f["n"] == 1
        assert f["median_s"] > 0 and f["p90_s"] == f["median_s"]  # one sample
        assert f["runs_per_minute"] == pytest.approx(4 * 60.0 / f["median_s"])
        assert f["run_fn"] == STAND_IN and f["stand_in"] is True
    assert "scaling_ratio" not in one
    assert two["scaling_ratio"] == pytest.approx(two["runs_per_minute"] / one["runs_per_minute"])
    assert "PUSHREC_RUN_FN" not in os.environ  # the benchmark's own setting is undone


def test_bench_study_uses_the_given_run_function_and_restores_it(monkeypatch):
    other = "pushrec_cosim.study.standin:run"  # the point mass without the busy work
    monkeypatch.setenv("PUSHREC_RUN_FN", other)
    figs = run(repeats=1, n_runs=2)
    assert {f["run_fn"] for f in figs} == {other}
    assert not any(f["stand_in"] for f in figs)
    assert os.environ["PUSHREC_RUN_FN"] == other
