"""Tables III-V pushed at the pelvis, the abdomen and the thorax, under both masters.

The push point is not given by the paper (docs/deviations.md); a recovery that holds only
for one point would be an accident of the controller. 18 runs: the three tables x the
three push points x the FMPy master and libcosim.
"""

from pathlib import Path

import pytest
from helpers.libcosim import run_libcosim

from pushrec_cosim.cosim import run_fmu
from pushrec_cosim.study import load_study

PAPER = Path(__file__).resolve().parents[2] / "studies" / "paper"
FILES = {"thorax": "{}", "pelvis": "pelvis/{}", "abdomen": "abdomen/{}"}


def _run(table: int, link: str):
    run = load_study(PAPER / FILES[link].format(f"table{table}.toml")).base_run()
    assert run.scenario.push.link == link
    return run


@pytest.mark.slow
@pytest.mark.parametrize("link", sorted(FILES))
@pytest.mark.parametrize("table", [3, 4, 5])
def test_fmpy_master_recovers(fmu_dir, table, link):
    s = run_fmu(_run(table, link), fmu_dir=fmu_dir).summary
    assert s["outcome"] == "recovered", s["fall_reason"]


@pytest.mark.slow
@pytest.mark.parametrize("link", sorted(FILES))
@pytest.mark.parametrize("table", [3, 4, 5])
def test_libcosim_recovers(fmu_dir, tmp_path, table, link):
    s = run_libcosim(fmu_dir, _run(table, link), tmp_path)
    assert s["outcome"] == "recovered", f"{s['fall_reason']}\n{s['stderr_tail']}"
