"""`pushrec report`: every section and figure (parsed HTML), the PDF's text, failures."""

from __future__ import annotations

import sys

import pypdf
import pytest
from report.util import PAPER, expected_rows, make_results, parse_report

from pushrec_cosim.cli import main

RUN_FIGURES = {"top-view", "com-motion", "energies", "momentum", "contact-forces", "cop",
               "joints", "keyframes"}
SECTIONS = {"summary", "comparison", "runs", "sweeps", "environment"}


@pytest.fixture(scope="module")
def full_report(paper_like, impulse_standin, tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    html, pdf = out / "paper.html", out / "paper.pdf"
    rc = main(["report", *map(str, paper_like), str(impulse_standin), "--html", str(html),
               "--pdf", str(pdf)])
    assert rc == 0
    return html, pdf


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_html_has_every_section_and_figure(full_report, paper_like):
    rep = parse_report(full_report[0])
    assert SECTIONS <= set(rep.sections)
    assert len(rep.runs) == len(paper_like)  # one detailed section per paper run
    for run in rep.runs:
        figs = {f["data-figure"]: f for f in rep.figures if f.get("data-run") == run["data-key"]}
        assert set(figs) == RUN_FIGURES
        for name, f in figs.items():
            assert f["imgs"], f"{name} of run {run['data-key']} has no image: {f['text']}"
            kind = "png" if name == "keyframes" else "svg+xml"  # figures are vector
            assert all(i["src"].startswith(f"data:image/{kind};base64,") for i in f["imgs"])
        labels = [i["data-label"] for i in figs["keyframes"]["imgs"]]
        assert labels == ["t_BR", "mid-swing", "touch-down", "stop"]
        assert "feasible landing region" in figs["top-view"]["text"]
    sweep = {f["data-figure"] for f in rep.figures if f.get("data-study") == "sweep-impulse"}
    assert {"impulse-polar", "success-map", "response-curve"} <= sweep
    tables = {t.get("class") for t in rep.tables}
    assert {"summary", "comparison", "paper-table", "impulse", "software", "parameters",
            "timings"} <= tables
    paper = [t["data-study"] for t in rep.tables if t.get("class") == "paper-table"]
    assert paper == ["paper-table-3", "paper-table-4"]  # one per paper case, not the sweep
    text = "".join(rep.text)
    assert text.count("The published P") == 2  # its reachability, said per paper case


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_comparison_table_rows(full_report):
    """Each row shows the published value, the stand-in's and the verdict that follows
    (computed by the test from the stand-in's values and the study's [reference])."""
    rep = parse_report(full_report[0])
    comp = [t for t in rep.tables if t.get("class") == "comparison"]
    assert [t["data-study"] for t in comp] == ["paper-table-3", "paper-table-4"]
    verdicts = set()
    for table, n in zip(comp, (3, 4), strict=True):
        header, *rows = table["rows"]
        assert header[:8] == ["run", "quantity", "axis", "paper", "ours", "difference",
                              "tolerance", "verdict"]
        assert len(rows) == 13  # 4 vectors x 3 axes + recovered
        want = expected_rows(PAPER / f"table{n}.toml")
        got = {(r[1], "" if r[2] == "-" else r[2]): r for r in rows}
        assert set(got) == set(want)
        for k, w in want.items():
            assert got[k][7] == w["verdict"], k
            if isinstance(w["paper"], bool):
                assert got[k][3:5] == ["true" if w["paper"] else "false",
                                       "true" if w["ours"] else "false"]
            else:
                paper, ours, diff, tol = map(float, got[k][3:7])
                assert paper == pytest.approx(w["paper"], abs=6e-4)
                assert ours == pytest.approx(w["ours"], abs=6e-4)
                assert diff == pytest.approx(w["ours"] - w["paper"], abs=6e-4)
                assert tol == pytest.approx(w["tol"])
        verdicts |= {w["verdict"] for w in want.values()}
    assert verdicts == {"ok", "MISS"}  # the stand-in meets some values and misses others
    summary = [t for t in rep.tables if t.get("class") == "summary"
               and t.get("data-study") == "sweep-impulse"][0]
    assert len(summary["rows"]) == 1 + 120
    robust = [t for t in rep.tables if t.get("class") == "robustness"
              and t.get("data-study") == "sweep-impulse"][0]
    assert len(robust["rows"]) == 1 + 8  # one row per push link (thorax) and direction


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_pdf_opens_and_has_the_comparison_table(full_report):
    reader = pypdf.PdfReader(str(full_report[1]))
    assert len(reader.pages) >= 3
    text = "\n".join(p.extract_text() for p in reader.pages)
    assert "Comparison with the paper" in text
    for word in ("com_vel_after_push", "touchdown_position", "tolerance", "verdict",
                 "paper-table-3", "paper-table-4", "perturbation force"):
        assert word in text
    # the figures are vectors: the only pictures are the keyframes (4 per paper run);
    # a success map drawn with imshow, or a 256-colour colorbar, would add rasters
    names = {im.name for p in reader.pages for im in p.images}  # resources are shared
    assert len(names) == 2 * 4


def test_without_weasyprint_the_html_is_written_and_the_pdf_refused(paper_like, tmp_path,
                                                                   monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "weasyprint", None)  # as if the pdf extra were missing
    html, pdf = tmp_path / "r.html", tmp_path / "r.pdf"
    rc = main(["report", *map(str, paper_like), "--html", str(html), "--pdf", str(pdf),
               "--no-keyframes", "--no-landing-region"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == "pushrec: PDF reports need WeasyPrint: pip install 'pushrec-cosim[pdf]'\n"
    assert "comparison" in parse_report(html).sections and not pdf.exists()


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_failed_runs_appear_with_their_reasons(tmp_path, monkeypatch, capsys):
    d = make_results(PAPER / "table4.toml", tmp_path / "failed", "report.runfns:always_infeasible",
                     monkeypatch)
    html = tmp_path / "r.html"
    assert main(["report", str(d), "--html", str(html), "--pdf", str(tmp_path / "r.pdf")]) == 0
    rep = parse_report(html)
    assert SECTIONS <= set(rep.sections)
    (run,) = rep.runs
    assert run["data-status"] == "failed"
    text = "".join(rep.text)
    assert "no stabilising foot position on the reachable patches (test)" in text
    summary = [t for t in rep.tables if t.get("class") == "summary"][0]
    assert summary["rows"][1][1] == "failed"
    comp = [t for t in rep.tables if t.get("class") == "comparison"][0]
    assert {r[7] for r in comp["rows"][1:]} == {"MISS"}


@pytest.mark.parametrize("kind", ["missing", "empty", "no_runs"])
def test_missing_or_empty_folder_exits_2_with_one_line(tmp_path, capsys, kind, monkeypatch):
    d = tmp_path / "results"
    if kind == "empty":
        d.mkdir()
    if kind == "no_runs":  # an index but no finished run
        from pushrec_cosim.study import load_study
        from pushrec_cosim.study.runner import study_index
        from pushrec_cosim.study.store import Store

        s = load_study(PAPER / "table4.toml")
        Store(d).runs_dir.mkdir(parents=True)
        Store(d).write_index(study_index(s, "x:y"), s.to_toml())
    rc = main(["report", str(d), "--html", str(tmp_path / "r.html")])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and str(d) in err
    assert not (tmp_path / "r.html").exists()
