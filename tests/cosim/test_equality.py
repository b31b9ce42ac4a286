"""Tables III, IV and V through the FMUs: the in-process loop's trajectories, to 1e-9."""

from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
WALL = ("wall_time_s", "real_time_factor", "offline_time_s")


@pytest.mark.slow
@pytest.mark.parametrize("table", ["table3", "table4", "table5"])
def test_fmu_run_equals_the_inprocess_loop(fmu_dir, table):
    run = load_study(REPO / f"studies/paper/{table}.toml").base_run()
    ref, fmu = run_recovery(run), run_fmu(run, fmu_dir=fmu_dir)
    assert list(fmu.timeseries.columns) == list(ref.timeseries.columns)
    assert fmu.timeseries.shape == ref.timeseries.shape
    diff = np.abs(fmu.timeseries.to_numpy() - ref.timeseries.to_numpy())
    assert np.nanmax(diff) <= 1e-9
    assert {k: v for k, v in fmu.summary.items() if k not in WALL} == \
        {k: v for k, v in ref.summary.items() if k not in WALL}
    assert [p["t_s"] for p in fmu.plans] == [p["t_s"] for p in ref.plans]
