"""PushRecovery.ssp in OSP libcosim (libcosimpy): an external, Jacobi-type master."""

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
pytest.importorskip("libcosimpy", reason="libcosimpy is not installed (pip install libcosimpy)")


@pytest.fixture(scope="module")
def table4_libcosim(fmu_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp("ssp")
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        z.extractall(folder)
    run = load_study(REPO / "studies/paper/table4.toml").base_run()
    (folder / "run.json").write_text(run.to_json())
    p = subprocess.run([sys.executable, "-m", "pushrec_cosim.cosim.libcosim", str(folder),
                        str(folder / "run.json")], capture_output=True, text=True, timeout=600)
    lines = [x for x in p.stdout.splitlines() if x.startswith("LIBCOSIM ")]
    assert lines, f"libcosim run gave no summary (exit {p.returncode}): {p.stderr[-1500:]}"
    return run, json.loads(lines[-1].removeprefix("LIBCOSIM "))


@pytest.mark.slow
def test_libcosim_runs_the_ssp_and_plans_the_same_step(fmu_dir, table4_libcosim):
    run, summary = table4_libcosim
    ref = run_fmu(run, fmu_dir=fmu_dir).summary
    assert summary["support_change"] and summary["limb"] == ref["limb"]
    # The planner sees the same state at t_BR up to the one-step delay of the torques.
    assert max(abs(a - b) for a, b in zip(summary["P"], ref["P"], strict=True)) < 0.1


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason="with libcosim's Jacobi master the torques reach the "
                   "plant one period late; the whole-body QP then fails just before touch-down "
                   "(t ~ 0.27 s) with the current controller")
def test_libcosim_recovers_on_table_iv(table4_libcosim):
    _, summary = table4_libcosim
    assert summary["recovered"], summary["fall_reason"]
