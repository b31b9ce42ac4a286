"""Each FMU imports only what it needs, and runs from an environment with only its
requirements (resources/requirements.txt)."""

import json
import os
import subprocess
import sys
import venv
import zipfile

import pytest

#: never in an FMU: the study, report and benchmark layers and their libraries
NOWHERE = {"pandas", "pyarrow", "matplotlib", "jinja2", "weasyprint", "dask", "cvxpy",
           "pushrec_cosim.study", "pushrec_cosim.report", "pushrec_cosim.bench",
           "pushrec_cosim.recovery.log", "pushrec_cosim.recovery.loop"}
NOT_IN = {"Plant": {"casadi", "clarabel", "daqp", "proxsuite"},
          "Controller": {"pybullet", "casadi", "clarabel", "proxsuite"},
          "Planner": {"pybullet", "proxsuite"}}
#: the Planner plans (CasADi NLP) with a forward COM velocity
START = {"Planner": {"com_vel[2]": 0.8}}

SCRIPT = """
import json, sys
from fmpy import simulate_fmu
before = set(sys.modules)
r = simulate_fmu(sys.argv[1], stop_time=0.2, output_interval=0.01,
                 start_values=json.loads(sys.argv[2]))
new = sorted(m for m in set(sys.modules) - before)
print("MODULES " + json.dumps({"rows": len(r), "modules": new}))
"""


def simulate(python, fmu, unit, cwd, env=None):
    p = subprocess.run([str(python), "-c", SCRIPT, str(fmu), json.dumps(START.get(unit, {}))],
                       capture_output=True, text=True, cwd=cwd, timeout=900, env=env)
    lines = [x for x in p.stdout.splitlines() if x.startswith("MODULES ")]
    assert p.returncode == 0 and lines, p.stderr[-3000:]
    return json.loads(lines[-1].removeprefix("MODULES "))


@pytest.mark.parametrize("unit", ["Plant", "Controller", "Planner"])
def test_fmu_imports_only_what_it_needs(fmu_dir, unit, tmp_path):
    out = simulate(sys.executable, fmu_dir / f"{unit}.fmu", unit, tmp_path)
    assert out["rows"] == 21
    modules = set(out["modules"])
    tops = {m.split(".")[0] for m in modules}
    assert not (NOWHERE | NOT_IN[unit]) & (modules | tops)
    if unit == "Planner":
        assert "casadi" in tops  # it did plan: the test would see a CasADi import


@pytest.mark.slow
@pytest.mark.parametrize("unit", ["Plant", "Controller", "Planner"])
def test_fmu_runs_in_a_venv_with_only_its_requirements(fmu_dir, tmp_path, unit):
    with zipfile.ZipFile(fmu_dir / f"{unit}.fmu") as z:
        reqs = z.read("resources/requirements.txt").decode().split()
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True, clear=True)
    python = env_dir / "bin" / "python"
    p = subprocess.run([str(python), "-m", "pip", "install", "-q", "fmpy", *reqs],
                       capture_output=True, text=True, timeout=1800,
                       env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert p.returncode == 0, p.stderr[-3000:]
    alone = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    out = simulate(python, fmu_dir / f"{unit}.fmu", unit, tmp_path, alone)
    assert out["rows"] == 21
