"""Helpers of the report tests: results folders made with controlled run functions."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "studies" / "paper"


def make_results(study_file: Path, out: Path, run_fn: str, monkeypatch) -> Path:
    from pushrec_cosim.study import load_study, run_study

    monkeypatch.setenv("PUSHREC_RUN_FN", run_fn)
    run_study(load_study(study_file), out, progress=False)
    return out


AXES = ("x", "y", "z")


def stand_in_of(study_file: Path) -> dict:
    """The values the stand-in run function ``report.runfns:stand_in`` reports for the
    study's (first) run."""
    from report.runfns import stand_in_values

    from pushrec_cosim.study import load_study

    return stand_in_values(load_study(study_file).base_run())


def expected_rows(study_file: Path) -> dict[tuple[str, str], dict]:
    """``(quantity, axis) -> {paper, ours, tol, verdict}`` that the stand-in's values and
    the study's ``[reference]`` give, computed here (not by pushrec_cosim.report)."""
    from pushrec_cosim.study import load_study

    ours_all = stand_in_of(study_file)
    out = {}
    for q, spec in load_study(study_file).reference.items():
        paper, tol, ours = spec["value"], float(spec["tol"]), ours_all[q]
        if isinstance(paper, bool):
            out[(q, "")] = {"paper": paper, "ours": ours, "tol": tol,
                            "verdict": "ok" if ours == paper else "MISS"}
            continue
        for i, ax in enumerate(AXES[:len(paper)]):
            ok = abs(ours[i] - paper[i]) <= tol
            out[(q, ax)] = {"paper": paper[i], "ours": ours[i], "tol": tol,
                            "verdict": "ok" if ok else "MISS"}
    return out


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v))


def with_reference(src: Path, dst: Path, reference: dict[str, dict]) -> Path:
    """Copy a study file with its ``[reference]`` replaced by ``reference``
    (``{quantity: {"value": ..., "tol": ...}}``)."""
    text = src.read_text()
    m = re.search(r"^\[reference\][^\n]*\n(?:(?!^\[).*\n?)*", text, flags=re.M)
    assert m, f"no [reference] in {src}"
    lines = ["[reference]"] + [f"{q} = {{ value = {_toml_value(s['value'])}, tol = "
                               f"{_toml_value(s['tol'])} }}" for q, s in reference.items()]
    dst.write_text(text[:m.start()] + "\n".join(lines) + "\n" + text[m.end():])
    return dst


def stand_in_reference(src: Path, dst: Path, offset: dict[tuple[str, int], float] | None = None,
                       default_offset_tol: float = 0.0) -> Path:
    """Copy a study file whose reference is the stand-in's own values, each vector axis
    moved by ``default_offset_tol`` x its tolerance (alternating sign by axis), and the
    axes in ``offset`` (``(quantity, axis index) -> m``) moved by that much instead. The
    tolerances stay the study's."""
    from pushrec_cosim.study import load_study

    ours = stand_in_of(src)
    ref = {}
    for q, spec in load_study(src).reference.items():
        value = ours[q]
        if not isinstance(value, bool):
            value = [v + (offset or {}).get((q, i), (-1) ** i * default_offset_tol *
                                            spec["tol"]) for i, v in enumerate(value)]
        ref[q] = {"value": value, "tol": spec["tol"]}
    return with_reference(src, dst, ref)


class ReportParser(HTMLParser):
    """Sections (id), figures (data-figure, with their images), tables (class, rows)."""

    def __init__(self) -> None:
        super().__init__()
        self.sections: list[str] = []
        self.figures: list[dict] = []
        self.tables: list[dict] = []
        self.runs: list[dict] = []
        self._fig: dict | None = None
        self._table: dict | None = None
        self._row: list[str] | None = None
        self._cell: list[str] | None = None
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section" and a.get("id"):
            self.sections.append(a["id"])
            if "run" in (a.get("class") or "").split():
                self.runs.append(a)
        if tag == "figure":
            self._fig = {**a, "imgs": [], "text": ""}
            self.figures.append(self._fig)
        if tag == "img" and self._fig is not None:
            self._fig["imgs"].append(a)
        if tag == "table":
            self._table = {**a, "rows": []}
            self.tables.append(self._table)
        if tag == "tr" and self._table is not None:
            self._row = []
        if tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag == "figure":
            self._fig = None
        if tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        if tag == "tr" and self._row is not None and self._table is not None:
            self._table["rows"].append(self._row)
            self._row = None
        if tag == "table":
            self._table = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)
        if self._fig is not None:
            self._fig["text"] += data


def parse_report(path: Path) -> ReportParser:
    p = ReportParser()
    p.feed(Path(path).read_text())
    return p
