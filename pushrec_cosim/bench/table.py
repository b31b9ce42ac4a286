"""``pushrec bench`` for people: the figures as a table (rich), with their breakdown.

One row per figure: median and p90 (ms), samples, and the breakdown the figure carries:

* ``wbc_step_<solver>``: dynamics / build / solve medians and the rest (the step's median
  minus those three: the contact set, the cost terms and the result; a difference of
  medians, so approximate);
* ``planner.<case>.<operation>``: one row per operation (fall indicator, support change,
  static regions, total), grouped by case;
* other figures: their other numeric fields (real-time factor, overhead...).

``--json`` keeps the one JSON object (:mod:`pushrec_cosim.commands.bench`).
"""

from __future__ import annotations

from typing import Any

#: The wbc figure's parts, in the order of a control step.
WBC_PARTS = (("dynamics", "dynamics_median_s"), ("build", "build_median_s"),
             ("solve", "solve_median_s"))
_SHOWN = {"name", "median_s", "p90_s", "n"}


def breakdown(figure: dict[str, Any]) -> str:
    """The breakdown column of one figure (empty when it has none)."""
    if all(figure.get(k) is not None for _, k in WBC_PARTS):
        parts = [(label, float(figure[k])) for label, k in WBC_PARTS]
        rest = float(figure["median_s"]) - sum(v for _, v in parts)
        return " / ".join(f"{label} {v * 1e3:.3f}" for label, v in
                          [*parts, ("rest", rest)]) + " ms"
    out = []
    for k, v in figure.items():
        if k in _SHOWN or k.endswith("_median_s") or isinstance(v, bool):
            continue
        if isinstance(v, float):
            out.append(f"{k} {v:.3g}")
        elif isinstance(v, int):
            out.append(f"{k} {v}")
    return ", ".join(out)


def render(machine: dict[str, Any], figures: list[dict[str, Any]]):
    """A :class:`rich.table.Table` of ``figures`` measured on ``machine``."""
    from rich.table import Table

    cores = machine.get("cores")
    table = Table(title=f"pushrec bench ({machine.get('cpu')}, {cores} cores, Python "
                        f"{machine.get('python')})", title_justify="left")
    table.add_column("figure")
    table.add_column("median [ms]", justify="right")
    table.add_column("p90 [ms]", justify="right")
    table.add_column("n", justify="right")
    table.add_column("breakdown (medians)")
    group = None
    for f in figures:
        name = str(f["name"])
        prefix = name.rsplit(".", 1)[0] if name.startswith("planner.") else None
        if group is not None and prefix != group:
            table.add_section()
        group = prefix
        table.add_row(name, f"{float(f['median_s']) * 1e3:.3f}",
                      f"{float(f['p90_s']) * 1e3:.3f}", str(f["n"]), breakdown(f))
    return table
