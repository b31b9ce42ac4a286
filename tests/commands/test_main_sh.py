"""scripts/main.sh: fails when runs fail or input is bad, not on a MISS against the paper.

The script runs in a copy of scripts/ with a stand-in virtual environment whose
``pushrec`` only plays the exit codes and JSON of ``pushrec check`` (the real studies
take minutes and are run by the main job itself).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

FAKE_PUSHREC = """#!/usr/bin/env bash
case "$1 $2" in
  "model info") echo "model";;
  "check --rerun") mkdir -p reports; echo x > reports/paper.html; echo x > reports/paper.pdf
                   echo "table"; exit "$FAKE_CHECK_RC";;
  "check --json") echo '{"ok": false, "studies": [{"failed_runs": '"$FAKE_FAILED"'}]}'
                  exit "$FAKE_CHECK_RC";;
esac
"""


def _tree(tmp: Path) -> Path:
    root = tmp / "repo"
    shutil.copytree(REPO / "scripts", root / "scripts")
    shutil.copy(REPO / "pyproject.toml", root / "pyproject.toml")
    venv = root / ".venv" / "bin"
    venv.mkdir(parents=True)
    (venv / "python").write_text(f'#!/usr/bin/env bash\nexec {sys.executable} "$@"\n')
    (venv / "pushrec").write_text(FAKE_PUSHREC)
    for f in venv.iterdir():
        f.chmod(0o755)
    stamp = hashlib.sha256((root / "pyproject.toml").read_bytes()).hexdigest()
    (root / ".venv" / ".pushrec-installed").write_text(stamp + "\n")
    return root


@pytest.mark.parametrize("check_rc, failed, expected", [
    (0, 0, 0),  # every value within tolerance
    (1, 0, 0),  # a MISS against the paper: a finding, not a failure of the job
    (1, 2, 1),  # runs failed: the job fails
    (0, 1, 1),
    (2, 0, 2),  # bad input
])
def test_main_sh_exit_code(tmp_path, check_rc, failed, expected):
    pytest.importorskip("weasyprint")  # the script checks it loads (as the main job does)
    root = _tree(tmp_path)
    env = {**os.environ, "FAKE_CHECK_RC": str(check_rc), "FAKE_FAILED": str(failed)}
    env.pop("PUSHREC_VENV", None)
    proc = subprocess.run(["bash", str(root / "scripts" / "main.sh")], capture_output=True,
                          text=True, env=env, timeout=300)
    assert proc.returncode == expected, proc.stderr
    if expected == 1:
        assert "run(s) failed" in proc.stderr
