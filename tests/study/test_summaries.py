"""Honest summaries and kept results: outcome counts, progress lines, clean numbers, rescue."""

from __future__ import annotations

import json

import pytest

from pushrec_cosim.cli import main
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study import load, load_study, run_study, status
from pushrec_cosim.study.store import Store
from pushrec_cosim.study.summary import clean, count, format_counts, on_clock, outcome_of


def test_outcomes_are_counted_in_run_status_and_load(small_study, tmp_path, run_fn):
    run_fn("infeasible")  # step time 0.25 raises PlannerInfeasible: a failed record
    out = tmp_path / "r"
    result = run_study(load_study(small_study), out, progress=False)
    df = load(out)
    expected = count(df["outcome"])
    assert result["outcomes"] == status(out)["outcomes"] == expected
    assert expected["failed"] == 2 and expected["recovered"] + expected["fell"] \
        + expected["not_stopped"] == 4
    assert set(df.loc[df["status"] == "failed", "outcome"]) == {"failed"}
    assert sum(expected.values()) == 6


def test_study_run_and_status_print_the_counts(small_study, tmp_path, run_fn, capsys):
    run_fn("pointmass")
    out = tmp_path / "r"
    assert main(["study", "run", str(small_study), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    counts = status(out)["outcomes"]
    assert format_counts(counts) in text and "0 failed" in text
    assert main(["study", "status", str(out)]) == 0
    assert format_counts(counts) in capsys.readouterr().out


def test_progress_lines_when_stderr_is_not_a_terminal(small_study, tmp_path, run_fn, capsys,
                                                      monkeypatch):
    from pushrec_cosim.study import progress

    run_fn("pointmass")
    monkeypatch.setattr(progress, "LINE_EVERY", 2)
    run_study(load_study(small_study), tmp_path / "r")
    lines = [x for x in capsys.readouterr().err.splitlines() if x.startswith("small: ")]
    assert [x.split(" runs")[0] for x in lines] == ["small: 2/6", "small: 4/6", "small: 6/6"]
    assert all("failed" in x and "elapsed" in x for x in lines)


def test_times_on_the_controller_clock_and_numbers_without_noise():
    s = on_clock({"t_BR": 0.1, "t_E": 0.1 + 0.2, "other": 0.1 + 0.2}, 0.01)
    assert s["t_E"] == 0.3 and repr(s["t_E"]) == "0.3" and s["other"] != 0.3
    assert on_clock({"t_E": 0.3051}, 0.01)["t_E"] == 0.3051  # not on the clock: left
    assert clean({"a": [0.1 + 0.2, 1e-20 + 0.0], "b": True, "c": 3}) == \
        {"a": [0.3, 1e-20], "b": True, "c": 3}
    assert outcome_of("failed", {"outcome": "recovered"}) == "failed"
    assert outcome_of("done", {"outcome": "diverged"}) == "diverged"


def test_stored_summaries_have_clean_times(small_study, tmp_path, run_fn):
    run_fn("pointmass")
    out = tmp_path / "r"
    run_study(load_study(small_study), out, progress=False)
    for key in Store(out).finished():
        t_e = Store(out).meta(key)["summary"]["t_E"]
        assert t_e is None or len(repr(t_e)) <= 6, t_e


def test_force_takes_over_another_studys_folder(small_study, tmp_path, run_fn):
    run_fn("pointmass")
    out = tmp_path / "r"
    run_study(load_study(small_study), out, progress=False)
    other = small_study.with_name("other.toml")
    other.write_text(small_study.read_text().replace('name = "small"', 'name = "other"'))
    with pytest.raises(StudySpecError, match="holds the results of study 'small'"):
        run_study(load_study(other), out, progress=False)
    result = run_study(load_study(other), out, progress=False, force=True)
    assert result["study"] == "other" and result["ran"] == 0  # same runs, reused
    assert json.loads((out / "study.json").read_text())["name"] == "other"


def test_a_result_the_folder_cannot_take_is_rescued(small_study, tmp_path, run_fn,
                                                    monkeypatch):
    from pushrec_cosim.study import outdir

    run_fn("pointmass")
    monkeypatch.setattr(outdir, "rescue_dir",
                        lambda study: (tmp_path / "rescued" / study / "runs").resolve())
    (tmp_path / "rescued" / "small" / "runs").mkdir(parents=True)
    real_write = Store.write

    def write(self, record):
        if self.root.name == "r":
            raise OSError(28, "No space left on device")
        real_write(self, record)

    monkeypatch.setattr(Store, "write", write)
    monkeypatch.setattr("pushrec_cosim.study.runner.rescue_dir", outdir.rescue_dir)
    with pytest.raises(StudySpecError, match="No space left on device.*kept in"):
        run_study(load_study(small_study), tmp_path / "r", progress=False)
    assert len(list((tmp_path / "rescued" / "small" / "runs").glob("*.parquet"))) == 1


def test_pushrec_run_refuses_a_design_without_simulating(small_study, capsys):
    assert main(["run", str(small_study)]) == 2
    err = capsys.readouterr().err
    assert f"pushrec study run {small_study}" in err and "6 runs" in err


def test_libcosim_arguments(tmp_path):
    from pushrec_cosim.cosim.libcosim import parse_args

    (tmp_path / "PushRecovery.ssp").write_text("zip")
    for argv, text in [([], "got 0 arguments"), ([str(tmp_path)], "unpack"),
                       ([str(tmp_path / "PushRecovery.ssp")], "is the archive")]:
        with pytest.raises(StudySpecError, match=text):
            parse_args(argv)
    (tmp_path / "SystemStructure.ssd").write_text("<x/>")
    with pytest.raises(StudySpecError, match="RUN_JSON_FILE"):
        parse_args([str(tmp_path), str(tmp_path / "nope.json")])
    with pytest.raises(StudySpecError, match="STEP_S"):
        parse_args([str(tmp_path), "", "fast"])
    assert parse_args([str(tmp_path), "", "0.001"])[2] == 0.001


def test_pushrec_run_prints_and_rescues_a_result_its_folder_cannot_take(
        tmp_path, monkeypatch, capsys):
    import pushrec_cosim.run
    from pushrec_cosim.study import outdir, standin

    monkeypatch.setattr(pushrec_cosim.run, "run", lambda r, **options: standin.run(r))
    rescued = tmp_path / "rescued" / "base" / "runs"
    monkeypatch.setattr(outdir, "rescue_dir", lambda study: rescued)
    rescued.mkdir(parents=True)
    real_write = Store.write

    def write(self, record):
        if self.root.name == "out":
            raise OSError(28, "No space left on device")
        real_write(self, record)

    monkeypatch.setattr(Store, "write", write)
    study = tmp_path / "base.toml"
    study.write_text('[study]\nname = "base"\n[scenario]\nduration = 2.0\n'
                     '[scenario.push]\nmagnitude = 300.0\ndirection_deg = 0.0\n')
    code = main(["run", str(study), "--backend", "inprocess", "--json", "--out",
                 str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert code == 2 and json.loads(captured.out)["outcome"] == "recovered"
    assert "No space left on device" in captured.err and str(rescued) in captured.err
    assert len(list(rescued.glob("*.parquet"))) == 1
