"""The dask.distributed executor: a LocalCluster of 2 workers gives the local results."""

from __future__ import annotations

import sys

import distributed  # the dask extra (in dev: CI installs it, a missing one fails)
import pytest
from study.runfns import BAD_STEP_TIME

from pushrec_cosim.cli import main
from pushrec_cosim.errors import MissingExtra
from pushrec_cosim.study import load, load_study, run_study
from pushrec_cosim.study.executors import make_executor


@pytest.fixture(scope="module")
def cluster():
    import logging

    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.scheduler.worker-saturation": 1.0}):
        c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     dashboard_address=":0", silence_logs=logging.CRITICAL)
    yield c
    c.close()


def _files(root):
    return {p.name: p.read_bytes() for p in sorted((root / "runs").glob("*.parquet"))}


def test_dask_gives_the_local_results_bit_for_bit(small_study, tmp_path, run_fn, cluster):
    run_fn("infeasible")
    study = load_study(small_study)
    local, dsk = tmp_path / "local", tmp_path / "dask"
    run_study(study, local, workers=2, progress=False)
    result = run_study(study, dsk, executor="dask", scheduler=cluster.scheduler_address,
                       progress=False)
    assert (result["done"], result["failed"]) == (4, 2)
    assert _files(local) == _files(dsk) and len(_files(dsk)) == 6
    df = load(dsk)
    assert df.loc[df["method.step_time"] == BAD_STEP_TIME, "reason"].str.contains(
        "PlannerInfeasible").all()


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_dask_records_a_dead_worker(small_study, tmp_path, run_fn, cluster):
    run_fn("crash")
    out = tmp_path / "r"
    result = run_study(load_study(small_study), out, executor="dask",
                       scheduler=cluster.scheduler_address, progress=False)
    assert (result["done"], result["failed"], result["pending"]) == (4, 2, 0)
    df = load(out)
    reasons = df.loc[df["status"] == "failed", "reason"]
    assert reasons.str.startswith("worker crashed: KilledWorker").all()


def test_dask_local_cluster_without_address(small_study, tmp_path, run_fn):
    run_fn("pointmass")
    result = run_study(load_study(small_study), tmp_path / "r", executor="dask", workers=2,
                       progress=False)
    assert result["done"] == 6


def test_bad_scheduler_address_is_bad_input(small_study):
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.study.executors import DaskExecutor

    run = load_study(small_study).runs()[:1]
    ex = DaskExecutor("tcp://127.0.0.1:1", connect_timeout_s=1.0)
    with pytest.raises(StudySpecError, match="cannot reach the Dask scheduler") as err:
        list(ex.run("study.runfns:pointmass", run))
    assert err.value.key == "--scheduler"


def test_without_dask_the_executor_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    with pytest.raises(MissingExtra, match=r"pip install 'pushrec-cosim\[dask\]'") as info:
        make_executor("dask", workers=2)
    assert info.value.extra == "dask"


def test_without_dask_the_cli_says_one_line_and_exits_2(monkeypatch, small_study, tmp_path,
                                                        capsys, run_fn):
    run_fn("infeasible")
    monkeypatch.setitem(sys.modules, "distributed", None)
    rc = main(["study", "run", str(small_study), "--out", str(tmp_path / "out"),
               "--executor", "dask"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("pushrec: the Dask executor needs dask.distributed: pip install "
                          "'pushrec-cosim[dask]'")
