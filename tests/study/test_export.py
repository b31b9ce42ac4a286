"""`pushrec export`: CSV and MAT files that give back the stored Parquet time series."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from helpers.fake_run import fake_paper_results

from pushrec_cosim.cli import main
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.study import load_timeseries
from pushrec_cosim.study.results import read_parquet


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Table IV for 0.9 s, closed loop on the fake plant (real log columns)."""
    return fake_paper_results(tmp_path_factory.mktemp("export"), 4)


def _only_run(results):
    (path,) = (results / "runs").glob("*.parquet")
    return path


def test_the_stored_columns_are_named_with_units_in_the_schema(results):
    path = _only_run(results)
    vh = build_vh()
    frame = load_timeseries(results, path.stem)
    assert list(frame.columns) == C.run_columns(
        vh.joint_names, ("left_foot", "right_foot", "left_hand", "right_hand"), 39)
    assert len(frame) == 91 and frame["t [s]"].iloc[-1] == pytest.approx(0.9)
    schema = pq.read_schema(path)
    assert schema.field("q.left_knee [rad]").metadata == {b"unit": b"rad"}
    assert schema.field("tau.right_hip_flexion [N.m]").metadata == {b"unit": b"N.m"}
    units = json.loads(schema.metadata[b"pushrec.units"])
    assert units["com.x [m]"] == "m" and units["q.base.qw [-]"] == "-"
    assert set(units) == set(frame.columns)


def test_csv_and_mat_give_back_the_parquet(results, tmp_path, capsys):
    from scipy.io import loadmat

    path = _only_run(results)
    rc = main(["export", str(results), "--csv", str(tmp_path / "csv"), "--mat",
               str(tmp_path / "m" / "r.mat"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["runs"] == 1 and out["with_time_series"] == 1
    ref = read_parquet(path)

    back = pd.read_csv(tmp_path / "csv" / f"{path.stem}.csv", float_precision="round_trip")
    assert list(back.columns) == list(ref.columns)
    assert np.array_equal(back.to_numpy(), ref.to_numpy())  # exact: CSV floats round-trip
    runs = pd.read_csv(tmp_path / "csv" / "runs.csv")
    assert list(runs["key"]) == [path.stem] and "plans" not in runs
    summary = json.loads(pq.read_schema(path).metadata[b"pushrec.run"])["summary"]
    assert json.loads(runs["com_vel_after_push"][0]) == summary["com_vel_after_push"]

    m = loadmat(tmp_path / "m" / "r.mat", simplify_cells=True)
    run = m["runs"] if isinstance(m["runs"], dict) else m["runs"][0]
    assert m["study"] == json.loads((results / "study.json").read_text())["name"]
    assert run["key"] == path.stem and run["status"] == "done"
    assert list(run["columns"]) == list(ref.columns)
    assert np.array_equal(run["data"], ref.to_numpy())
    assert np.array_equal(run["ts"]["q"]["left_knee"], ref["q.left_knee [rad]"].to_numpy())
    assert np.array_equal(run["ts"]["q"]["base"]["qw"], ref["q.base.qw [-]"].to_numpy())
    assert np.array_equal(run["ts"]["force"]["left_foot"]["z"],
                          ref["force.left_foot.z [N]"].to_numpy())
    assert run["units"]["q"]["left_knee"] == "rad" and run["units"]["com_vel"]["y"] == "m/s"
    assert json.loads(run["summary_json"]) == summary


def test_one_run_file_and_a_key_prefix_select_the_same_run(results, tmp_path, capsys):
    path = _only_run(results)
    assert main(["export", str(path), "--csv", str(tmp_path / "a")]) == 0
    assert main(["export", str(results), "--run", path.stem[:6], "--csv",
                 str(tmp_path / "b")]) == 0
    capsys.readouterr()
    for d in ("a", "b"):
        assert sorted(p.name for p in (tmp_path / d).iterdir()) == \
            sorted([f"{path.stem}.csv", "runs.csv"])


@pytest.mark.parametrize("args, says", [
    (["{tmp}/nowhere", "--csv", "{tmp}/out"], "results folder not found"),
    (["{results}", "--run", "zzz", "--csv", "{tmp}/out"], "no finished run whose key"),
    (["{results}"], "nothing to write"),
    (["{results}", "--mat", "{tmp}"], "is a folder, not a file"),
    (["{results}/study.json", "--csv", "{tmp}/out"], "not a results folder or a run file"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(results, tmp_path, capsys, args,
                                                          says):
    before = sorted(tmp_path.iterdir())
    argv = [a.format(tmp=tmp_path, results=results) for a in args]
    assert main(["export", *argv]) == 2
    err = capsys.readouterr()
    assert err.out == "" and says in err.err and err.err.count("\n") == 1
    assert sorted(tmp_path.iterdir()) == before
