"""Exit codes of N processes per FMU per host: the C host, FMPy, libcosim (docs/fmu.md).

``PYTHONPATH=. python docs/measure/fmu_hosts.py FMU_DIR [N]`` (FMU_DIR from ``pushrec fmu
build --out FMU_DIR``; N = 20). The C host steps each FMU 300 times (the Controller and
the Planner at their default inputs, the quiet stance; the Planner with a forward COM
velocity of 0.8 m/s, so that it solves its CasADi NLPs); FMPy simulates each FMU alone
for 0.1 s; libcosim steps the .ssp 50 ms and deletes the execution. Prints one JSON
object: host and FMU -> {exit code: count}. The helpers are tests/cosim/test_hosts.py's.
"""

import collections
import json
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "cosim"))
import test_hosts as th  # noqa: E402
from fmpy import read_model_description  # noqa: E402


def main(fmu_dir: Path, n: int) -> dict:
    """{host and FMU: {exit code: count}} over ``n`` processes each."""
    work = Path(tempfile.mkdtemp(prefix="fmu_hosts_"))
    host = work / "fmi_host"
    cc = shutil.which("cc") or shutil.which("gcc")
    subprocess.run([cc, "-O1", "-o", str(host), str(th.HERE / "fmi_host.c"), "-ldl"],
                   check=True)
    unpacked = {}
    for u in th.UNITS:
        with zipfile.ZipFile(fmu_dir / f"{u}.fmu") as z:
            z.extractall(work / u)
        unpacked[u] = (work / u, read_model_description(str(work / u / "modelDescription.xml")))
    res: dict[str, dict] = {}
    for u in th.UNITS:
        codes = [th.run_host(host, unpacked, u, 300).returncode for _ in range(n)]
        res[f"C host {u}"] = dict(collections.Counter(codes))
    for u in th.UNITS:
        cmd = [sys.executable, "-c", th.FMPY_SCRIPT, str(fmu_dir / f"{u}.fmu")]
        codes = [subprocess.run(cmd, capture_output=True, cwd=work).returncode
                 for _ in range(n)]
        res[f"FMPy {u}"] = dict(collections.Counter(codes))
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        z.extractall(work / "ssp")
    codes = [subprocess.run([sys.executable, "-c", th.LIBCOSIM_SCRIPT, str(work / "ssp")],
                            capture_output=True, cwd=work).returncode for _ in range(n)]
    res["libcosim ssp"] = dict(collections.Counter(codes))
    shutil.rmtree(work, ignore_errors=True)
    return res


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]), int(sys.argv[2]) if len(sys.argv) > 2 else 20)))
