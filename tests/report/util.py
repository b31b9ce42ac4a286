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


def shift_reference(src: Path, dst: Path, field: str, axis: int, delta: float) -> Path:
    """Copy a study file with one reference value moved by ``delta``."""
    text = src.read_text()
    m = re.search(rf"^{field} = \{{ value = \[([^\]]*)\]", text, flags=re.M)
    assert m, f"no reference {field} in {src}"
    vals = [float(x) for x in m.group(1).split(",")]
    vals[axis] += delta
    new = ", ".join(repr(v) for v in vals)
    dst.write_text(text[:m.start(1)] + new + text[m.end(1):])
    return dst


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
