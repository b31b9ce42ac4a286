"""Reading results.parquet with pandas in fresh processes: every process exits 0.

``pd.read_parquet(path)`` opens a local path as a Python file object; pyarrow reads it in
its IO threads and, on a loaded machine, aborts at interpreter exit in a few percent of
processes (rc 134, "terminate called without an active exception"; apache/arrow#34314,
also with pyarrow 26). Measured: 3 of 40 with pandas 2.3.3 / pyarrow 22 under load, 0 of
40 reading from the path (``pq.read_table``) or with ``filesystem=LocalFileSystem()``.
These are the ways ``docs/results.md`` gives, and the package's own readers use.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from pushrec_cosim.study import load_study, run_study

READERS = {
    "pandas_local_filesystem": "import pandas as pd, pyarrow.fs as fs; "
                               "df = pd.read_parquet(P, filesystem=fs.LocalFileSystem())",
    "package_reader": "from pushrec_cosim.study.results import read_parquet; "
                      "df = read_parquet(P)",
}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    import os

    from study.util import SMALL

    tmp = tmp_path_factory.mktemp("read")
    (tmp / "small.toml").write_text(SMALL)
    old = os.environ.get("PUSHREC_RUN_FN")
    os.environ["PUSHREC_RUN_FN"] = "pushrec_cosim.study.standin:run"
    try:
        run_study(load_study(tmp / "small.toml"), tmp / "out", progress=False)
    finally:
        if old is None:
            os.environ.pop("PUSHREC_RUN_FN")
        else:
            os.environ["PUSHREC_RUN_FN"] = old
    return tmp / "out" / "results.parquet"


def _exits(code: str, path, n: int) -> list[int]:
    script = f"P = {str(path)!r}\n{code}\nassert len(df) == 6\n"
    return [subprocess.run([sys.executable, "-c", script], capture_output=True).returncode
            for _ in range(n)]


@pytest.mark.parametrize("reader", list(READERS))
def test_a_few_reads_exit_0(results, reader):
    assert _exits(READERS[reader], results, 2) == [0, 0]


@pytest.mark.slow
def test_twenty_pandas_reads_exit_0(results):
    assert _exits(READERS["pandas_local_filesystem"], results, 20) == [0] * 20
