"""Run keys carry the result format and the numerics' code version: results from other
code are never reused silently, and the runner says how many it recomputed and why."""

from __future__ import annotations

import pandas as pd
import pytest

from pushrec_cosim.config import run as run_module
from pushrec_cosim.config.versions import RESULT_FORMAT, numerics_version
from pushrec_cosim.study import load_study
from pushrec_cosim.study.runner import run_study
from pushrec_cosim.study.store import Store
from pushrec_cosim.study.worker import encode


def _old_record(run, monkeypatch):
    """A result of ``run`` as code of another numerics version would have stored it."""
    monkeypatch.setattr(run_module, "numerics_version", lambda: "0123456789ab")
    monkeypatch.setattr("pushrec_cosim.study.worker.numerics_version",
                        lambda: "0123456789ab")
    old = run_module.ResolvedRun.from_json(run.to_json())  # key not yet cached
    record = encode(old, "done", None, {"recovered": True}, pd.DataFrame({"time_s": [0.0]}))
    monkeypatch.undo()
    return old.key, record


def test_the_key_changes_with_the_code_version(small_study, monkeypatch):
    run = load_study(small_study).base_run()
    key_now = run.key
    old_key, _ = _old_record(run, monkeypatch)
    assert old_key != key_now
    assert run_module.ResolvedRun.from_json(run.to_json()).key == key_now


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_results_of_other_code_are_recomputed_and_counted(small_study, tmp_path,
                                                         run_fn, monkeypatch):
    run_fn("pointmass")
    study = load_study(small_study)
    out = tmp_path / "r"
    old_key, record = _old_record(study.runs()[0], monkeypatch)
    Store(out).runs_dir.mkdir(parents=True)
    Store(out).write(record)
    result = run_study(study, out, progress=False)
    why = f"code version 0123456789ab -> {numerics_version()}"
    assert result["recomputed"] == {why: 1}
    assert result["ran"] == len(study.runs())
    assert Store(out).meta(study.runs()[0].key)["numerics"] == numerics_version()
    assert Store(out).meta(study.runs()[0].key)["format"] == RESULT_FORMAT
    again = run_study(study, out, progress=False)
    assert again["ran"] == 0 and again["recomputed"] == {}  # this code's results reused


def test_a_worker_with_other_code_refuses_the_run(small_study, run_fn):
    """A worker whose code gives another key (another numerics version) does not run the
    study's run: a failed record under the study's key says why."""
    from pushrec_cosim.study.worker import execute, read_meta

    fn = run_fn("pointmass")
    run = load_study(small_study).base_run()
    rec = execute(fn, run.to_json(), None, "0" * 16)
    assert rec.key == "0" * 16 and rec.status == "failed"
    assert "worker code differs" in rec.reason and run.key in rec.reason
    import io
    assert read_meta(io.BytesIO(rec.parquet))["key"] == "0" * 16
    ok = execute(fn, run.to_json(), None, run.key)
    assert ok.key == run.key and ok.status == "done"
