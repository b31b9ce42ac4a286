"""`pushrec check`: exit 0 within tolerance, 1 on a miss, consistent with its table.

The runs are made by the stand-in ``report.runfns:stand_in``, whose values are a closed
form of the push (not the paper's): the verdicts that must follow are computed here from
those values and the study's ``[reference]`` (:func:`report.util.expected_rows`), or the
reference is written a known offset away from them (:func:`report.util.stand_in_reference`).
"""

from __future__ import annotations

import json
import shutil

import pytest
from report.util import PAPER, expected_rows, stand_in_of, stand_in_reference

from pushrec_cosim.cli import main


@pytest.fixture
def stand_in_fn(monkeypatch):
    monkeypatch.setenv("PUSHREC_RUN_FN", "report.runfns:stand_in")


def _check(capsys, *args):
    rc = main(["check", *map(str, args), "--json"])
    return rc, json.loads(capsys.readouterr().out)


def test_verdicts_follow_from_the_values_and_the_published_reference(tmp_path, capsys,
                                                                    stand_in_fn):
    files = [shutil.copy(PAPER / f"table{n}.toml", tmp_path) for n in (3, 4, 5)]
    rc, out = _check(capsys, *files, "--results", tmp_path / "results")
    assert out["n_checked"] == 39  # 3 studies x (4 quantities x 3 axes + recovered)
    n_miss = 0
    for f, study in zip(files, out["studies"], strict=True):
        want = expected_rows(f)
        got = {(r["quantity"], r["axis"]): r for r in study["rows"]}
        assert set(got) == set(want)
        for k, w in want.items():
            assert got[k]["verdict"] == w["verdict"], k
            assert got[k]["tol"] == w["tol"]
            if not isinstance(w["paper"], bool):
                assert got[k]["paper"] == pytest.approx(w["paper"], abs=1e-12)
                assert got[k]["ours"] == pytest.approx(w["ours"], abs=1e-12)
                assert got[k]["diff"] == pytest.approx(w["ours"] - w["paper"], abs=1e-12)
        n_miss += sum(w["verdict"] == "MISS" for w in want.values())
    # the stand-in misses some published values and meets others: both verdicts are tested
    assert 0 < n_miss < 39
    assert out["n_miss"] == n_miss and not out["ok"] and rc == 1


def test_exit_0_when_every_reference_is_met(tmp_path, capsys, stand_in_fn):
    """References half a tolerance from the stand-in's values on every axis."""
    files = [stand_in_reference(PAPER / f"table{n}.toml", tmp_path / f"table{n}.toml",
                                default_offset_tol=0.5) for n in (3, 4, 5)]
    rc, out = _check(capsys, *files, "--results", tmp_path / "results")
    assert rc == 0 and out["ok"] and out["n_miss"] == 0
    assert out["n_checked"] == 39
    rows = [r for s in out["studies"] for r in s["rows"]]
    assert {r["verdict"] for r in rows} == {"ok"}
    vector_rows = [r for r in rows if r["axis"]]
    assert all(abs(abs(r["diff"]) - 0.5 * r["tol"]) < 1e-9 for r in vector_rows)


def test_exit_1_when_a_reference_moves_outside_the_tolerance(tmp_path, capsys, stand_in_fn):
    src, dst = PAPER / "table4.toml", tmp_path / "table4.toml"
    tol = 0.15  # table4.toml's P tolerance, checked below
    f = stand_in_reference(src, dst, {("P", 1): tol + 0.01})
    rc, out = _check(capsys, f, "--results", tmp_path / "results")
    assert rc == 1 and not out["ok"]
    (miss,) = [r for s in out["studies"] for r in s["rows"] if not r["ok"]]
    assert (miss["quantity"], miss["axis"], miss["tol"]) == ("P", "y", tol)
    assert miss["diff"] == pytest.approx(-(tol + 0.01))
    assert miss["ours"] == pytest.approx(stand_in_of(src)["P"][1])
    # within the tolerance again: the finished run is reused and the check passes
    f = stand_in_reference(src, dst, {("P", 1): tol - 0.01})
    rc, out = _check(capsys, f, "--results", tmp_path / "results")
    assert rc == 0


def test_plain_output_is_a_table_and_a_verdict(tmp_path, capsys, stand_in_fn):
    f = stand_in_reference(PAPER / "table3.toml", tmp_path / "table3.toml",
                           {("com_after_push", 0): -0.2})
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
