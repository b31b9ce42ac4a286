"""Reports of results folders: HTML (jinja2 + matplotlib, self-contained) and PDF (WeasyPrint).

    from pushrec_cosim.report import write_report
    write_report(["results/paper-table-3", ...], html="reports/paper.html",
                 pdf="reports/paper.pdf")

Sections: summary of the runs, comparison with the paper (studies with a ``[reference]``:
each case in its table's layout, :mod:`~pushrec_cosim.report.paper_table`), per-run
vector figures (top view with the feasible landing region, COM, energies, centroidal
momentum, contact forces along the surface normal, COP, joints; :mod:`.figures_run`) and
keyframes, sweep figures chosen by the design, environment / software / the parameters
that differ / timings; ``docs/report.md`` says which figure shows what. The comparison is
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
    :func:`pushrec_cosim.report.assemble.build_context`), and ``replays``: also write each
    detailed run's 3D replay (``pushrec view``) to ``<html stem>-replays/<key>.html``
    beside the HTML report, linked from the run's section (needs ``html`` and the ``view``
    extra).
    """
    import time

    from pushrec_cosim.report.assemble import build_context
    from pushrec_cosim.report.data import read_results
    from pushrec_cosim.report.html import render_html
    from pushrec_cosim.study.store import write_atomic

    t0 = time.perf_counter()
    replays = bool(options.pop("replays", False)) and html is not None
    if replays:
        from pushrec_cosim.errors import require_extra

        require_extra("meshcat", "3D replays (pushrec report --replays) need meshcat", "view")
    studies = [read_results(d) for d in dirs]
    context = build_context(studies, **options)
    t_replays = time.perf_counter()
    if replays:
        _write_replays(studies, context, Path(html))  # type: ignore[arg-type]
    t_replays = time.perf_counter() - t_replays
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
    out["timings"] = {"build_s": t_html - t0, "replays_s": t_replays,
                      "pdf_s": time.perf_counter() - t_html, "total_s": time.perf_counter() - t0}
    return out


def _write_replays(studies: Sequence[Any], context: dict[str, Any], html: Path) -> None:
    """Write the replay page of every detailed run beside ``html``.

    Sets each run's ``replay`` (the link, relative to the report) or ``replay_note`` (why
    there is none).
    """
    from pushrec_cosim.errors import PushRecError
    from pushrec_cosim.report.replay import replay_html
    from pushrec_cosim.report.replay_scene import build_scene
    from pushrec_cosim.study.store import write_atomic

    folder = html.parent / f"{html.stem}-replays"
    for s, ctx in zip(studies, context["studies"], strict=True):
        rows = {str(r["key"]): r for r in s.runs.to_dict("records")}
        for run in ctx["runs"]:
            run["replay"], run["replay_note"] = None, None
            row, resolved = rows.get(run["key"]), s.resolved_run(run["key"])
            if row is None or resolved is None or row.get("status") != "done":
                run["replay_note"] = "no replay: the run did not finish"
                continue
            try:
                page = replay_html(build_scene(s.timeseries(run["key"]), resolved, row,
                                               title=f"{s.name}: run {run['key']}"))
            except PushRecError as exc:
                run["replay_note"] = f"no replay: {exc}"
                continue
            folder.mkdir(parents=True, exist_ok=True)
            write_atomic(folder / f"{run['key']}.html", page.encode())
            run["replay"] = f"{folder.name}/{run['key']}.html"
