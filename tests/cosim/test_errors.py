"""Bad input: NaN into an FMU input, a failing unit, missing or corrupt .fmu files."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.cosim.exchange import Exchange
from pushrec_cosim.cosim.fmi import FMUInstance, failure_reason
from pushrec_cosim.cosim.master import run_fmu
from pushrec_cosim.errors import FMUCallError, StudySpecError
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def table4():
    return load_study(REPO / "studies/paper/table4.toml").base_run()


def _plant(fmu_dir, run):
    u = FMUInstance("Plant", fmu_dir / "Plant.fmu")
    u.call("setupExperiment", startTime=0.0)
    u.call("enterInitializationMode")
    u.call("setString", [u.vr["run_json"]], [run.to_json()])
    u.call("exitInitializationMode")
    return u


def test_nan_input_is_refused_with_an_error_log(fmu_dir, table4):
    u = _plant(fmu_dir, table4)
    try:
        with pytest.raises(FMUCallError) as err:
            u.call("setReal", [u.vr["tau[7]"]], [float("nan")])
        assert err.value.fmu == "Plant" and err.value.function == "fmi2SetReal"
        assert any("tau[7]" in m and "not finite" in m for m in err.value.log)
        assert (3, err.value.log[0]) in u.messages  # logged with status fmi2Error
        # the step after the refused input fails with fmi2Error (the FMU binary turns
        # pythonfmu's fmi2Discard into fmi2Error: a master must not carry on quietly)
        with pytest.raises(FMUCallError) as step:
            u.call("doStep", 0.0, 0.01)
        assert step.value.status == "fmi2Error"
        assert any("doStep refused" in m for m in step.value.log)
    finally:
        u.close()


def test_master_reports_a_nan_as_a_failed_run(fmu_dir, table4, monkeypatch):
    feed = Exchange.feed

    def poisoned(self, unit, extra=None):
        if unit == "Plant" and self.units["Plant"].t >= 0.05 - 1e-9:
            self.values["Controller"]["tau[3]"] = float("nan")
        return feed(self, unit, extra)

    monkeypatch.setattr(Exchange, "feed", poisoned)
    res = run_fmu(table4, fmu_dir=fmu_dir)
    assert res.summary["recovered"] is False
    assert "FMU call failed: Plant: fmi2SetReal" in res.summary["fall_reason"]
    assert "tau[3] = nan" in res.summary["fall_reason"]
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.05)


def test_bad_parameters_fail_at_initialisation(fmu_dir, table4):
    u = FMUInstance("Controller", fmu_dir / "Controller.fmu")
    try:
        u.call("setupExperiment", startTime=0.0)
        u.call("enterInitializationMode")
        u.call("setString", [u.vr["run_json"]], [table4.to_json()])
        u.call("setReal", [u.vr["controller_period"]], [0.0015])
        with pytest.raises(FMUCallError) as err:
            u.call("exitInitializationMode")
        assert "bad parameters" in err.value.log[0]
    finally:
        u.close()


def test_missing_fmu_is_a_spec_error(tmp_path, table4):
    with pytest.raises(StudySpecError, match="not found"):
        run_fmu(table4, fmu_dir=tmp_path)


@pytest.mark.parametrize("damage", ["missing", "corrupt"])
def test_cli_bad_fmu_is_one_line_exit_2(fmu_dir, tmp_path, damage):
    for f in fmu_dir.glob("*.fmu"):
        shutil.copy2(f, tmp_path / f.name)
    if damage == "missing":
        (tmp_path / "Planner.fmu").unlink()
    else:
        (tmp_path / "Planner.fmu").write_bytes(b"not a zip")
    p = subprocess.run([sys.executable, "-m", "pushrec_cosim.cli", "run",
                        str(REPO / "studies/paper/table4.toml"), "--fmu-dir", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "Planner.fmu" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


def test_master_maps_a_failed_qp_to_the_loop_reason():
    err = FMUCallError("Controller", "fmi2DoStep", "fmi2Discard", 0.2)
    err.log = ["controller QP failed: t=0.200 s: infeasible"]
    assert failure_reason(err) == "controller QP failed: t=0.200 s: infeasible"
    assert np.isfinite(err.time_s)
