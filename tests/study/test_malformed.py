"""The malformed study corpus (tests/study/malformed/*.toml).

Each file's first line is ``# expect: TEXT``: the dotted key the error must name (or, for
TOML syntax errors, "not valid TOML"); an optional second line ``# also: TEXT`` is more text
the message must hold (for a bad environment file: its path and key). Every file must exit
2 with one line on stderr that names the file and that text, no traceback, nothing on
stdout, and no results folder. The environments the ``env_*`` studies use are in
``malformed/environments/``.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from study.util import cli_env, pushrec

from pushrec_cosim.cli import main
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study import load_study

CORPUS = sorted((Path(__file__).parent / "malformed").glob("*.toml"))


def _expect(path: Path) -> str:
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: "), path
    return first.removeprefix("# expect: ")


def _also(path: Path) -> str:
    lines = path.read_text().splitlines()
    return lines[1].removeprefix("# also: ") if lines[1].startswith("# also: ") else ""


def test_corpus_is_large_enough():
    assert len(CORPUS) >= 30
    kinds = {p.stem.split("_")[0] for p in CORPUS}
    assert {"type", "missing", "nan", "negative", "zero", "unknown", "factor", "empty",
            "toml", "env"} <= kinds


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_malformed_exits_2_with_one_line(path, tmp_path, capsys):
    out = tmp_path / "results"
    code = main(["study", "run", str(path), "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert _expect(path) in lines[0] and str(path) in lines[0]
    assert _also(path) in lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert not out.exists()


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_malformed_error_carries_file_and_key(path):
    with pytest.raises(StudySpecError) as err:
        load_study(path)
    expect = _expect(path)
    assert err.value.file == str(path)
    if expect != "not valid TOML":
        assert err.value.key is not None and err.value.key.startswith(expect)


@pytest.mark.parametrize("name", ["unknown_factor_key", "toml_syntax_error", "nan_step_time"])
def test_malformed_in_a_real_process(name, tmp_path):
    path = Path(__file__).parent / "malformed" / f"{name}.toml"
    out = tmp_path / "results"
    proc = subprocess.run(pushrec("study", "run", str(path), "--out", str(out)),
                          capture_output=True, text=True,
                          env=cli_env("study.runfns:pointmass"))
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert _expect(path) in proc.stderr and not out.exists()


def test_unimportable_run_function_is_bad_input(small_study, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PUSHREC_RUN_FN", "no_such_module_xyz:run")
    out = tmp_path / "results"
    assert main(["study", "run", str(small_study), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "PUSHREC_RUN_FN" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_status_of_a_non_results_folder(tmp_path, capsys):
    assert main(["study", "status", str(tmp_path)]) == 2
    assert "study.json" in capsys.readouterr().err
