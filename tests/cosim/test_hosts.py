"""Each FMU in hosts that are not our master: a C host, FMPy and libcosim, in subprocesses.

The C host (``fmi_host.c``, compiled here) loads one FMU's binary with the environment
lines ``pushrec fmu build`` prints, steps it, frees it, unloads it and exits; the process
must exit 0, every time (issue 14: pythonfmu's exit path crashed hosts, docs/fmu.md).
The Planner gets a forward COM velocity, so that it builds and solves its CasADi NLPs (the
objects whose destructor crashed at exit).
"""

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from pushrec_cosim.commands.fmu import host_environment

HERE = Path(__file__).resolve().parent
UNITS = ("Plant", "Controller", "Planner")
REPS = 20


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "a C compiler is needed (pushrec fmu build needs one too)"
    exe = tmp_path_factory.mktemp("host") / "fmi_host"
    subprocess.run([cc, "-O1", "-Wall", "-Werror", "-o", str(exe), str(HERE / "fmi_host.c"),
                    "-ldl"], check=True, capture_output=True)
    return exe


@pytest.fixture(scope="module")
def unpacked(fmu_dir, tmp_path_factory):
    """unit -> (folder of the extracted FMU, modelDescription)."""
    out = {}
    for unit in UNITS:
        folder = tmp_path_factory.mktemp(unit)
        with zipfile.ZipFile(fmu_dir / f"{unit}.fmu") as z:
            z.extractall(folder)
        out[unit] = (folder, read_model_description(str(folder / "modelDescription.xml")))
    return out


def host_env() -> dict[str, str]:
    """This process's environment with the lines of `pushrec fmu build` (no repo path)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_PRELOAD")}
    env.update({k: v for k, v in host_environment().items() if v})
    return env


def inputs_file(unit, md, folder, values):
    """Write ``values`` ({FMI name: value}) as the host's inputs file; None if empty."""
    if not values:
        return None
    by_name = {v.name: v for v in md.modelVariables}
    path = folder / "inputs.txt"
    path.write_text("".join(f"{by_name[n].type[0]} {by_name[n].valueReference} {x!r}\n"
                            for n, x in values.items()))
    return path


def run_host(host, unpacked, unit, steps, values=None, wrapper=()):
    folder, md = unpacked[unit]
    if values is None:
        values = {"com_vel[2]": 0.8} if unit == "Planner" else {}
    args = [*wrapper, str(host), str(folder / "binaries/linux64" / f"{unit}.so"), unit,
            md.guid, (folder / "resources").as_uri(), str(steps), "0.01"]
    path = inputs_file(unit, md, folder, values)
    if path is not None:
        args.append(str(path))
    return subprocess.run(args, capture_output=True, text=True, env=host_env(), timeout=1800)


@pytest.mark.parametrize("unit", UNITS)
def test_c_host_steps_frees_and_exits_0(host, unpacked, unit):
    p = run_host(host, unpacked, unit, 30)
    assert p.returncode == 0, (p.stdout, p.stderr[-2000:])
    assert f"HOST {unit} steps=30 worst_status=0 errors_logged=0" in p.stdout


def test_c_host_sees_a_failed_step_as_an_error_with_its_cause(host, unpacked):
    # a zero quaternion: the Controller refuses the state, the step returns fmi2Error
    values = {f"q[{i}]": 0.0 for i in range(4, 8)}
    p = run_host(host, unpacked, "Controller", 5, values)
    assert p.returncode == 5, (p.stdout, p.stderr[-2000:])
    assert "steps=0 worst_status=3" in p.stdout
    assert "quaternion" in p.stderr


@pytest.mark.slow
@pytest.mark.parametrize("unit", UNITS)
def test_c_host_exits_0_twenty_times_in_twenty(host, unpacked, unit):
    codes = [run_host(host, unpacked, unit, 300).returncode for _ in range(REPS)]
    assert codes == [0] * REPS


#: valgrind frames that are not ours: ld.so's vectorised string reads (a known false
#: positive) and the QP solver DAQP inside CasADi's SQP (a read past a workspace during
#: a solve, upstream; docs/fmu.md)
VALGRIND_KNOWN = ("dl-load.c", "strcmp-sse2", "libdaqp.so")


def invalid_accesses(log: str) -> list[str]:
    """valgrind's Invalid read/write/free records whose stack has no known frame."""
    records = re.split(r"==\d+== \n", log)
    return [r for r in records if re.search(r"Invalid (read|write|free)", r)
            and not any(k in r for k in VALGRIND_KNOWN)]


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize("unit", UNITS)
def test_valgrind_finds_no_invalid_access_in_the_c_host(host, unpacked, unit, tmp_path):
    log = tmp_path / "valgrind.log"
    p = run_host(host, unpacked, unit, 15,
                 wrapper=("valgrind", f"--log-file={log}", "--error-exitcode=0"))
    assert p.returncode == 0, p.stderr[-2000:]
    text = log.read_text()
    assert "ERROR SUMMARY" in text
    assert invalid_accesses(text) == []


FMPY_SCRIPT = """
import sys
from fmpy import simulate_fmu
r = simulate_fmu(sys.argv[1], stop_time=0.1, output_interval=0.01)
print("ROWS", len(r))
"""


@pytest.mark.slow
@pytest.mark.parametrize("unit", UNITS)
def test_fmpy_simulates_each_fmu_alone_and_exits_0_twenty_times(fmu_dir, unit, tmp_path):
    codes = []
    for _ in range(REPS):
        p = subprocess.run([sys.executable, "-c", FMPY_SCRIPT, str(fmu_dir / f"{unit}.fmu")],
                           capture_output=True, text=True, cwd=tmp_path, timeout=600)
        assert "ROWS 11" in p.stdout, p.stderr[-2000:]
        codes.append(p.returncode)
    assert codes == [0] * REPS


LIBCOSIM_SCRIPT = """
import sys
from libcosimpy.CosimExecution import CosimExecution
ex = CosimExecution.from_ssp_file(sys.argv[1], step_size=1_000_000)
assert ex.simulate_until(50_000_000)
print("STEPPED", ex.status().current_time)
del ex
"""


@pytest.mark.slow
def test_libcosim_runs_the_ssp_and_exits_0_twenty_times(fmu_dir, tmp_path):
    import libcosimpy  # noqa: F401  (the dev extra: CI installs it, a missing one fails)
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        z.extractall(tmp_path / "ssp")
    codes = []
    for _ in range(REPS):
        p = subprocess.run([sys.executable, "-c", LIBCOSIM_SCRIPT, str(tmp_path / "ssp")],
                           capture_output=True, text=True, cwd=tmp_path, timeout=600)
        assert "STEPPED 50000000" in p.stdout, p.stderr[-2000:]
        codes.append(p.returncode)
    assert codes == [0] * REPS


@pytest.mark.slow
def test_fmpy_ssp_simulator_runs_the_ssp(fmu_dir):
    from fmpy.ssp.simulation import simulate_ssp

    # FMPy's own SSP master (Jacobi, every connection starting at 0), 1 ms steps, Table III
    r = simulate_ssp(str(fmu_dir / "PushRecovery.ssp"), stop_time=0.3, step_size=0.001)
    assert len(r) == 300
    assert not r["Plant.fallen"].any()
    assert r["Planner.command_id"][-1] == 1  # it planned the step at t_BR = 0.1 s
    assert r["Planner.infeasible_code"][-1] == 0
