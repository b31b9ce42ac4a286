"""Matplotlib helpers shared by the report's figures: headless backend, SVG data URIs.

Figures are vector (SVG, text kept as text): the HTML shows them sharp at any zoom and
WeasyPrint draws them as vectors in the PDF. Pictures (keyframes) stay PNG.
"""

from __future__ import annotations

import base64
import io
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

#: Dots per inch of rasters embedded in a figure (keyframes).
DPI = 110
STYLE: dict[RcKeyType, Any] = {
    "font.size": 8, "axes.titlesize": 9, "axes.labelsize": 8, "legend.fontsize": 7,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "axes.grid": True, "grid.alpha": 0.3,
    "svg.fonttype": "none", "svg.hashsalt": "pushrec", "font.family": "DejaVu Sans"}


def new_figure(width_in: float = 5.0, height_in: float = 3.0, **kw):
    """A matplotlib ``(figure, axes)`` of this size (inches) in the report's style."""
    with plt.rc_context(STYLE):
        return plt.subplots(figsize=(width_in, height_in), **kw)


def to_data_uri(fig, layout: bool = True) -> str:
    """The figure as a ``data:image/svg+xml;base64,...`` URI (the figure is closed).

    ``layout``: run ``tight_layout`` first (off for figures that placed their axes).
    """
    buf = io.BytesIO()
    with plt.rc_context(STYLE):
        if layout:
            fig.tight_layout()
        fig.savefig(buf, format="svg", dpi=DPI, bbox_inches="tight", pad_inches=0.05,
                    metadata={"Date": None})
    plt.close(fig)
    return "data:image/svg+xml;base64," + base64.b64encode(buf.getvalue()).decode()


def image_to_data_uri(rgb) -> str:
    """An (H, W, 3) uint8 picture as a PNG data URI."""
    buf = io.BytesIO()
    plt.imsave(buf, rgb, format="png")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


#: The time window of the run figures, s: the push, the step and the braking all happen
#: in it (the rest of a recovered run is standing still).
DETAIL_WINDOW_S = (0.0, 1.5)
#: Colours of the event markers.
EVENT_COLORS = {"t_I": "tab:gray", "t_B": "tab:purple", "t_BR": "tab:orange",
                "t_E": "tab:green", "stop": "tab:red"}
#: What each event marker means (the figures' captions).
EVENT_LEGEND = ("t_I push onset, t_B push end, t_BR reflex (plan), t_E touch-down, "
                "stop: full stop")


def merge_events(events: dict[str, float], tol_s: float) -> list[tuple[str, float, str]]:
    """Events closer than ``tol_s`` as one marker: ``[(label, t, colour)]`` by time.

    The label joins the names (``"t_B = t_BR"``), the colour is the last one's.
    """
    out: list[tuple[list[str], float]] = []
    for name, t in sorted(events.items(), key=lambda kv: kv[1]):
        if out and t - out[-1][1] <= tol_s:
            out[-1][0].append(name)
        else:
            out.append(([name], float(t)))
    return [(" = ".join(names), t, EVENT_COLORS.get(names[-1], "k")) for names, t in out]


#: Font size of the event labels, pt, and the width of one of their characters, em.
EVENT_FONT_PT = 7.0
_CHAR_EM = 0.62


def mark_events(ax, events: dict[str, float], labels: bool = True) -> None:
    """Dotted lines at the events in the axes' x range; ``labels``: names along the top.

    Coinciding events share one label; a label that would touch the one before it goes
    one row up, so that no two labels overlap.
    """
    lo, hi = ax.get_xlim()
    span = max(hi - lo, 1e-9)
    fig = ax.get_figure()
    width_pt = max(ax.get_position().width * fig.get_figwidth() * 72.0, 1.0)
    row_ends: list[float] = []  # right end of the last label of each row, axes fraction
    for label, t, color in merge_events(events, 0.012 * span):
        if not lo <= t <= hi:
            continue
        ax.axvline(t, color=color, ls=":", lw=1.0, zorder=1)
        if not labels:
            continue
        x = (t - lo) / span
        half = 0.5 * (len(label) + 1) * _CHAR_EM * EVENT_FONT_PT / width_pt
        left = x - half
        row = next((r for r, end in enumerate(row_ends) if end <= left), len(row_ends))
        if row == len(row_ends):
            row_ends.append(0.0)
        row_ends[row] = x + half
        ax.annotate(label, (x, 1.0), xycoords="axes fraction",
                    xytext=(0, 2 + 9 * row), textcoords="offset points",
                    fontsize=EVENT_FONT_PT, ha="center", va="bottom", color=color,
                    annotation_clip=False)
