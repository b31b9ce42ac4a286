"""`pushrec check`: exit 0 within tolerance, 1 on a miss, consistent with its table."""

from __future__ import annotations

import json
import shutil

import pytest
from report.util import PAPER, shift_reference

from pushrec_cosim.cli import main


@pytest.fixture
def paper_fn(monkeypatch):
    monkeypatch.setenv("PUSHREC_RUN_FN", "report.runfns:paper_values")


def _check(capsys, *args):
    rc = main(["check", *map(str, args), "--json"])
    return rc, json.loads(capsys.readouterr().out)


def test_exit_0_when_every_reference_is_met(tmp_path, capsys, paper_fn):
    files = [shutil.copy(PAPER / f"table{n}.toml", tmp_path) for n in (3, 4, 5)]
    rc, out = _check(capsys, *files, "--results", tmp_path / "results")
    assert rc == 0 and out["ok"] and out["n_miss"] == 0
    assert out["n_checked"] == 39  # 3 studies x (4 quantities x 3 axes + recovered)
    assert {r["verdict"] for s in out["studies"] for r in s["rows"]} == {"ok"}


def test_exit_1_when_a_reference_moves_outside_the_tolerance(tmp_path, capsys, paper_fn):
    f = shift_reference(PAPER / "table4.toml", tmp_path / "table4.toml", "P", 1, 0.16)
    rc, out = _check(capsys, f, "--results", tmp_path / "results")
    assert rc == 1 and not out["ok"]
    (miss,) = [r for s in out["studies"] for r in s["rows"] if not r["ok"]]
    assert (miss["quantity"], miss["axis"]) == ("P", "y")
    assert miss["diff"] == pytest.approx(-0.16)
    # within the tolerance again: the finished run is reused and the check passes
    f = shift_reference(PAPER / "table4.toml", tmp_path / "table4.toml", "P", 1, 0.14)
    rc, out = _check(capsys, f, "--results", tmp_path / "results")
    assert rc == 0


def test_plain_output_is_a_table_and_a_verdict(tmp_path, capsys, paper_fn):
    f = shift_reference(PAPER / "table3.toml", tmp_path / "table3.toml", "com_after_push", 0,
                        -0.2)
    rc = main(["check", str(f), "--results", str(tmp_path / "results")])
    out = capsys.readouterr().out
    assert rc == 1
    assert "quantity" in out.splitlines()[0] and "MISS" in out
    assert out.strip().endswith("1 MISS")


def test_a_study_without_reference_is_bad_input(tmp_path, capsys):
    rc = main(["check", str(PAPER.parent / "sweeps" / "impulse.toml"), "--results",
               str(tmp_path)])
    assert rc == 2 and "[reference]" in capsys.readouterr().err


@pytest.mark.slow
def test_paper_studies_exit_code_matches_the_table(tmp_path, capsys, monkeypatch):
    """The real closed loop: exit 1 exactly when some value is outside its tolerance."""
    monkeypatch.delenv("PUSHREC_RUN_FN", raising=False)
    html = tmp_path / "paper.html"
    rc = main(["check", "--results", str(tmp_path / "results"), "--json", "--html", str(html),
               "--no-keyframes"])
    out = json.loads(capsys.readouterr().out)
    rows = [r for s in out["studies"] for r in s["rows"]]
    assert [s["study"] for s in out["studies"]] == ["paper-table-3", "paper-table-4",
                                                     "paper-table-5"]
    assert len(rows) == 39                 # 4 vectors x 3 axes + recovered, x 3
    for r in rows:
        within = r["diff"] is not None and abs(r["diff"]) <= r["tol"] + 1e-9
        assert r["ok"] == within
    assert rc == (0 if all(r["ok"] for r in rows) else 1)
    assert out["ok"] == (rc == 0)
    assert html.is_file()
