"""Reports of results folders: HTML (jinja2 + matplotlib, self-contained) and PDF (WeasyPrint).

    from pushrec_cosim.report import write_report
    write_report(["results/paper-table-3", ...], html="reports/paper.html",
                 pdf="reports/paper.pdf")

Sections: summary of the runs, comparison with the paper (studies with a ``[reference]``),
per-run figures (top view with the feasible landing region, COM velocity, energies,
normal forces, torque envelope, keyframes), sweep figures (success maps, response curves,
impulse polar plot), environment / software / parameters / timings. The comparison is
:mod:`pushrec_cosim.report.comparison` (also used by ``pushrec check``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any


def write_report(dirs: Sequence[str | Path], html: str | Path | None = None,
                 pdf: str | Path | None = None, **options: Any) -> dict[str, Any]:
    """Write the report of ``dirs``; return ``{"html", "pdf", "studies", "timings"}``.

    Raises :class:`~pushrec_cosim.errors.StudySpecError` for a missing or empty folder.
    ``options``: ``keyframes``, ``landing``, ``max_detailed_runs``, ``title`` (see
    :func:`pushrec_cosim.report.assemble.build_context`).
    """
    import time

    from pushrec_cosim.report.assemble import build_context
    from pushrec_cosim.report.data import read_results
    from pushrec_cosim.report.html import render_html
    from pushrec_cosim.study.store import write_atomic

    t0 = time.perf_counter()
    studies = [read_results(d) for d in dirs]
    context = build_context(studies, **options)
    text = render_html(context)
    t_html = time.perf_counter()
    out: dict[str, Any] = {"html": None, "pdf": None,
                           "studies": [s["name"] for s in context["studies"]],
                           "comparison_ok": context["comparison_ok"]}
    if html is not None:
        p = Path(html)
        p.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(p, text.encode())
        out["html"] = str(p)
    if pdf is not None:
        from pushrec_cosim.report.pdf import write_pdf

        out["pdf"] = str(write_pdf(text, pdf))
    out["timings"] = {"build_s": t_html - t0, "pdf_s": time.perf_counter() - t_html,
                      "total_s": time.perf_counter() - t0}
    return out
