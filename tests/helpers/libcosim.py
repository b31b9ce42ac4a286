"""Run a resolved run on the SSP in OSP libcosim, in a subprocess (libcosim's own process)."""

import json
import subprocess
import sys
import zipfile


def run_libcosim(fmu_dir, run, folder):
    """The libcosim summary of ``run`` on the SSP of ``fmu_dir`` (a subprocess, in ``folder``).

    ``stderr_tail``: the units' logged reasons, if any.
    """
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        z.extractall(folder)
    (folder / "run.json").write_text(run.to_json())
    p = subprocess.run([sys.executable, "-m", "pushrec_cosim.cosim.libcosim", str(folder),
                        str(folder / "run.json")], capture_output=True, text=True, timeout=900)
    lines = [x for x in p.stdout.splitlines() if x.startswith("LIBCOSIM ")]
    assert lines, f"libcosim run gave no summary (exit {p.returncode}): {p.stderr[-1500:]}"
    summary = json.loads(lines[-1].removeprefix("LIBCOSIM "))
    summary["stderr_tail"] = p.stderr[-1500:]
    return summary
