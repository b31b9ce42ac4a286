"""Running studies with the local executor: results, resume, failures, determinism."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from study.runfns import BAD_STEP_TIME
from study.util import cli_env, pushrec

from pushrec_cosim.cli import main
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study import MEASURED_FIELDS, RUN_FIELDS, load, load_study, run_study, status
from pushrec_cosim.study.results import read_parquet
from pushrec_cosim.study.store import Store


def _files(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((root / "runs").glob("*.parquet"))}


def test_run_status_and_load(small_study, tmp_path, run_fn):
    run_fn("pointmass")
    study = load_study(small_study)
    out = tmp_path / "r"
    result = run_study(study, out, workers=2, progress=False)
    assert result["done"] == 6 and result["failed"] == 0 and result["pending"] == 0
    df = load(out)
    assert len(df) == 6 and list(df["key"]) == [r.key for r in study.runs()]
    assert df.attrs["factors"] == ["method.step_time", "scenario.push.magnitude"]
    assert set(RUN_FIELDS) <= set(df.columns) and "method.w_v" in df.columns
    assert list(df["method.step_time"]) == [0.15, 0.15, 0.2, 0.2, 0.25, 0.25]
    # the stand-in falls at 1500 N for 0.1 s, recovers at 300 N
    assert df.groupby("scenario.push.magnitude")["recovered"].all().to_dict() == \
        {300.0: True, 1500.0: False}
    assert (df["fall_reason"].notna() == ~df["recovered"].astype(bool)).all()
    assert df["wall_time_s"].gt(0).all()
    combined = read_parquet(out / "results.parquet")
    assert list(combined["key"]) == list(df["key"]) and len(combined.columns) == len(df.columns)
    # the time series of one run
    from pushrec_cosim.study import load_timeseries

    ts = load_timeseries(out, df["key"][0])
    assert ts["t [s]"].iloc[-1] == pytest.approx(2.0) and len(ts) == 201
    # units in the schema: per field and as one map
    import pyarrow.parquet as pq

    schema = pq.read_schema(out / "runs" / f"{df['key'][0]}.parquet")
    assert schema.field("com_vel.x [m/s]").metadata == {b"unit": b"m/s"}
    units = json.loads(schema.metadata[b"pushrec.units"])
    assert units["t [s]"] == "s" and units["push.y [N]"] == "N" and len(units) == len(ts.columns)
    # status, in Python and on the command line
    assert status(out)["done"] == 6
    proc = subprocess.run(pushrec("study", "status", str(out), "--json"), capture_output=True,
                          text=True, check=True)
    st = json.loads(proc.stdout)
    assert (st["done"], st["failed"], st["pending"], st["total"]) == (6, 0, 0, 6)


def test_rerun_skips_finished_runs(small_study, tmp_path, run_fn, monkeypatch):
    run_fn("pointmass")
    log = tmp_path / "log"
    monkeypatch.setenv("PUSHREC_TEST_LOG", str(log))
    out = tmp_path / "r"
    study = load_study(small_study)
    run_study(study, out, workers=2, progress=False)
    before = {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.parquet")}
    again = run_study(study, out, workers=2, progress=False)
    assert again["ran"] == 0 and again["skipped"] == 6
    assert sorted(log.read_text().split()) == sorted(r.key for r in study.runs())
    assert {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.parquet")} == before


def test_infeasible_plan_is_a_failed_result(small_study, tmp_path, run_fn):
    run_fn("infeasible")
    out = tmp_path / "r"
    result = run_study(load_study(small_study), out, workers=2, progress=False)
    assert (result["done"], result["failed"]) == (4, 2)
    df = load(out)
    bad = df[df["method.step_time"] == BAD_STEP_TIME]
    assert (bad["status"] == "failed").all()
    assert bad["reason"].str.contains("PlannerInfeasible: no_feasible_P: no stabilising").all()
    assert bad["recovered"].isna().all()
    good = df[df["method.step_time"] != BAD_STEP_TIME]
    assert (good["status"] == "done").all() and good["reason"].isna().all()
    st = status(out)
    assert len(st["failed_runs"]) == 2


@pytest.mark.parametrize("workers", [1, 2])
def test_crashed_worker_is_recorded_and_the_study_goes_on(small_study, tmp_path, run_fn,
                                                          workers):
    run_fn("crash")
    out = tmp_path / "r"
    result = run_study(load_study(small_study), out, workers=workers, progress=False)
    assert (result["done"], result["failed"], result["pending"]) == (4, 2, 0)
    df = load(out)
    bad = df[df["method.step_time"] == BAD_STEP_TIME]
    assert (bad["reason"] == "worker crashed: process exited with code 3").all()
    assert (df.loc[df["method.step_time"] != BAD_STEP_TIME, "status"] == "done").all()


def test_other_exceptions_are_worker_crashes(small_study, tmp_path, run_fn):
    run_fn("bug")
    out = tmp_path / "r"
    run_study(load_study(small_study), out, progress=False)
    df = load(out)
    reasons = df.loc[df["status"] == "failed", "reason"]
    assert len(reasons) == 2
    assert reasons.str.startswith("worker crashed: ZeroDivisionError: division by zero").all()


def test_retry_failed(small_study, tmp_path, run_fn):
    out = tmp_path / "r"
    run_fn("infeasible")
    run_study(load_study(small_study), out, progress=False)
    run_fn("pointmass")
    with pytest.raises(StudySpecError, match="run function"):  # results must not mix
        run_study(load_study(small_study), out, progress=False)
    Store(out).root.joinpath("study.json").unlink()  # forget the old run function
    with pytest.raises(StudySpecError, match="not a results folder"):
        run_study(load_study(small_study), out, retry_failed=True, progress=False)
    result = run_study(load_study(small_study), out, retry_failed=True, progress=False,
                       force=True)
    assert (result["ran"], result["failed"]) == (2, 0)


def test_two_runs_give_identical_result_files(small_study, tmp_path, run_fn):
    """Bit for bit: runs/*.parquet, study.json, study.toml. The measured times
    (offline_time_s, wall_time_s, real_time_factor) live in runs/*.timing.json and in the
    matching columns of results.parquet, and are excluded from the comparison."""
    run_fn("pointmass")
    study = load_study(small_study)
    a, b = tmp_path / "a", tmp_path / "b"
    run_study(study, a, workers=2, progress=False)
    run_study(study, b, workers=1, progress=False)
    assert _files(a) == _files(b) and len(_files(a)) == 6
    for name in ("study.json", "study.toml"):
        assert (a / name).read_bytes() == (b / name).read_bytes()
    ra = read_parquet(a / "results.parquet").drop(columns=list(MEASURED_FIELDS))
    rb = read_parquet(b / "results.parquet").drop(columns=list(MEASURED_FIELDS))
    pd.testing.assert_frame_equal(ra, rb)


def test_workers_are_recycled(small_study, tmp_path, run_fn):
    run_fn("pid")
    out = tmp_path / "r"
    run_study(load_study(small_study), out, workers=2, max_runs_per_worker=2, progress=False)
    pids = load(out)["worker_pid"]
    assert pids.nunique() >= 3 and pids.value_counts().max() <= 2


def test_a_folder_is_written_by_one_study_at_a_time(small_study, tmp_path, run_fn):
    run_fn("pointmass")
    out = tmp_path / "r"
    with Store(out).locked(), pytest.raises(StudySpecError, match="another"):
        run_study(load_study(small_study), out, progress=False)


def test_cli_run_json(small_study, tmp_path):
    out = tmp_path / "r"
    proc = subprocess.run(pushrec("study", "run", str(small_study), "--out", str(out),
                                  "--workers", "2", "--json"),
                          capture_output=True, text=True, env=cli_env("study.runfns:pointmass"))
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert (result["done"], result["total"]) == (6, 6)
    assert "6/6" in proc.stderr  # the progress bar


def test_cli_bad_workers(small_study, tmp_path, run_fn, capsys):
    run_fn("pointmass")
    assert main(["study", "run", str(small_study), "--out", str(tmp_path / "r"),
                 "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err


def test_impulse_table_with_the_stand_in(tmp_path, run_fn):
    from pushrec_cosim.study import parse_study
    from pushrec_cosim.study.analysis import impulse_table

    run_fn("pointmass")
    study = parse_study({
        "study": {"name": "imp"},
        "scenario": {"push": {"magnitude": 100.0, "direction_deg": 0.0, "duration": 0.1}},
        "design": {"type": "full_factorial", "factors": {
            "scenario.push.direction_deg": [0.0, 180.0],
            "scenario.push.magnitude": {"low": 200.0, "high": 2000.0, "levels": 10}}}})
    out = tmp_path / "r"
    run_study(study, out, workers=2, progress=False)
    table = impulse_table(load(out))
    assert list(table["direction_deg"]) == [0.0, 180.0] and table.attrs["mass_kg"] == 79.0
    for _, row in table.iterrows():  # a bracket: recovered below, failed above
        assert 20.0 <= row["max_recovered_impulse_Ns"] < row["min_failed_impulse_Ns"] <= 200.0
        assert row["max_recovered_impulse_Ns_per_kg"] == \
            pytest.approx(row["max_recovered_impulse_Ns"] / 79.0)


def test_worker_stdout_does_not_pollute_json(small_study, tmp_path):
    proc = subprocess.run(pushrec("study", "run", str(small_study), "--out", str(tmp_path / "r"),
                                  "--workers", "2", "--json"),
                          capture_output=True, text=True, env=cli_env("study.runfns:noisy"))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["done"] == 6
    assert "chatter from C" in proc.stderr


def test_extra_summary_fields_of_mixed_types_still_combine(small_study, tmp_path, run_fn):
    run_fn("mixed")
    out = tmp_path / "r"
    run_study(load_study(small_study), out, progress=False)
    assert set(load(out)["note"]) == {1.5, "text"}
    combined = read_parquet(out / "results.parquet")  # stored as JSON text there
    assert set(combined["note"]) == {"1.5", '"text"'} and len(combined) == 6
