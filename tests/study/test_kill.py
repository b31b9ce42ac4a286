"""SIGKILL in the middle of a study, then run it again: nothing lost, nothing redone."""

from __future__ import annotations

import collections
import os
import signal
import subprocess
import time

import psutil
import pyarrow.parquet as pq
import pytest
from study.util import cli_env, pushrec

from pushrec_cosim.study import load, load_study

STUDY = """
[study]
name = "killme"

[scenario.push]
magnitude = 400.0
direction_deg = 0.0

[design]
type = "full_factorial"
factors = { "method.step_time" = [0.15, 0.2, 0.25, 0.3], "method.w_omega" = [1.0, 2.0, 3.0, 4.0] }
"""


def _finished(runs_dir):
    return sorted(p for p in runs_dir.glob("*.parquet")) if runs_dir.is_dir() else []


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_sigkill_then_resume(tmp_path):
    study_file = tmp_path / "kill.toml"
    study_file.write_text(STUDY)
    keys = [r.key for r in load_study(study_file).runs()]
    out, log = tmp_path / "r", tmp_path / "log"
    env = cli_env("study.runfns:sleepy", PUSHREC_TEST_LOG=str(log), PUSHREC_TEST_SLEEP="0.3")
    cmd = pushrec("study", "run", str(study_file), "--out", str(out), "--workers", "2")
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    children: list[psutil.Process] = []
    try:
        deadline = time.monotonic() + 60
        while len(_finished(out / "runs")) < 4:
            assert proc.poll() is None, "the study ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.02)
        children = psutil.Process(proc.pid).children(recursive=True)
        os.kill(proc.pid, signal.SIGKILL)  # the study process alone, as a user or OOM would
        proc.wait()
        # its workers notice and exit (forkserver children are not reaped by the kernel)
        _, alive = psutil.wait_procs(children, timeout=10)
        assert not alive, f"workers left running: {alive}"
    finally:
        for child in children:  # only if the assertion above failed
            if child.is_running():
                child.kill()
    done_before = {p.stem: (p.stat().st_ino, p.stat().st_mtime_ns) for p in
                   _finished(out / "runs")}
    assert 4 <= len(done_before) < len(keys)

    rerun = subprocess.run(cmd + ["--json"], env=env, capture_output=True, text=True,
                           timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    files = _finished(out / "runs")
    assert sorted(p.stem for p in files) == sorted(keys)  # every run exactly once
    assert not [p for p in (out / "runs").iterdir() if p.name.endswith(".tmp")]
    for p in files:  # no corrupt or partial file
        pq.read_table(p)
    for key, stamp in done_before.items():  # finished runs untouched...
        p = out / "runs" / f"{key}.parquet"
        assert (p.stat().st_ino, p.stat().st_mtime_ns) == stamp
    counts = collections.Counter(log.read_text().split())
    assert all(counts[k] == 1 for k in done_before)  # ...and not recomputed
    df = load(out)
    assert len(df) == len(keys) and (df["status"] == "done").all()
