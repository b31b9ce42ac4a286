"""The three masters share the step protocol: each runs with the fake plant swapped in."""

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.plant.factory import plant_for_run
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
WALL = ("wall_time_s", "real_time_factor", "offline_time_s")
FALL = '{"engine": "fake", "fall_at_s": 0.3, "fall_reason": "scripted fall"}'


@pytest.fixture(scope="module")
def run():
    run = load_study(REPO / "studies/paper/table4.toml").base_run()
    return run.model_copy(update={"scenario": run.scenario.model_copy(
        update={"duration": 0.8})})


def _same(a, b):
    assert list(a.timeseries.columns) == list(b.timeseries.columns)
    assert np.array_equal(a.timeseries.to_numpy(), b.timeseries.to_numpy())
    assert {k: v for k, v in a.summary.items() if k not in WALL} == \
        {k: v for k, v in b.summary.items() if k not in WALL}
    assert [p["t_s"] for p in a.plans] == [p["t_s"] for p in b.plans]


def test_fmpy_master_with_an_inprocess_fake_plant_equals_the_loop(fmu_dir, run):
    ref = run_recovery(run, plant=plant_for_run(run, engine="fake"))
    plant = plant_for_run(run, engine="fake")
    res = run_fmu(run, fmu_dir=fmu_dir, plant=plant)
    assert res.summary["recovered"] and len(plant.taus) == 80
    _same(res, ref)


def test_fmpy_master_with_the_plant_fmu_on_the_fake_engine_equals_the_loop(fmu_dir, run):
    ref = run_recovery(run, plant=plant_for_run(run, engine="fake"))
    _same(run_fmu(run, fmu_dir=fmu_dir, plant_engine="fake"), ref)


def test_a_fall_of_the_fake_plant_fmu_ends_the_run(fmu_dir, run):
    res = run_fmu(run, fmu_dir=fmu_dir, plant_engine=FALL)
    assert res.summary["fall_reason"] == "fall at t=0.30 s: scripted fall"
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.29)


@pytest.mark.slow
def test_libcosim_runs_the_ssp_with_the_fake_plant(fmu_dir, run, tmp_path):
    pytest.importorskip("libcosimpy", reason="libcosimpy is not installed")
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        z.extractall(tmp_path)
    (tmp_path / "run.json").write_text(run.to_json())
    results = {}
    for name, engine in (("still", "fake"), ("fall", FALL)):
        p = subprocess.run([sys.executable, "-m", "pushrec_cosim.cosim.libcosim",
                            str(tmp_path), str(tmp_path / "run.json"), "", engine],
                           capture_output=True, text=True, timeout=600)
        lines = [x for x in p.stdout.splitlines() if x.startswith("LIBCOSIM ")]
        assert lines, f"no summary (exit {p.returncode}): {p.stderr[-1500:]}"
        results[name] = json.loads(lines[-1].removeprefix("LIBCOSIM "))
    still, fall = results["still"], results["fall"]
    assert still["libcosim_ok"] and still["recovered"] and not still["support_change"]
    assert still["time_to_stop_s"] == pytest.approx(0.1)
    assert fall["fall_reason"] == "fall at t=0.300 s: scripted fall"
