"""Bad command-line flags, environment variables and output paths: refused before any work.

Each case exits 2 with one line on stderr (``pushrec: ...``), no traceback, nothing on
stdout, and leaves the files under the test's folder as they were (nothing written). The
malformed study and environment files are in ``test_malformed.py``.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from study.util import SMALL, cli_env, pushrec

from pushrec_cosim.cli import main

BASE = """
[study]
name = "base"

[scenario]
environment = "env1"
duration = 2.0

[scenario.push]
magnitude = 300.0
direction_deg = 0.0
"""
STANDIN = "pushrec_cosim.study.standin:run"


def _setup(tmp: Path) -> dict[str, str]:
    """The files the cases refer to (``{name}`` in a case's argv)."""
    (tmp / "small.toml").write_text(SMALL)
    (tmp / "base.toml").write_text(BASE)
    (tmp / "afile").write_text("not a folder\n")
    (tmp / "emptydir").mkdir()
    other = tmp / "other_study"
    (other / "runs").mkdir(parents=True)
    (other / "study.json").write_text(json.dumps({"name": "other", "run_fn": STANDIN,
                                                  "factors": [], "runs": []}))
    studyrun = tmp / "studyrun"
    (studyrun / "runs").mkdir(parents=True)
    (studyrun / "study.json").write_text(json.dumps({"name": "base", "run_fn": STANDIN,
                                                     "made_by": "pushrec study run",
                                                     "factors": [], "runs": []}))
    (tmp / "garbage").mkdir()
    (tmp / "garbage" / "study.json").write_text("{not json")
    (tmp / "notes").mkdir()
    (tmp / "notes" / "thesis.txt").write_text("mine\n")
    return {k: str(tmp / k) for k in ("afile", "emptydir", "other_study", "studyrun",
                                      "garbage", "notes")} | {
        "small": str(tmp / "small.toml"), "base": str(tmp / "base.toml"),
        "out": str(tmp / "out"), "missing": str(tmp / "missing")}


#: name -> (argv, environment variables, text the message must hold)
CASES: dict[str, tuple[list[str], dict[str, str], str]] = {
    # flags of `pushrec study run`
    "workers_zero": (["study", "run", "{small}", "--out", "{out}", "--workers", "0"], {},
                     "--workers"),
    "workers_negative": (["study", "run", "{small}", "--out", "{out}", "--workers", "-3"],
                         {}, "--workers"),
    "workers_not_a_number": (["study", "run", "{small}", "--workers", "two"], {},
                             "--workers"),
    "max_runs_zero": (["study", "run", "{small}", "--out", "{out}", "--max-runs", "0"],
                      {}, "--max-runs"),
    "max_runs_below_the_design": (["study", "run", "{small}", "--out", "{out}",
                                   "--max-runs", "5"], {}, "--max-runs 6"),
    "max_runs_per_worker_zero": (["study", "run", "{small}", "--out", "{out}",
                                  "--max-runs-per-worker", "0"], {}, "--max-runs-per-worker"),
    "executor_unknown": (["study", "run", "{small}", "--executor", "slurm"], {},
                         "--executor"),
    "scheduler_without_dask": (["study", "run", "{small}", "--out", "{out}",
                                "--scheduler", "tcp://127.0.0.1:1"], {}, "--scheduler"),
    "unknown_flag": (["study", "run", "{small}", "--colour", "red"], {}, "--colour"),
    "study_file_missing": (["study", "run", "{missing}", "--out", "{out}"], {}, "not found"),
    "study_file_is_a_folder": (["study", "run", "{emptydir}", "--out", "{out}"], {},
                               "is a folder"),
    "study_file_is_not_toml": (["study", "run", "{afile}", "--out", "{out}"], {},
                               "not valid TOML"),
    # environment variables, resolved by the parent before any run
    "backend_env_unknown": (["study", "run", "{base}", "--out", "{out}"],
                            {"PUSHREC_BACKEND": "bogus", "PUSHREC_RUN_FN": ""},
                            "PUSHREC_BACKEND"),
    "fmu_dir_env_missing": (["study", "run", "{base}", "--out", "{out}"],
                            {"PUSHREC_FMU_DIR": "{missing}", "PUSHREC_RUN_FN": ""},
                            "PUSHREC_FMU_DIR"),
    "fmu_dir_env_without_fmus": (["study", "run", "{base}", "--out", "{out}"],
                                 {"PUSHREC_FMU_DIR": "{emptydir}", "PUSHREC_RUN_FN": ""},
                                 "Plant.fmu"),
    "run_fn_env_not_a_path": (["study", "run", "{small}", "--out", "{out}"],
                              {"PUSHREC_RUN_FN": "no colon"}, "PUSHREC_RUN_FN"),
    "run_fn_env_no_such_function": (["study", "run", "{small}", "--out", "{out}"],
                                    {"PUSHREC_RUN_FN": "pushrec_cosim.study.standin:nope"},
                                    "PUSHREC_RUN_FN"),
    # output folders of `pushrec study run`
    "out_is_a_file": (["study", "run", "{small}", "--out", "{afile}"], {}, "is a file"),
    "out_under_a_file": (["study", "run", "{small}", "--out", "{afile}/sub"], {},
                         "is a file"),
    "out_cannot_be_created": (["study", "run", "{small}", "--out",
                               "/proc/pushrec-test-out"], {}, "/proc/pushrec-test-out"),
    "out_holds_another_study": (["study", "run", "{small}", "--out", "{other_study}"],
                                {}, "--force"),
    "out_is_not_a_results_folder": (["study", "run", "{small}", "--out", "{notes}"], {},
                                    "thesis.txt"),
    "out_name_too_long": (["study", "run", "{small}", "--out", "{out}/" + "a" * 300], {},
                          "cannot create"),
    "out_index_unreadable": (["study", "run", "{small}", "--out", "{garbage}"], {},
                             "study.json"),
    # `pushrec run`
    "run_a_sweep_file": (["run", "{small}"], {}, "pushrec study run"),
    "run_backend_unknown": (["run", "{base}", "--backend", "bogus"], {}, "--backend"),
    "run_backend_env_unknown": (["run", "{base}"], {"PUSHREC_BACKEND": "bogus"},
                                "PUSHREC_BACKEND"),
    "run_fmu_dir_missing": (["run", "{base}", "--fmu-dir", "{missing}"], {},
                            "--fmu-dir"),
    "run_out_is_a_file": (["run", "{base}", "--backend", "inprocess", "--out",
                           "{afile}"], {}, "is a file"),
    "run_out_into_a_study_folder": (["run", "{base}", "--backend", "inprocess", "--out",
                                     "{studyrun}"], {}, "--force"),
    "run_out_of_another_study": (["run", "{base}", "--backend", "inprocess", "--out",
                                  "{other_study}"], {}, "'other'"),
    "run_study_missing": (["run", "{missing}"], {}, "not found"),
    # reading commands
    "status_missing_folder": (["study", "status", "{missing}"], {}, "study.json"),
    "status_of_a_file": (["study", "status", "{afile}"], {}, "study.json"),
    "status_index_unreadable": (["study", "status", "{garbage}"], {}, "study.json"),
    "report_missing_folder": (["report", "{missing}", "--html", "{out}/r.html"], {},
                              "not found"),
    "check_study_without_reference": (["check", "{small}", "--results", "{out}"], {},
                                      "[reference]"),
    "unknown_command": (["simulate"], {}, "simulate"),
    # output files of the other commands
    "report_html_is_a_folder": (["report", "{other_study}", "--html", "{emptydir}"], {},
                                "is a folder"),
    "report_pdf_under_a_file": (["report", "{other_study}", "--pdf", "{afile}/r.pdf"], {},
                                "is a file"),
    "check_html_under_a_file": (["check", "--results", "{out}", "--html", "{afile}/r.html"],
                                {}, "--html"),
    "check_results_under_a_file": (["check", "--results", "{afile}"], {}, "--results"),
    "fmu_build_out_is_a_file": (["fmu", "build", "--out", "{afile}"], {}, "is a file"),
}


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*"))}


def _fill(x: str, files: dict[str, str]) -> str:
    return x.format(**files)


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_exits_2_with_one_line(name, tmp_path, monkeypatch, capsys):
    argv, env, text = CASES[name]
    files = _setup(tmp_path)
    monkeypatch.setenv("PUSHREC_RUN_FN", STANDIN)
    for k, v in env.items():
        if v:
            monkeypatch.setenv(k, _fill(v, files))
        else:
            monkeypatch.delenv(k, raising=False)
    before = _snapshot(tmp_path)
    try:
        code = main([_fill(a, files) for a in argv])
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    captured = capsys.readouterr()
    assert code == 2, captured
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pushrec"), captured.err
    assert _fill(text, files) in lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert _snapshot(tmp_path) == before
    assert not Path("/proc/pushrec-test-out").exists()


def test_the_corpus_is_large_enough():
    corpus = sorted((Path(__file__).parent / "malformed").glob("*.toml"))
    assert len(corpus) + len(CASES) >= 60 and len(CASES) >= 40


@pytest.mark.parametrize("name", ["out_is_a_file", "backend_env_unknown", "run_a_sweep_file"])
def test_bad_input_in_a_real_process(name, tmp_path):
    argv, env, text = CASES[name]
    files = _setup(tmp_path)
    extra = {k: _fill(v, files) for k, v in env.items()}
    before = _snapshot(tmp_path)
    proc = subprocess.run(pushrec(*[_fill(a, files) for a in argv]), capture_output=True,
                          text=True, env=cli_env(extra.pop("PUSHREC_RUN_FN", STANDIN), **extra))
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert _fill(text, files) in proc.stderr
    assert _snapshot(tmp_path) == before


def test_a_bom_is_skipped(tmp_path):
    from pushrec_cosim.study import load_study

    (tmp_path / "plain.toml").write_text(BASE)
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    keys = [load_study(tmp_path / f).base_run().key for f in ("plain.toml", "bom.toml")]
    assert keys[0] == keys[1]
