"""Matplotlib helpers shared by the report's figures: headless backend, PNG data URIs."""

from __future__ import annotations

import base64
import io
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

#: Dots per inch of the PNGs (the HTML shows them at their natural width / 1.5).
DPI = 110
STYLE: dict[RcKeyType, Any] = {
    "font.size": 8, "axes.titlesize": 9, "axes.labelsize": 8, "legend.fontsize": 7,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "axes.grid": True, "grid.alpha": 0.3}


def new_figure(width_in: float = 5.0, height_in: float = 3.0, **kw):
    """A matplotlib ``(figure, axes)`` of this size (inches) in the report's style."""
    with plt.rc_context(STYLE):
        return plt.subplots(figsize=(width_in, height_in), **kw)


def to_data_uri(fig) -> str:
    """The figure as a ``data:image/png;base64,...`` URI (the figure is closed)."""
    buf = io.BytesIO()
    with plt.rc_context(STYLE):
        fig.tight_layout()
        fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight", pad_inches=0.05)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def image_to_data_uri(rgb) -> str:
    """An (H, W, 3) uint8 picture as a PNG data URI."""
    buf = io.BytesIO()
    plt.imsave(buf, rgb, format="png")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
