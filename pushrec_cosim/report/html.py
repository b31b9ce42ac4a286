"""Render the report context to one self-contained HTML file (figures as data URIs)."""

from __future__ import annotations

import math
from importlib import resources
from typing import Any

import jinja2

TEMPLATE = "report.html.j2"


def _num(x: Any, signed: bool = False, digits: int = 3) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return "-"
    if not math.isfinite(v):
        return "-"
    return f"{v:+.{digits}f}" if signed else f"{v:.{digits}f}"


def render_html(context: dict[str, Any]) -> str:
    """The self-contained HTML report of a context from :func:`.assemble.build_context`."""
    env = jinja2.Environment(loader=jinja2.PackageLoader("pushrec_cosim.report", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=False)
    css = resources.files("pushrec_cosim.report").joinpath("templates/style.css").read_text()
    from pushrec_cosim.report.assemble import MAX_DETAILED_RUNS

    ctx = {"max_detailed": MAX_DETAILED_RUNS, **context}
    return env.get_template(TEMPLATE).render(css=css, num=_num, **ctx)
