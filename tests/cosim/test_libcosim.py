"""PushRecovery.ssp in OSP libcosim (libcosimpy): an external, Jacobi-type master."""

import sys
from pathlib import Path

import numpy as np
import pytest
from helpers.libcosim import run_libcosim

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.cosim.ssp import MASTER_INPUTS, system_structure, unconnected_inputs
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
OSP = "{http://opensimulationplatform.com/SSP/OSPAnnotations}"


def table4():
    return load_study(REPO / "studies/paper/table4.toml").base_run()


def test_without_libcosimpy_the_runner_names_the_extra(monkeypatch, tmp_path):
    from pushrec_cosim.cosim.libcosim import run_ssp
    from pushrec_cosim.errors import MissingExtra

    monkeypatch.setitem(sys.modules, "libcosimpy", None)  # as if not installed
    with pytest.raises(MissingExtra, match=r"libcosimpy: pip install 'pushrec-cosim\[dev\]'"):
        run_ssp(tmp_path, table4())


def test_every_input_is_connected_but_the_planners_stopped():
    assert unconnected_inputs() == list(MASTER_INPUTS) == [("Planner", "stopped")]


def test_ssp_step_is_the_physics_step_and_divides_the_period():
    run = table4()
    algo = system_structure(run.to_json()).find(f".//{OSP}FixedStepAlgorithm")
    assert float(algo.get("baseStepSize")) == run.plant.time_step == 0.001
    algo = system_structure(run.to_json(), 0.005).find(f".//{OSP}FixedStepAlgorithm")
    assert float(algo.get("baseStepSize")) == 0.005
    with pytest.raises(ValueError, match="must divide the controller period"):
        system_structure(run.to_json(), 0.003)


@pytest.fixture(scope="module")
def table4_runs(fmu_dir, tmp_path_factory):
    """(FMPy result, libcosim summary) of Table IV; libcosim at the SSP's own step."""
    import libcosimpy  # noqa: F401  (the dev extra: CI installs it, a missing one fails)

    run = table4()
    summary = run_libcosim(fmu_dir, run, tmp_path_factory.mktemp("ssp"))
    return run_fmu(run, fmu_dir=fmu_dir), summary


@pytest.mark.slow
def test_libcosim_runs_the_ssp_and_plans_the_same_step(table4_runs):
    ref, lc = table4_runs
    assert lc["step_s"] == 0.001 and lc["libcosim_ok"]  # the SSP's own step, lc["stderr_tail"]
    assert lc["support_change"] and lc["limb"] == ref.summary["limb"]
    # the planner sees the same state at t_BR up to the one-communication-step delay
    assert np.abs(np.subtract(lc["P"], ref.summary["P"])).max() < 0.01


@pytest.mark.slow
def test_libcosim_recovers_on_table_iv_as_the_fmpy_master(table4_runs):
    ref, lc = table4_runs
    assert lc["recovered"], f"{lc['fall_reason']}\n{lc['stderr_tail']}"
    assert ref.summary["recovered"]
    assert np.abs(np.subtract(lc["touchdown_position"],
                              ref.summary["touchdown_position"])).max() < 0.02
    assert abs(lc["time_to_stop_s"] - ref.summary["time_to_stop_s"]) < 0.15
    # COM trajectories at the controller's sampling points (both masters: state at k T)
    frame = ref.timeseries
    t_ref = np.round(frame["t [s]"].to_numpy(), 6)
    t_lc = np.round(np.asarray(lc["trajectory"]["t"]), 6)
    common, i_ref, i_lc = np.intersect1d(t_ref, t_lc, return_indices=True)
    assert len(common) >= 250
    com_ref = frame[["com.x [m]", "com.y [m]", "com.z [m]"]].to_numpy()[i_ref]
    com_lc = np.asarray(lc["trajectory"]["com"])[i_lc]
    assert np.abs(com_lc - com_ref).max() < 0.05  # m
