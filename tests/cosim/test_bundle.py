"""An FMU runs on its bundled pushrec_cosim copy when the importer has none."""

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import json, sys
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__
                    and "editable" not in getattr(f, "__module__", "")]
sys.path[:] = [p for p in sys.path if not (p.startswith(%(repo)r) and "/.venv" not in p)]
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
fmu = %(fmu)r
md = read_model_description(fmu)
d = extract(fmu)
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="Planner", instanceName="p")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
s.doStep(0.0, 0.01)
vr = {v.name: v.valueReference for v in md.modelVariables}
out = {"file": str(sys.modules["pushrec_cosim"].__file__), "dir": str(d),
       "command_id": s.getInteger([vr["command_id"]])[0]}
s.terminate(); s.freeInstance()
print(json.dumps(out))
"""


def test_planner_fmu_uses_its_bundled_package(fmu_dir, tmp_path):
    code = SCRIPT % {"repo": str(REPO), "fmu": str(fmu_dir / "Planner.fmu")}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["file"].startswith(out["dir"]), out
    assert out["command_id"] == 0
